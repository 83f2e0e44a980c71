#include "firmware/mapping/subgoal_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "firmware/mapping/grid_ray.hpp"

namespace parallax::mapping {
namespace {

constexpr int kN = kGridSideCells;
constexpr std::uint8_t kNoParent = 0xFF;
constexpr double kSqrt2 = 1.4142135623730951;
// Ties in f are broken toward the goal by inflating h slightly (fewer expansions on open
// floor; the path stays within 0.1 % of the cheapest).
constexpr float kTieBreak = 1.001F;
// Neighbour order: 4 straight then 4 diagonal moves.
constexpr std::array<int, 8> kDx{1, -1, 0, 0, 1, 1, -1, -1};
constexpr std::array<int, 8> kDy{0, 0, 1, -1, 1, -1, 1, -1};
// The same moves as index offsets in a row-major window.
constexpr std::array<int, 8> kOff{1, -1, kN, -kN, kN + 1, -kN + 1, kN - 1, -kN - 1};
constexpr std::array<float, 8> kStep{1.0F,
                                     1.0F,
                                     1.0F,
                                     1.0F,
                                     static_cast<float>(kSqrt2),
                                     static_cast<float>(kSqrt2),
                                     static_cast<float>(kSqrt2),
                                     static_cast<float>(kSqrt2)};

// Window cell (x, y) → array index, and a non-negative int → index.
constexpr std::size_t at(int x, int y) {
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(kN) + static_cast<std::size_t>(x);
}
constexpr std::size_t at(int i) {
  return static_cast<std::size_t>(i);
}

double finite_or(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}
double clamped(double v, double fallback, double lo, double hi) {
  return std::clamp(finite_or(v, fallback), lo, hi);
}
bool finite_point(double x, double y) {
  return std::isfinite(x) && std::isfinite(y) && std::fabs(x) <= kMaxAbsCoordinate_m &&
         std::fabs(y) <= kMaxAbsCoordinate_m;
}

float octile(int dx, int dy) {
  const int ax = std::abs(dx);
  const int ay = std::abs(dy);
  const int lo = std::min(ax, ay);
  const int hi = std::max(ax, ay);
  return static_cast<float>(hi - lo) + static_cast<float>(kSqrt2) * static_cast<float>(lo);
}

// Half widths of a disc of radius r_cells (cell centres within r of the centre cell's).
int disc(double r_cells, std::array<int, 2 * kMaxInflateCells + 1>& half) {
  const double rr = std::min(r_cells, static_cast<double>(kMaxInflateCells));
  const int r = static_cast<int>(std::floor(rr + 1e-9));
  half.fill(-1);
  for (int dy = -r; dy <= r; ++dy) {
    const double w2 = rr * rr - static_cast<double>(dy) * dy;
    half[at(dy + kMaxInflateCells)] =
        w2 < 0.0 ? -1 : static_cast<int>(std::floor(std::sqrt(w2) + 1e-9));
  }
  return r;
}

}  // namespace

PlannerConfig sanitized(const PlannerConfig& in) {
  const PlannerConfig d;
  PlannerConfig c = in;
  c.footprint_radius_m = clamped(in.footprint_radius_m, d.footprint_radius_m, 0.0, 0.8);
  c.inflation_margin_m = clamped(in.inflation_margin_m, d.inflation_margin_m, 0.0, 0.5);
  c.near_margin_m = clamped(in.near_margin_m, d.near_margin_m, 0.0, 0.5);
  c.near_penalty = clamped(in.near_penalty, d.near_penalty, 0.0, 100.0);
  c.unknown_penalty = clamped(in.unknown_penalty, d.unknown_penalty, 0.0, 100.0);
  c.max_expansions = std::clamp(in.max_expansions, 1, kGridCells);
  c.heuristic_weight = clamped(in.heuristic_weight, d.heuristic_weight, 1.0, 5.0);
  c.path_stickiness = clamped(in.path_stickiness, d.path_stickiness, 0.0, 0.9);
  c.block_min_logodds = clamped(in.block_min_logodds, d.block_min_logodds, 0.0, 10.0);
  c.lookahead_m = clamped(in.lookahead_m, d.lookahead_m, 0.05, 5.0);
  c.start_search_radius_m = clamped(in.start_search_radius_m, d.start_search_radius_m, 0.0, 1.5);
  c.goal_search_radius_m = clamped(in.goal_search_radius_m, d.goal_search_radius_m, 0.0, 1.5);
  return c;
}

PlannerConfig planner_config_for(const config::RobotParams& robot) {
  PlannerConfig c;
  c.footprint_radius_m = robot.chassis.footprint_radius_m;
  return c;
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kStraight:
      return "straight";
    case PlanStatus::kReached:
      return "reached";
    case PlanStatus::kPartial:
      return "partial";
    case PlanStatus::kNoMap:
      return "no_map";
    case PlanStatus::kBadInput:
      return "bad_input";
    case PlanStatus::kStartOutside:
      return "start_outside";
    case PlanStatus::kStartBlocked:
      return "start_blocked";
    case PlanStatus::kGoalBlocked:
      return "goal_blocked";
    case PlanStatus::kNoPath:
      return "no_path";
  }
  return "unknown";
}

