#include "sim_hal/world/grid_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/occupancy_grid.hpp"
#include "sim_hal/world/text_format.hpp"

namespace parallax::sim {
namespace {

using Vec = Eigen::Vector2d;

constexpr double kMaxCells = 16e6;  // 200 m x 200 m at 5 cm; beyond that refuse
constexpr int kAttachRadiusCells = 3;

// Exact continuous-space test of one straight move of the robot centre.
// The robot is grown by 1 µm here, so that a path that grazes an obstacle still tests free
// when checked again by other code (first_contact in the obstacle's frame rounds
// differently from this world-frame test).
constexpr double kPathMargin_m = 1e-6;

class Segments {
 public:
  Segments(const std::vector<Footprint>& fps, const World& w, double radius_m)
      : sx_(w.size_x_m), sy_(w.size_y_m), r_(radius_m + kPathMargin_m) {
    // Keep each footprint with its bounds grown by the robot radius: most segments are
    // short and far from most parts, and a box test is much cheaper than a sweep.
    for (const Footprint& f : fps) {
      const auto [lo, hi] = bounds_m(f);
      items_.push_back({f, lo - Vec::Constant(r_), hi + Vec::Constant(r_)});
    }
  }
  [[nodiscard]] bool free(const Vec& a, const Vec& b) const {
    if (first_contact_among({}, sx_, sy_, a, b, 0.0, 1.0, r_).hit) return false;  // walls
    const Vec lo = a.cwiseMin(b);
    const Vec hi = a.cwiseMax(b);
    for (const Item& it : items_) {
      if ((lo.array() > it.hi.array()).any() || (hi.array() < it.lo.array()).any()) continue;
      if (sweep_footprint(it.f, a, b - a, r_)) return false;
    }
    return true;
  }

 private:
  struct Item {
    Footprint f;
    Vec lo, hi;
  };
  std::vector<Item> items_;
  double sx_, sy_, r_;
};

std::string describe_blocked(const char* what, const Vec& p, const Clearance& c, double radius_m) {
  std::string s =
      std::string(what) + " " + fmt_point(p) + ": the " + fmt_m2(radius_m) + " footprint ";
  s += c.obstacle_id == 0 ? "touches or crosses a wall"
                          : "touches or overlaps obstacle " + std::to_string(c.obstacle_id);
  if (c.distance_m < 0.0) s += " (by " + fmt_num(-c.distance_m) + " m)";
  return s;
}

// The free cell nearest to p that p can reach in a straight, collision-free line.
std::optional<Cell> attach(const OccupancyGrid& g, const Segments& seg, const Vec& p) {
  const Cell home = g.cell_of(p);
  std::optional<Cell> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dy = -kAttachRadiusCells; dy <= kAttachRadiusCells; ++dy) {
    for (int dx = -kAttachRadiusCells; dx <= kAttachRadiusCells; ++dx) {
      const Cell c{home.ix + dx, home.iy + dy};
      if (g.blocked(c)) continue;
      const double d = (g.centre_m(c) - p).norm();
      if (d < best_d && seg.free(p, g.centre_m(c))) {
        best_d = d;
        best = c;
      }
    }
  }
  return best;
}

// A* over 8-connected free cells; returns cells from `from` to `to`, empty if none.
std::vector<Cell> astar(const OccupancyGrid& g, Cell from, Cell to, std::size_t& expanded) {
  const std::size_t n = static_cast<std::size_t>(g.nx()) * static_cast<std::size_t>(g.ny());
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  const double diag = std::sqrt(2.0);
  auto h = [&](const Cell& c) {
    const double dx = std::abs(c.ix - to.ix);
    const double dy = std::abs(c.iy - to.iy);
    return (dx + dy) + (diag - 2.0) * std::min(dx, dy);
  };
  // (f, h, index): ties on f go to the node nearer the goal, which expands fewer cells.
  using Entry = std::tuple<double, double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[g.index(from)] = 0.0;
  open.emplace(h(from), h(from), g.index(from));
  const std::size_t goal = g.index(to);
  while (!open.empty()) {
    const std::size_t i = std::get<2>(open.top());
    open.pop();
    if (closed[i] != 0) continue;
    closed[i] = 1;
    ++expanded;
    if (i == goal) break;
    const Cell c{static_cast<int>(i % static_cast<std::size_t>(g.nx())),
                 static_cast<int>(i / static_cast<std::size_t>(g.nx()))};
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Cell nb{c.ix + dx, c.iy + dy};
        if (g.blocked(nb)) continue;
        const std::size_t j = g.index(nb);
        const double step = (dx != 0 && dy != 0) ? diag : 1.0;
        if (cost[i] + step < cost[j]) {
          cost[j] = cost[i] + step;
          parent[j] = static_cast<std::int32_t>(i);
          open.emplace(cost[j] + h(nb), h(nb), j);
        }
      }
    }
  }
  std::vector<Cell> cells;
  if (closed[goal] == 0) return cells;
  for (std::int64_t i = static_cast<std::int64_t>(goal); i >= 0;
       i = parent[static_cast<std::size_t>(i)]) {
    const auto u = static_cast<std::size_t>(i);
    cells.push_back({static_cast<int>(u % static_cast<std::size_t>(g.nx())),
                     static_cast<int>(u / static_cast<std::size_t>(g.nx()))});
  }
  std::reverse(cells.begin(), cells.end());
  return cells;
}