SubgoalPlanner::SubgoalPlanner(const PlannerConfig& c) : cfg_(sanitized(c)) {
  for (int f = 0; f < 32; ++f) {
    double m = 1.0;
    if ((f & kUnknownCell) != 0) m += cfg_.unknown_penalty;
    if ((f & kNear) != 0) m += cfg_.near_penalty;
    if ((f & kPreviousPath) != 0) m *= 1.0 - cfg_.path_stickiness;
    step_mult_[static_cast<std::size_t>(f)] = static_cast<float>(m);
  }
  int n = 0;
  const int r = kMaxRelocateCells;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (dx * dx + dy * dy <= r * r)
        relocate_[static_cast<std::size_t>(n++)] = {static_cast<std::int8_t>(dx),
                                                    static_cast<std::int8_t>(dy)};
  relocate_count_ = n;
  std::sort(relocate_.begin(), relocate_.begin() + n, [](const Offset& a, const Offset& b) {
    return a.dx * a.dx + a.dy * a.dy < b.dx * b.dx + b.dy * b.dy;
  });
}

void SubgoalPlanner::set_inflation_margin_m(double margin_m) {
  cfg_.inflation_margin_m = std::isfinite(margin_m) ? std::clamp(margin_m, 0.0, 0.5) : 0.0;
}

void SubgoalPlanner::set_map(const OccupancyGrid& grid) {
  const GridConfig& gc = grid.config();
  res_ = gc.resolution_m;
  ox_ = grid.origin_ix();
  oy_ = grid.origin_iy();
  // The grid's own occupied threshold (OccupancyGrid::state_at), in its int8 units.
  const auto occ_q = static_cast<std::int8_t>(std::clamp(grid.occupied_units(), 1, 127));
  const auto strong_q = static_cast<int>(std::lround(cfg_.block_min_logodds / kLogOddsUnit));
  (void)grid.copy_window_units(units_);
  for (std::size_t i = 0; i < units_.size(); ++i) {
    const std::int8_t v = units_[i];
    cls_[i] = v >= occ_q ? kOccupiedCell : (v >= 0 ? kUnknownCell : std::uint8_t{0});
    if (v >= occ_q && v < strong_q) cls_[i] |= kWeakCell;
  }
  classify_from_occupied();
}

bool SubgoalPlanner::set_map_cells(std::span<const CellState> cells, int origin_ix, int origin_iy,
                                   double res_m) {
  if (cells.size() != static_cast<std::size_t>(kGridCells) || !std::isfinite(res_m) || res_m <= 0.0)
    return false;
  res_ = res_m;
  ox_ = origin_ix;
  oy_ = origin_iy;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellState s = cells[i];
    cls_[i] = s == CellState::kOccupied ? kOccupiedCell
              : s == CellState::kFree   ? std::uint8_t{0}
                                        : kUnknownCell;
  }
  classify_from_occupied();
  return true;
}

void SubgoalPlanner::stamp(int lx, int ly,
                           const std::array<int, 2 * kMaxInflateCells + 1>& half_width, int radius,
                           std::uint8_t flag) {
  const int y0 = std::max(ly - radius, 0);
  const int y1 = std::min(ly + radius, kN - 1);
  for (int y = y0; y <= y1; ++y) {
    const int w = half_width[at(y - ly + kMaxInflateCells)];
    if (w < 0) continue;
    const int x0 = std::max(lx - w, 0);
    const int x1 = std::min(lx + w, kN - 1);
    std::uint8_t* row = &cls_[at(0, y)];
    for (int x = x0; x <= x1; ++x)
      row[x] |= flag;
  }
}

void SubgoalPlanner::classify_from_occupied() {
  const double block_m = cfg_.footprint_radius_m + cfg_.inflation_margin_m;
  block_r_ = disc(block_m / res_, block_half_);
  near_r_ = disc((block_m + cfg_.near_margin_m) / res_, near_half_);
  // Dilating an occupied region by a disc is dilating its boundary cells: interior cells
  // (all four neighbours occupied) are blocked themselves and stamp nothing.
  for (int ly = 0; ly < kN; ++ly)
    for (int lx = 0; lx < kN; ++lx) {
      const std::size_t i = at(lx, ly);
      if ((cls_[i] & kOccupiedCell) == 0) continue;
      cls_[i] |= kBlocked;
      const bool interior =
          lx > 0 && ly > 0 && lx < kN - 1 && ly < kN - 1 && (cls_[i - 1] & kOccupiedCell) != 0 &&
          (cls_[i + 1] & kOccupiedCell) != 0 && (cls_[i - kN] & kOccupiedCell) != 0 &&
          (cls_[i + kN] & kOccupiedCell) != 0;
      if (interior) continue;
      if ((cls_[i] & kWeakCell) != 0) {  // weak evidence: dearer around it, not blocked
        if (near_r_ > block_r_) {
          stamp(lx, ly, near_half_, near_r_, kNear);
        } else {
          stamp(lx, ly, block_half_, block_r_, kNear);
        }
        continue;
      }
      if (near_r_ > block_r_) stamp(lx, ly, near_half_, near_r_, kNear);
      stamp(lx, ly, block_half_, block_r_, kBlocked);
    }
  // The window's outermost ring is blocked: every cell the search expands then has its
  // eight neighbours inside the window, and the inner loop needs no bounds checks.
  for (int k = 0; k < kN; ++k) {
    cls_[at(k, 0)] |= kBlocked;
    cls_[at(k, kN - 1)] |= kBlocked;
    cls_[at(0, k)] |= kBlocked;
    cls_[at(kN - 1, k)] |= kBlocked;
  }
  // The previous path's cells that are still in the window and unblocked.
  if (path_res_ == res_)
    for (int i = 0; i < path_count_; ++i) {
      const int c = path_[at(i)];
      const int lx = c % kN + path_ox_ - ox_;
      const int ly = c / kN + path_oy_ - oy_;
      if (lx < 0 || ly < 0 || lx >= kN || ly >= kN) continue;
      cls_[at(lx, ly)] |= kPreviousPath;
    }
  has_map_ = true;
  path_count_ = 0;
}

bool SubgoalPlanner::local_cell(double x_m, double y_m, int& lx, int& ly) const {
  if (!finite_point(x_m, y_m)) return false;
  const double fx = std::floor(x_m / res_) - ox_;
  const double fy = std::floor(y_m / res_) - oy_;
  if (fx < 0.0 || fy < 0.0 || fx >= kN || fy >= kN) return false;
  lx = static_cast<int>(fx);
  ly = static_cast<int>(fy);
  return true;
}