std::vector<Vec> string_pull(const std::vector<Vec>& pts, const Segments& seg) {
  std::vector<Vec> out{pts.front()};
  std::size_t anchor = 0;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    if (!seg.free(pts[anchor], pts[i + 1])) {
      out.push_back(pts[i]);
      anchor = i;
    }
  }
  out.push_back(pts.back());
  return out;
}

// One pass of sliding inner vertices towards their neighbours' chord; with `drop`, also
// removes vertices whose neighbours see each other. Every accepted move keeps both
// segments free and cannot lengthen the path (|a v| + |v b| is convex in v and least on
// the chord).
void tauten_pass(std::vector<Vec>& path, const Segments& seg, bool drop) {
  for (std::size_t i = 1; i + 1 < path.size();) {
    const Vec& a = path[i - 1];
    const Vec& b = path[i + 1];
    if (drop && seg.free(a, b)) {
      path.erase(path.begin() + static_cast<std::ptrdiff_t>(i));
      continue;
    }
    const Vec v = path[i];
    const Vec ab = b - a;
    const double f =
        ab.squaredNorm() > 0.0 ? std::clamp((v - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const Vec target = a + f * ab;
    double lo = 0.0;
    double hi = 1.0;
    for (int k = 0; k < 14; ++k) {
      const double mid = 0.5 * (lo + hi);
      const Vec q = v + mid * (target - v);
      if (seg.free(a, q) && seg.free(q, b)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    path[i] = v + lo * (target - v);
    ++i;
  }
}

// Passes until the length gains less than 0.1 µm (or a pass limit).
void tauten_until_still(std::vector<Vec>& path, const Segments& seg) {
  for (int pass = 0; pass < 40; ++pass) {
    const double before = polyline_length_m(path);
    tauten_pass(path, seg, true);
    if (before - polyline_length_m(path) < 1e-7) break;
  }
}

// Sliding towards the chord stops as soon as one of the two segments touches; the vertex
// may still be able to slide along the obstacle and shorten the path. A pattern search
// (8 directions, step halving from two cells to 10 µm) moves each inner vertex to where
// neither move helps, i.e. where both segments are tangent to what they wrap.
void polish(std::vector<Vec>& path, const Segments& seg, double cell_m) {
  const double diag = std::sqrt(0.5);
  const std::array<Vec, 8> dirs{Vec(1, 0),        Vec(-1, 0),       Vec(0, 1),
                                Vec(0, -1),       Vec(diag, diag),  Vec(-diag, diag),
                                Vec(diag, -diag), Vec(-diag, -diag)};
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const Vec a = path[i - 1];
    const Vec b = path[i + 1];
    auto cost = [&](const Vec& v) { return (v - a).norm() + (b - v).norm(); };
    Vec v = path[i];
    for (double h = 2.0 * cell_m; h > 1e-5;) {
      bool moved = false;
      for (const Vec& d : dirs) {
        const Vec q = v + h * d;
        if (cost(q) < cost(v) - 1e-12 && seg.free(a, q) && seg.free(q, b)) {
          v = q;
          moved = true;
          break;
        }
      }
      if (!moved) h *= 0.5;
    }
    path[i] = v;
  }
}

// Adds a vertex on each side of every inner vertex, `reach_m` (at most 30 % of the
// segment) away from it: where the path wraps an arc, these end up near the tangent points
// and let the polish replace one corner by three closer-fitting ones.
std::vector<Vec> densify(const std::vector<Vec>& path, double reach_m, double cell_m) {
  std::vector<Vec> out{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec a = path[i - 1];
    const Vec b = path[i];
    const double len = (b - a).norm();
    if (len > 4.0 * cell_m) {
      const Vec dir = (b - a) / len;
      const double d = std::min(0.3 * len, reach_m);
      if (i - 1 > 0) out.push_back(a + d * dir);
      if (i + 1 < path.size()) out.push_back(b - d * dir);
    }
    out.push_back(b);
  }
  return out;
}

void tauten(std::vector<Vec>& path, const Segments& seg, double cell_m) {
  tauten_until_still(path, seg);
  polish(path, seg, cell_m);
  // A corner wrapping an arc on one vertex is too long by R (2 tan(θ/2) - θ) for a turn θ
  // round a grown obstacle of radius R; each densify round roughly triples the vertices
  // on the arc, and the excess falls with their square.
  for (const double reach_m : {0.25, 0.10}) {
    if (path.size() <= 2) break;
    path = densify(path, reach_m, cell_m);
    polish(path, seg, cell_m);
    polish(path, seg, cell_m);
  }
  tauten_until_still(path, seg);
}

}  // namespace

double polyline_length_m(const std::vector<Vec>& points_m) {
  double len = 0.0;
  for (std::size_t i = 1; i < points_m.size(); ++i)
    len += (points_m[i] - points_m[i - 1]).norm();
  return len;
}

PlanResult plan_path(const World& w, const Vec& start_m, const Vec& goal_m,
                     const PlannerOptions& options) {
  PlanResult r;
  const double radius_m = options.robot.radius_m;
  if (!(options.cell_m >= 0.005 && options.cell_m <= 1.0)) {
    r.message = "planner cell_m must be in [0.005, 1] m, got " + fmt_num(options.cell_m);
    return r;
  }
  if (!(w.size_x_m > 0.0 && w.size_y_m > 0.0) ||
      w.size_x_m * w.size_y_m / (options.cell_m * options.cell_m) > kMaxCells) {
    r.message = "arena " + fmt_num(w.size_x_m) + " x " + fmt_num(w.size_y_m) +
                " m is empty or too large for a " + fmt_num(options.cell_m) + " m grid";
    return r;
  }
  const std::vector<Footprint> fps =
      robot_level_footprints(w, options.t_s, options.robot, options.movers);
  const Clearance cs = clearance_among(fps, w.size_x_m, w.size_y_m, start_m, radius_m);
  if (!(cs.distance_m > 0.0)) {
    r.message = describe_blocked("start", start_m, cs, radius_m);
    return r;
  }
  const Clearance cg = clearance_among(fps, w.size_x_m, w.size_y_m, goal_m, radius_m);
  if (!(cg.distance_m > 0.0)) {
    r.message = describe_blocked("goal", goal_m, cg, radius_m);
    return r;
  }
  const Segments seg(fps, w, radius_m);
  const std::string no_path = "no collision-free path from start " + fmt_point(start_m) +
                              " to goal " + fmt_point(goal_m) + " for a " + fmt_m2(radius_m) +
                              " footprint";
  if (seg.free(start_m, goal_m)) {
    r.feasible = true;
    r.path_m = {start_m, goal_m};
    r.length_m = r.grid_length_m = (goal_m - start_m).norm();
    return r;
  }
  const OccupancyGrid grid(fps, w.size_x_m, w.size_y_m, options.cell_m, radius_m);
  const auto from = attach(grid, seg, start_m);
  const auto to = attach(grid, seg, goal_m);
  if (!from || !to) {
    r.message = no_path + " (" + (from ? "goal" : "start") + " is boxed in)";
    return r;
  }
  const std::vector<Cell> cells = astar(grid, *from, *to, r.expanded_cells);
  if (cells.empty()) {
    r.message = no_path;
    return r;
  }
  std::vector<Vec> pts{start_m};
  for (const Cell& c : cells)
    pts.push_back(grid.centre_m(c));
  pts.push_back(goal_m);
  r.grid_length_m = polyline_length_m(pts);
  r.path_m = string_pull(pts, seg);
  tauten(r.path_m, seg, options.cell_m);
  r.length_m = polyline_length_m(r.path_m);
  r.feasible = true;
  return r;
}

PlanResult plan_start_to_goal(const World& w, const PlannerOptions& options) {
  return plan_path(w, {w.start.x_m, w.start.y_m}, w.goal_m, options);
}

}  // namespace parallax::sim