void SubgoalPlanner::cell_centre(int cell, double& x_m, double& y_m) const {
  const int lx = cell % kN;
  const int ly = cell / kN;  // the window row: integer division intended
  x_m = (ox_ + lx + 0.5) * res_;
  y_m = (oy_ + ly + 0.5) * res_;
}

void SubgoalPlanner::path_point(int i, double& x_m, double& y_m) const {
  const int k = std::clamp(i, 0, std::max(path_count_ - 1, 0));
  cell_centre(path_[static_cast<std::size_t>(k)], x_m, y_m);
}

bool SubgoalPlanner::blocked_at(double x_m, double y_m) const {
  int lx = 0;
  int ly = 0;
  if (!has_map_ || !local_cell(x_m, y_m, lx, ly)) return true;
  return (cls_[at(lx, ly)] & kBlocked) != 0;
}

bool SubgoalPlanner::line_free(double x0_m, double y0_m, double x1_m, double y1_m) const {
  int lx = 0;
  int ly = 0;
  if (!has_map_ || !local_cell(x0_m, y0_m, lx, ly) || !local_cell(x1_m, y1_m, lx, ly)) return false;
  bool free = true;
  bool reached = false;
  (void)traverse_ray(x0_m / res_ - ox_, y0_m / res_ - oy_, x1_m / res_ - ox_, y1_m / res_ - oy_, kN,
                     2 * kN + 2, [&](int i, int j, double, bool is_end) {
                       if ((cls_[at(i, j)] & kBlocked) != 0) {
                         free = false;
                         return false;
                       }
                       reached = is_end;
                       return true;
                     });
  return free && reached;
}

bool SubgoalPlanner::cells_line_free(int a, int b) const {
  double ax = 0.0;
  double ay = 0.0;
  double bx = 0.0;
  double by = 0.0;
  cell_centre(a, ax, ay);
  cell_centre(b, bx, by);
  return line_free(ax, ay, bx, by);
}

bool SubgoalPlanner::nearest_unblocked(int lx, int ly, int radius_cells, int toward,
                                       int& out) const {
  // The offsets are sorted by distance; among the unblocked cells at the first distance
  // found, the one nearest the cell `toward` wins (a goal moves to the robot's side).
  const int r2 = radius_cells * radius_cells;
  int found_d2 = -1;
  long long best_t = 0;
  for (int k = 0; k < relocate_count_; ++k) {
    const Offset o = relocate_[static_cast<std::size_t>(k)];
    const int d2 = o.dx * o.dx + o.dy * o.dy;
    if (d2 > r2 || (found_d2 >= 0 && d2 > found_d2)) break;
    const int x = lx + o.dx;
    const int y = ly + o.dy;
    if (x < 0 || y < 0 || x >= kN || y >= kN) continue;
    if ((cls_[at(x, y)] & kBlocked) != 0) continue;
    const long long tx = x - toward % kN;
    const long long ty = y - toward / kN;
    const long long t = tx * tx + ty * ty;
    if (found_d2 < 0 || t < best_t) {
      found_d2 = d2;
      best_t = t;
      out = y * kN + x;
    }
  }
  return found_d2 >= 0;
}

void SubgoalPlanner::project_to_window(double sx, double sy, double& gx, double& gy) const {
  // The window shrunk to the centres of the cells just inside its blocked outer ring.
  const double lo_x = (ox_ + 1.5) * res_;
  const double lo_y = (oy_ + 1.5) * res_;
  const double hi_x = (ox_ + kN - 1.5) * res_;
  const double hi_y = (oy_ + kN - 1.5) * res_;
  double t = 1.0;
  const double dx = gx - sx;
  const double dy = gy - sy;
  if (gx > hi_x) t = std::min(t, (hi_x - sx) / dx);
  if (gx < lo_x) t = std::min(t, (lo_x - sx) / dx);
  if (gy > hi_y) t = std::min(t, (hi_y - sy) / dy);
  if (gy < lo_y) t = std::min(t, (lo_y - sy) / dy);
  t = std::clamp(t, 0.0, 1.0);
  gx = std::clamp(sx + t * dx, lo_x, hi_x);
  gy = std::clamp(sy + t * dy, lo_y, hi_y);
}

// --- the open list: a binary min-heap on f over a preallocated array --------------------

void SubgoalPlanner::heap_up(int pos, HeapEntry e) {
  while (pos > 0) {
    const int parent = (pos - 1) / 2;
    const HeapEntry p = heap_[static_cast<std::size_t>(parent)];
    if (p.f <= e.f) break;
    heap_[static_cast<std::size_t>(pos)] = p;
    heap_pos_[p.cell] = static_cast<std::uint16_t>(pos);
    pos = parent;
  }
  heap_[static_cast<std::size_t>(pos)] = e;
  heap_pos_[e.cell] = static_cast<std::uint16_t>(pos);
}

void SubgoalPlanner::heap_down(int pos, HeapEntry e) {
  for (;;) {
    int child = 2 * pos + 1;
    if (child >= heap_size_) break;
    if (child + 1 < heap_size_ && heap_[at(child + 1)].f < heap_[static_cast<std::size_t>(child)].f)
      ++child;
    const HeapEntry ch = heap_[static_cast<std::size_t>(child)];
    if (ch.f >= e.f) break;
    heap_[static_cast<std::size_t>(pos)] = ch;
    heap_pos_[ch.cell] = static_cast<std::uint16_t>(pos);
    pos = child;
  }
  heap_[static_cast<std::size_t>(pos)] = e;
  heap_pos_[e.cell] = static_cast<std::uint16_t>(pos);
}

void SubgoalPlanner::heap_push(int cell, float f) {
  // Each cell is in the open list at most once (decrease-key otherwise): kGridCells suffice.
  heap_up(heap_size_++, {f, static_cast<std::uint16_t>(cell)});
}

int SubgoalPlanner::heap_pop() {
  const int top = heap_[0].cell;
  --heap_size_;
  if (heap_size_ > 0) heap_down(0, heap_[static_cast<std::size_t>(heap_size_)]);
  return top;
}

// A* from start to goal (cell indices): kReached, kPartial (budget spent) or kNoPath (every
// reachable cell expanded), the path's end cell and the number of expansions. A partial
// path ends at the open list's top, the cell A* would expand next (lowest f = g + h): the
// search's own best guess of the way, which leaves a dead end once the dead end's cells are
// expanded. The cell with the lowest h alone would lead into the dead end's far wall.
PlanStatus SubgoalPlanner::search(int start, int goal, int& end_cell, int& expansions) {
  gen_ = static_cast<std::uint16_t>(gen_ + 1);
  if (gen_ >= 0x7FFF) {  // the marks would wrap: clear them once every 32766 searches
    mark_.fill(0);
    gen_ = 1;
  }
  const auto open_mark = static_cast<std::uint16_t>(2 * gen_);
  const auto closed_mark = static_cast<std::uint16_t>(2 * gen_ + 1);
  const int gx = goal % kN;
  const int gy = goal / kN;
  const float w = kTieBreak * static_cast<float>(cfg_.heuristic_weight);
  const auto h = [gx, gy, w](int x, int y) { return w * octile(x - gx, y - gy); };
  heap_size_ = 0;
  const std::size_t si = static_cast<std::size_t>(start);
  mark_[si] = open_mark;
  g_[si] = 0.0F;
  parent_dir_[si] = kNoParent;
  heap_push(start, h(start % kN, start / kN));
  expansions = 0;
  end_cell = start;
  while (heap_size_ > 0) {
    if (expansions >= cfg_.max_expansions) {
      end_cell = heap_[0].cell;
      return PlanStatus::kPartial;
    }
    const int c = heap_pop();
    const std::size_t ci = static_cast<std::size_t>(c);
    mark_[ci] = closed_mark;
    ++expansions;
    if (c == goal) {
      end_cell = goal;
      return PlanStatus::kReached;
    }
    const int cx = c % kN;
    const int cy = c / kN;
    const float gc = g_[ci];
    for (int d = 0; d < 8; ++d) {
      const int n = c + kOff[at(d)];  // inside the window: c is off the blocked outer ring
      const std::size_t ni = at(n);
      const std::uint8_t cl = cls_[ni];
      if ((cl & kBlocked) != 0) continue;
      const std::uint16_t m = mark_[ni];
      if (m == closed_mark) continue;
      // No corner cutting: a diagonal step needs both cells beside it unblocked.
      if (d >= 4 && ((cls_[at(c + kDx[at(d)])] & kBlocked) != 0 ||
                     (cls_[at(c + kDy[at(d)] * kN)] & kBlocked) != 0))
        continue;
      const int nx = cx + kDx[at(d)];
      const int ny = cy + kDy[at(d)];
      const float ng =
          gc + kStep[static_cast<std::size_t>(d)] * step_mult_[static_cast<std::size_t>(cl)];
      if (m != open_mark) {
        mark_[ni] = open_mark;
        g_[ni] = ng;
        parent_dir_[ni] = static_cast<std::uint8_t>(d);
        heap_push(n, ng + h(nx, ny));
      } else if (ng < g_[ni]) {
        g_[ni] = ng;
        parent_dir_[ni] = static_cast<std::uint8_t>(d);
        heap_up(heap_pos_[ni], {ng + h(nx, ny), static_cast<std::uint16_t>(n)});
      }
    }
  }
  return PlanStatus::kNoPath;
}

PlanResult SubgoalPlanner::finish(PlanResult r) {
  counters_.by_status[static_cast<std::size_t>(r.status)] += 1;
  counters_.goal_projected += r.goal_projected ? 1U : 0U;
  counters_.goal_relocated += r.goal_relocated ? 1U : 0U;
  counters_.start_relocated += r.start_relocated ? 1U : 0U;
  counters_.expansions += static_cast<std::uint64_t>(r.expansions);
  if (!has_subgoal(r.status)) path_count_ = 0;
  return r;
}

// The path of the search, end to start through the parents, then reversed; its length.
void SubgoalPlanner::store_path(int end_cell, PlanResult& r) {
  int n = 0;
  for (int c = end_cell; n < kGridCells;) {
    path_[static_cast<std::size_t>(n++)] = static_cast<std::uint16_t>(c);
    const std::uint8_t d = parent_dir_[static_cast<std::size_t>(c)];
    if (d == kNoParent) break;
    c = (c % kN - kDx[d]) + ((c / kN) - kDy[d]) * kN;
  }
  std::reverse(path_.begin(), path_.begin() + n);
  path_count_ = n;
  path_ox_ = ox_;
  path_oy_ = oy_;
  path_res_ = res_;
  r.path_cells = n;
  double len = 0.0;
  for (int i = 1; i < n; ++i) {
    const int a = path_[static_cast<std::size_t>(i - 1)];
    const int b = path_[static_cast<std::size_t>(i)];
    len += (a % kN != b % kN && a / kN != b / kN) ? kSqrt2 : 1.0;
  }
  r.path_length_m = len * res_;
}

// The subgoal: walk the path from the start; stop at the first point beyond the
// lookahead, or before the first point the start no longer sees along a free line.
void SubgoalPlanner::pick_subgoal(int start, const GridPose& robot, double gx, double gy,
                                  PlanResult& r) const {
  const int n = path_count_;
  int pick = n - 1;
  for (int i = 1; i < n; ++i) {
    const int c = path_[static_cast<std::size_t>(i)];
    if (!cells_line_free(start, c)) {
      pick = std::max(i - 1, 1);
      break;
    }
    double x = 0.0;
    double y = 0.0;
    cell_centre(c, x, y);
    if (std::hypot(x - robot.x_m, y - robot.y_m) >= cfg_.lookahead_m) {
      pick = i;
      break;
    }
  }
  if (pick == n - 1 && r.status == PlanStatus::kReached) {
    r.subgoal_x_m = gx;
    r.subgoal_y_m = gy;
  } else {
    cell_centre(path_[static_cast<std::size_t>(pick)], r.subgoal_x_m, r.subgoal_y_m);
  }
}

PlanResult SubgoalPlanner::plan(const GridPose& robot, double goal_x_m, double goal_y_m) {
  ++counters_.calls;
  PlanResult r;
  r.subgoal_x_m = goal_x_m;
  r.subgoal_y_m = goal_y_m;
  r.goal_x_m = goal_x_m;
  r.goal_y_m = goal_y_m;
  path_count_ = 0;
  if (!has_map_) return finish(r);
  if (!finite_point(robot.x_m, robot.y_m) || !finite_point(goal_x_m, goal_y_m)) {
    r.status = PlanStatus::kBadInput;
    return finish(r);
  }
  int sx = 0;
  int sy = 0;
  if (!local_cell(robot.x_m, robot.y_m, sx, sy)) {
    r.status = PlanStatus::kStartOutside;
    return finish(r);
  }
  // Start: the robot's cell, or the nearest unblocked one.
  int start = sy * kN + sx;
  double start_x = robot.x_m;
  double start_y = robot.y_m;
  if ((cls_[static_cast<std::size_t>(start)] & kBlocked) != 0) {
    const int rad = static_cast<int>(std::floor(cfg_.start_search_radius_m / res_));
    if (!nearest_unblocked(sx, sy, std::min(rad, kMaxRelocateCells), start, start)) {
      r.status = PlanStatus::kStartBlocked;
      return finish(r);
    }
    r.start_relocated = true;
    cell_centre(start, start_x, start_y);
  }
  // Goal: projected onto the window, then the nearest unblocked cell.
  double gx = goal_x_m;
  double gy = goal_y_m;
  int glx = 0;
  int gly = 0;
  if (!local_cell(gx, gy, glx, gly) || glx < 1 || gly < 1 || glx > kN - 2 || gly > kN - 2) {
    const double ox = gx;
    const double oy = gy;
    project_to_window(robot.x_m, robot.y_m, gx, gy);
    r.goal_projected = ox != gx || oy != gy;
    if (!local_cell(gx, gy, glx, gly)) {  // unreachable by construction; stay safe
      r.status = PlanStatus::kBadInput;
      return finish(r);
    }
  }
  int goal = gly * kN + glx;
  if ((cls_[static_cast<std::size_t>(goal)] & kBlocked) != 0) {
    const int rad = static_cast<int>(std::floor(cfg_.goal_search_radius_m / res_));
    if (!nearest_unblocked(glx, gly, std::min(rad, kMaxRelocateCells), start, goal)) {
      r.status = PlanStatus::kGoalBlocked;
      r.goal_x_m = gx;
      r.goal_y_m = gy;
      return finish(r);
    }
    r.goal_relocated = true;
    cell_centre(goal, gx, gy);
  }
  r.goal_x_m = gx;
  r.goal_y_m = gy;
  // The straight way: free of blocked cells, no search needed.
  if (line_free(start_x, start_y, gx, gy)) {
    r.status = PlanStatus::kStraight;
    r.subgoal_x_m = gx;
    r.subgoal_y_m = gy;
    return finish(r);
  }
  int end_cell = start;
  r.status = search(start, goal, end_cell, r.expansions);
  if (r.status == PlanStatus::kNoPath) return finish(r);
  store_path(end_cell, r);
  pick_subgoal(start, robot, gx, gy, r);
  return finish(r);
}

}  // namespace parallax::mapping
