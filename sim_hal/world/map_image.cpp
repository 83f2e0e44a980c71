#include "sim_hal/world/map_image.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/text_format.hpp"

namespace parallax::sim {
namespace {

using Vec = Eigen::Vector2d;

// Colours (BGR). Kinds get strong, distinct outline colours; persons keep their clothes.
const cv::Scalar kFloor(232, 236, 238);
const cv::Scalar kGridLine(212, 216, 218);
const cv::Scalar kWall(70, 62, 58);
const cv::Scalar kNoGo(150, 160, 245);   // pale red tint
const cv::Scalar kPerson(20, 120, 240);  // orange
const cv::Scalar kBox(40, 90, 150);      // brown
const cv::Scalar kPillar(130, 105, 85);  // slate
const cv::Scalar kStart(60, 160, 40);    // green
const cv::Scalar kGoal(40, 40, 215);     // red
const cv::Scalar kPlan(200, 110, 20);    // blue
const cv::Scalar kDriven(30, 30, 30);    // near black
const cv::Scalar kText(40, 40, 40);
const cv::Scalar kGridFree(252, 252, 252);
const cv::Scalar kGridUnknown(198, 200, 202);
const cv::Scalar kGridOccupied(110, 30, 110);  // dark purple
const cv::Scalar kTrack(150, 20, 230);         // pink-magenta: the firmware's tracked people
const cv::Scalar kTrackPredicted = 0.55 * kTrack + 0.45 * cv::Scalar(255, 255, 255);
constexpr double kTrackArrowS = 0.5;  // a velocity arrow is this much of the velocity
constexpr int kShift = 4;             // sub-pixel bits for anti-aliased drawing
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar kind_colour(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::kPerson:
      return kPerson;
    case ObstacleKind::kBox:
      return kBox;
    case ObstacleKind::kPillar:
      return kPillar;
  }
  return kText;
}

cv::Scalar bgr(const Rgb& c) {
  return {double(c.b), double(c.g), double(c.r)};
}

// World metres to image pixels; y flips so north is up.
class View {
 public:
  View(const World& w, double ppm, int left, int top) : w_(w), ppm_(ppm), left_(left), top_(top) {}
  [[nodiscard]] cv::Point2d px(const Vec& p) const {
    return {left_ + p.x() * ppm_, top_ + (w_.size_y_m - p.y()) * ppm_};
  }
  // Fixed-point pixel for the shift-aware drawing calls.
  [[nodiscard]] cv::Point fx(const Vec& p) const {
    const cv::Point2d q = px(p);
    return {static_cast<int>(std::lround(q.x * (1 << kShift))),
            static_cast<int>(std::lround(q.y * (1 << kShift)))};
  }
  [[nodiscard]] int len(double m) const {
    return static_cast<int>(std::lround(m * ppm_ * (1 << kShift)));
  }
  [[nodiscard]] double ppm() const { return ppm_; }
  [[nodiscard]] Vec metres(int col, int row) const {
    return {(col + 0.5 - left_) / ppm_, w_.size_y_m - (row + 0.5 - top_) / ppm_};
  }

 private:
  const World& w_;
  double ppm_;
  int left_, top_;
};

std::vector<cv::Point> rect_corners(const View& v, const Vec& c, const Vec& h, double yaw) {
  const Eigen::Rotation2Dd rot(yaw);
  std::vector<cv::Point> pts;
  for (const Vec& corner :
       {Vec(h.x(), h.y()), Vec(-h.x(), h.y()), Vec(-h.x(), -h.y()), Vec(h.x(), -h.y())}) {
    pts.push_back(v.fx(c + rot * corner));
  }
  return pts;
}

void draw_footprint(cv::Mat& img, const View& v, const Footprint& f, const cv::Scalar& fill,
                    const cv::Scalar& line, int thickness) {
  if (f.shape == Part::Shape::kCylinder) {
    cv::circle(img, v.fx(f.centre_m), v.len(f.radius_m), fill, cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(img, v.fx(f.centre_m), v.len(f.radius_m), line, thickness, cv::LINE_AA, kShift);
  } else {
    const auto pts = rect_corners(v, f.centre_m, f.half_extent_m, f.yaw_rad);
    cv::fillConvexPoly(img, pts, fill, cv::LINE_AA, kShift);
    cv::polylines(img, pts, true, line, thickness, cv::LINE_AA, kShift);
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& c,
          int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, c, thickness, cv::LINE_AA);
}

void dashed_line(cv::Mat& img, const View& v, const Vec& a, const Vec& b, const cv::Scalar& c,
                 int thickness, double dash_m) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(len / dash_m));
  for (int i = 0; i < n; i += 2) {
    const Vec p = a + (b - a) * (double(i) / n);
    const Vec q = a + (b - a) * (std::min(double(i + 1), double(n)) / n);
    cv::line(img, v.fx(p), v.fx(q), c, thickness, cv::LINE_AA, kShift);
  }
}

// Tints where the robot's centre cannot go: every robot-level footprint grown by the
// robot radius (a disc, or a rounded rectangle: two grown rectangles and four corner
// discs) and a band of that width along the walls. This is what the planner plans in.
void draw_no_go(cv::Mat& img, const View& v, const World& w, const std::vector<Footprint>& fps,
                double r) {
  cv::Mat mask(img.size(), CV_8U, cv::Scalar(0));
  auto rect = [&](const Vec& c, const Vec& h, double yaw) {
    cv::fillConvexPoly(mask, rect_corners(v, c, h, yaw), cv::Scalar(255), cv::LINE_8, kShift);
  };
  auto disc = [&](const Vec& c, double radius_m) {
    cv::circle(mask, v.fx(c), v.len(radius_m), cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  };
  for (const Footprint& f : fps) {
    if (f.shape == Part::Shape::kCylinder) {
      disc(f.centre_m, f.radius_m + r);
      continue;
    }
    const Vec& h = f.half_extent_m;
    rect(f.centre_m, {h.x() + r, h.y()}, f.yaw_rad);
    rect(f.centre_m, {h.x(), h.y() + r}, f.yaw_rad);
    const Eigen::Rotation2Dd rot(f.yaw_rad);
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0})
        disc(f.centre_m + rot * Vec(sx * h.x(), sy * h.y()), r);
    }
  }
  const double sx = w.size_x_m, sy = w.size_y_m;
  rect({r / 2, sy / 2}, {r / 2, sy / 2}, 0.0);
  rect({sx - r / 2, sy / 2}, {r / 2, sy / 2}, 0.0);
  rect({sx / 2, r / 2}, {sx / 2, r / 2}, 0.0);
  rect({sx / 2, sy - r / 2}, {sx / 2, r / 2}, 0.0);
  cv::Mat tinted;
  cv::addWeighted(img, 0.75, cv::Mat(img.size(), img.type(), kNoGo), 0.25, 0.0, tinted);
  tinted.copyTo(img, mask);
}

// The grid's cells of one kind, clipped to the arena, as filled rectangles into `img`.
void fill_grid_cells(cv::Mat& img, const View& v, const World& w, const MapGridLayer& g,
                     MapGridLayer::Cell kind, const cv::Scalar& c) {
  const cv::Rect arena(v.px({0.0, w.size_y_m}), v.px({w.size_x_m, 0.0}));
  for (int r = 0; r < g.rows; ++r) {
    for (int col = 0; col < g.cols; ++col) {
      if (g.cells[static_cast<std::size_t>(r) * g.cols + col] != kind) continue;
      const Vec lo(g.min_x_m + col * g.cell_m, g.min_y_m + r * g.cell_m);
      const cv::Point2d a = v.px(lo), b = v.px(lo + Vec(g.cell_m, g.cell_m));
      const cv::Rect cell(
          cv::Point(static_cast<int>(std::lround(a.x)), static_cast<int>(std::lround(b.y))),
          cv::Point(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(a.y))));
      const cv::Rect in = cell & arena;
      if (in.area() > 0) img(in).setTo(c);
    }
  }
}

bool has_grid(const MapGridLayer& g) {
  return g.cols > 0 && g.rows > 0 && g.cell_m > 0.0 &&
         g.cells.size() == static_cast<std::size_t>(g.cols) * static_cast<std::size_t>(g.rows);
}

void draw_grid_layer(cv::Mat& img, const View& v, const World& w, const MapGridLayer& g) {
  fill_grid_cells(img, v, w, g, MapGridLayer::Cell::kUnknown, kGridUnknown);
  fill_grid_cells(img, v, w, g, MapGridLayer::Cell::kFree, kGridFree);
  fill_grid_cells(img, v, w, g, MapGridLayer::Cell::kOccupied, kGridOccupied);
  // The window's edge, where the arena goes on beyond it: the floor there is not "unknown"
  // but outside the grid.
  const Vec lo(g.min_x_m, g.min_y_m);
  const Vec hi = lo + Vec(g.cols * g.cell_m, g.rows * g.cell_m);
  const Vec a(std::max(lo.x(), 0.0), std::max(lo.y(), 0.0));
  const Vec b(std::min(hi.x(), w.size_x_m), std::min(hi.y(), w.size_y_m));
  if (a.x() < b.x() && a.y() < b.y()) {
    for (const auto& [p, q] : {std::pair{Vec(lo.x(), a.y()), Vec(lo.x(), b.y())},
                               std::pair{Vec(hi.x(), a.y()), Vec(hi.x(), b.y())},
                               std::pair{Vec(a.x(), lo.y()), Vec(b.x(), lo.y())},
                               std::pair{Vec(a.x(), hi.y()), Vec(b.x(), hi.y())}}) {
      const bool inside = p.x() >= 0.0 && p.x() <= w.size_x_m && p.y() >= 0.0 &&
                          p.y() <= w.size_y_m && q.x() >= 0.0 && q.x() <= w.size_x_m &&
                          q.y() >= 0.0 && q.y() <= w.size_y_m;
      if (inside) dashed_line(img, v, p, q, kGridOccupied, 1, 0.1);
    }
  }
}

// Occupied cells again over the obstacles, half transparent: where the grid and the world
// agree the obstacle shows purple, a cell off every obstacle stands out.
void draw_grid_occupied_over(cv::Mat& img, const View& v, const World& w, const MapGridLayer& g) {
  cv::Mat over = img.clone();
  fill_grid_cells(over, v, w, g, MapGridLayer::Cell::kOccupied, kGridOccupied);
  cv::addWeighted(over, 0.55, img, 0.45, 0.0, img);
}

void draw_grid_and_walls(cv::Mat& img, const View& v, const World& w) {
  for (int i = 0; i <= static_cast<int>(std::floor(w.size_x_m)); ++i) {
    cv::line(img, v.fx({double(i), 0.0}), v.fx({double(i), w.size_y_m}), kGridLine, 1, cv::LINE_AA,
             kShift);
    const cv::Point2d p = v.px({double(i), 0.0});
    text(img, std::to_string(i), {int(p.x) - 4, int(p.y) + 26}, 0.4, kText);
  }
  for (int i = 0; i <= static_cast<int>(std::floor(w.size_y_m)); ++i) {
    cv::line(img, v.fx({0.0, double(i)}), v.fx({w.size_x_m, double(i)}), kGridLine, 1, cv::LINE_AA,
             kShift);
    const cv::Point2d p = v.px({0.0, double(i)});
    text(img, std::to_string(i), {int(p.x) - 26, int(p.y) + 4}, 0.4, kText);
  }
  // Walls drawn just outside the border: their inner faces are the arena's edges.
  const double t = 0.08;
  const auto pts = rect_corners(v, {w.size_x_m / 2, w.size_y_m / 2},
                                {w.size_x_m / 2 + t / 2, w.size_y_m / 2 + t / 2}, 0.0);
  cv::polylines(img, pts, true, kWall, std::max(2, static_cast<int>(t * v.ppm())), cv::LINE_AA,
                kShift);
}

void draw_obstacles(cv::Mat& img, const View& v, const World& w, double t_s) {
  std::vector<PlacedPart> parts;
  place_parts(w, t_s, parts);
  // Paint low parts first so the head ends up on top, as seen from above.
  std::stable_sort(parts.begin(), parts.end(), [](const PlacedPart& a, const PlacedPart& b) {
    return a.part->z_min_m < b.part->z_min_m;
  });
  for (const Obstacle& o : w.obstacles) {
    if (!o.moving()) continue;
    for (std::size_t k = 1; k < o.waypoints_m.size(); ++k) {
      dashed_line(img, v, o.waypoints_m[k - 1], o.waypoints_m[k], kPerson, 2, 0.08);
    }
    for (const Vec& p : o.waypoints_m)
      cv::circle(img, v.fx(p), v.len(0.04), kPerson, cv::FILLED, cv::LINE_AA, kShift);
    // A reactive walker that was stepped: where it actually walked (solid, thin).
    if (o.stepped()) {
      std::vector<cv::Point> walked;
      for (const Pose2d& q : o.track.poses)
        walked.push_back(v.fx({q.x_m, q.y_m}));
      cv::polylines(img, walked, false, kPerson, 2, cv::LINE_AA, kShift);
    }
  }
  for (const PlacedPart& p : parts) {
    const Footprint f = footprint_of(p);
    if (p.kind == ObstacleKind::kPerson) {
      draw_footprint(img, v, f, bgr(p.part->colour), kPerson, 2);
    } else {
      // Boxes and pillars: the kind colour, lightened, with the part's own colour as a core
      // so the map stays readable and still hints at what the camera sees.
      const cv::Scalar fill = 0.55 * kind_colour(p.kind) + 0.45 * cv::Scalar(255, 255, 255);
      draw_footprint(img, v, f, fill, kind_colour(p.kind), 3);
    }
  }
  for (const Obstacle& o : w.obstacles) {
    const Pose2d pose = obstacle_pose_at(o, t_s);
    const cv::Point2d c = v.px({pose.x_m, pose.y_m});
    if (o.kind == ObstacleKind::kPerson) {
      // A nose tick shows which way the person faces (or walks).
      const Vec dir(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
      const Vec base(pose.x_m, pose.y_m);
      cv::line(img, v.fx(base + 0.10 * dir), v.fx(base + 0.26 * dir), kPerson, 3, cv::LINE_AA,
               kShift);
    }
    std::string label = std::to_string(o.id);
    if (o.moving()) label += ": " + fmt_num(std::round(o.speed_m_s * 10) / 10) + " m/s";
    if (o.reactive()) label += ", reactive";
    // Up and to the right, just outside the obstacle, so the outline does not cover it.
    const int off = static_cast<int>((0.75 * bounding_radius_m(o) + 0.1) * v.ppm());
    text(img, label, {int(c.x) + off, int(c.y) - off}, 0.45, kind_colour(o.kind), 1);
  }
}

bool any_walked(const World& w) {
  return std::any_of(w.obstacles.begin(), w.obstacles.end(),
                     [](const Obstacle& o) { return o.stepped(); });
}

// Per track, where its sigma is within max_marked_sigma_m: the trail (a thin line through its
// samples, a dot every trail_every_s, hollow while tentative), and every arrow_every_s and at
// its last sample, when confirmed, its position with the sigma ring, the velocity arrow and
// the predicted path (dashed, to where constant velocity takes it in predict_s); its id by
// the last such sample.
void draw_tracks(cv::Mat& img, const View& v, const MapTracksLayer& layer) {
  std::map<std::uint32_t, std::vector<const MapTrackSample*>> by_id;
  for (const MapTrackSample& s : layer.samples) {
    if (std::isfinite(s.position_m.x()) && std::isfinite(s.position_m.y()))
      by_id[s.id].push_back(&s);
  }
  for (auto& [id, track] : by_id) {
    std::stable_sort(
        track.begin(), track.end(),
        [](const MapTrackSample* a, const MapTrackSample* b) { return a->t_s < b->t_s; });
    // The trail only where the track was sure of itself: coasting unseen, it drifts along
    // its last velocity, and that is the motion model's line, not the person's.
    auto sure = [&](const MapTrackSample* s) { return s->sigma_m <= layer.max_marked_sigma_m; };
    for (std::size_t i = 1; i < track.size(); ++i) {
      if (sure(track[i - 1]) && sure(track[i])) {
        cv::line(img, v.fx(track[i - 1]->position_m), v.fx(track[i]->position_m), kTrack, 1,
                 cv::LINE_AA, kShift);
      }
    }
    double last_dot_s = -1e300, last_arrow_s = -1e300;
    for (std::size_t i = 0; i < track.size(); ++i) {
      const MapTrackSample& s = *track[i];
      const bool last = i + 1 == track.size();
      if (sure(&s) && (s.t_s >= last_dot_s + layer.trail_every_s - 1e-9 || last)) {
        last_dot_s = s.t_s;
        cv::circle(img, v.fx(s.position_m), v.len(0.025), kTrack, s.confirmed ? cv::FILLED : 1,
                   cv::LINE_AA, kShift);
      }
      if (!s.confirmed || !sure(&s) ||
          !(s.t_s >= last_arrow_s + layer.arrow_every_s - 1e-9 || last))
        continue;
      last_arrow_s = s.t_s;
      const Vec p = s.position_m;
      Vec vel = s.velocity_m_s;
      if (!std::isfinite(vel.x()) || !std::isfinite(vel.y())) vel = Vec::Zero();
      if (s.sigma_m > 0.0)
        cv::circle(img, v.fx(p), v.len(s.sigma_m), kTrackPredicted, 1, cv::LINE_AA, kShift);
      if (vel.norm() > 0.05) {
        const Vec end = p + layer.predict_s * vel;
        dashed_line(img, v, p, end, kTrackPredicted, 2, 0.05);
        cv::circle(img, v.fx(end), v.len(0.03), kTrackPredicted, 2, cv::LINE_AA, kShift);
        cv::arrowedLine(img, v.fx(p), v.fx(p + kTrackArrowS * vel), kTrack, 2, cv::LINE_AA, kShift,
                        0.35);
      }
      cv::circle(img, v.fx(p), v.len(0.05), kTrack, cv::FILLED, cv::LINE_AA, kShift);
    }
    // Named where it was last sure of itself, if it was ever confirmed (tentative ones come
    // and go).
    const auto named = std::find_if(track.rbegin(), track.rend(), sure);
    if (named != track.rend() &&
        std::any_of(track.begin(), track.end(),
                    [](const MapTrackSample* s) { return s->confirmed; })) {
      const cv::Point2d c = v.px((*named)->position_m);
      text(img, "T" + std::to_string(id), {int(c.x) + 8, int(c.y) + 18}, 0.45, kTrack, 1);
    }
  }
}

void draw_robot(cv::Mat& img, const View& v, const Pose2d& pose, const cv::Scalar& c, double r) {
  const Vec p(pose.x_m, pose.y_m);
  cv::circle(img, v.fx(p), v.len(r), 0.35 * c + 0.65 * cv::Scalar(255, 255, 255), cv::FILLED,
             cv::LINE_AA, kShift);
  cv::circle(img, v.fx(p), v.len(r), c, 2, cv::LINE_AA, kShift);
  const Vec dir(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
  cv::arrowedLine(img, v.fx(p), v.fx(p + 0.32 * dir), c, 2, cv::LINE_AA, kShift, 0.3);
}

void draw_goal(cv::Mat& img, const View& v, const World& w) {
  cv::Mat overlay = img.clone();
  cv::circle(overlay, v.fx(w.goal_m), v.len(w.goal_radius_m), kGoal, cv::FILLED, cv::LINE_AA,
             kShift);
  cv::addWeighted(overlay, 0.25, img, 0.75, 0.0, img);
  cv::circle(img, v.fx(w.goal_m), v.len(w.goal_radius_m), kGoal, 2, cv::LINE_AA, kShift);
  const double s = 0.08;
  cv::line(img, v.fx(w.goal_m + Vec(-s, -s)), v.fx(w.goal_m + Vec(s, s)), kGoal, 2, cv::LINE_AA,
           kShift);
  cv::line(img, v.fx(w.goal_m + Vec(-s, s)), v.fx(w.goal_m + Vec(s, -s)), kGoal, 2, cv::LINE_AA,
           kShift);
}

void draw_path(cv::Mat& img, const View& v, const std::vector<Vec>& path, const cv::Scalar& c,
               int thickness, bool dots) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    cv::line(img, v.fx(path[i - 1]), v.fx(path[i]), c, thickness, cv::LINE_AA, kShift);
  }
  if (!dots) return;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    cv::circle(img, v.fx(path[i]), v.len(0.025), c, cv::FILLED, cv::LINE_AA, kShift);
  }
}

struct LegendEntry {
  enum class Swatch { kFill, kLine, kDashed, kRing };
  Swatch swatch;
  cv::Scalar colour;
  std::string label;
};

void draw_legend(cv::Mat& img, int x, int y, const std::vector<LegendEntry>& entries) {
  cv::rectangle(img, {x - 12, y - 24}, {img.cols - 14, y + 26 * int(entries.size()) + 4},
                cv::Scalar(250, 250, 250), cv::FILLED);
  cv::rectangle(img, {x - 12, y - 24}, {img.cols - 14, y + 26 * int(entries.size()) + 4},
                cv::Scalar(190, 190, 190), 1);
  text(img, "Legend", {x, y - 6}, 0.5, kText, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const int cy = y + 14 + 26 * int(i);
    switch (e.swatch) {
      case LegendEntry::Swatch::kFill:
        cv::rectangle(img, {x, cy - 8}, {x + 26, cy + 8}, e.colour, cv::FILLED);
        break;
      case LegendEntry::Swatch::kLine:
        cv::line(img, {x, cy}, {x + 26, cy}, e.colour, 3, cv::LINE_AA);
        break;
      case LegendEntry::Swatch::kDashed:
        for (int k = 0; k < 26; k += 8)
          cv::line(img, {x + k, cy}, {x + k + 4, cy}, e.colour, 2, cv::LINE_AA);
        break;
      case LegendEntry::Swatch::kRing:
        cv::circle(img, {x + 13, cy}, 8, e.colour, 2, cv::LINE_AA);
        break;
    }
    text(img, e.label, {x + 36, cy + 5}, 0.45, kText, 1);
  }
}

void draw_scale_bar(cv::Mat& img, const View& v, int x, int y) {
  const int len = static_cast<int>(std::lround(v.ppm()));
  cv::rectangle(img, {x, y}, {x + len / 2, y + 6}, kText, cv::FILLED);
  cv::rectangle(img, {x + len / 2, y}, {x + len, y + 6}, kText, 1);
  text(img, "0", {x - 4, y + 22}, 0.4, kText);
  text(img, "0.5", {x + len / 2 - 10, y + 22}, 0.4, kText);
  text(img, "1 m", {x + len - 8, y + 22}, 0.4, kText);
}

}  // namespace

cv::Mat render_map(const World& w, const MapImageOptions& options) {
  const double ppm = std::clamp(options.px_per_m, 10.0, 400.0);
  const double sx = std::clamp(w.size_x_m, 0.5, 50.0);
  const double sy = std::clamp(w.size_y_m, 0.5, 50.0);
  const int left = 50, top = 70, bottom = 70, legend_w = 340;
  const int width = left + static_cast<int>(std::ceil(sx * ppm)) + 30 + legend_w;
  const int height = std::max(top + static_cast<int>(std::ceil(sy * ppm)) + bottom, 520);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  World clamped = w;
  clamped.size_x_m = sx;
  clamped.size_y_m = sy;
  const View v(clamped, ppm, left, top);

  cv::rectangle(img, v.px({0.0, sy}), v.px({sx, 0.0}), kFloor, cv::FILLED);
  const bool grid = has_grid(options.grid);
  if (grid) draw_grid_layer(img, v, clamped, options.grid);
  draw_grid_and_walls(img, v, clamped);
  if (options.draw_no_go_zone) {
    draw_no_go(img, v, clamped,
               robot_level_footprints(clamped, options.t_s, options.robot, Movers::kInclude),
               options.robot.radius_m);
  }
  PlanResult plan;
  PlannerOptions plan_options;
  plan_options.robot = options.robot;
  if (options.draw_shortest_path) plan = plan_start_to_goal(clamped, plan_options);
  draw_obstacles(img, v, clamped, options.t_s);
  if (grid) draw_grid_occupied_over(img, v, clamped, options.grid);
  draw_goal(img, v, clamped);
  if (plan.feasible) draw_path(img, v, plan.path_m, kPlan, 2, true);
  if (options.driven_path_m.size() >= 2)
    draw_path(img, v, options.driven_path_m, kDriven, 2, false);
  if (!options.tracks.samples.empty()) {  // clipped to the arena: a track may stray past a wall
    cv::Mat over = img.clone();
    draw_tracks(over, v, options.tracks);
    const cv::Rect arena = cv::Rect(v.px({0.0, sy}), v.px({sx, 0.0})) & cv::Rect({}, img.size());
    over(arena).copyTo(img(arena));
  }
  draw_robot(img, v, w.start, kStart, options.robot.radius_m);
  const cv::Point2d sp = v.px({w.start.x_m, w.start.y_m});
  text(img, "start", {int(sp.x) + 18, int(sp.y) + 30}, 0.5, kStart, 1);
  const cv::Point2d gp = v.px(w.goal_m);
  text(img, "goal", {int(gp.x) - 60, int(gp.y) - 16}, 0.5, kGoal, 1);

  int persons = 0, boxes = 0, pillars = 0, walkers = 0;
  for (const Obstacle& o : w.obstacles) {
    persons += o.kind == ObstacleKind::kPerson;
    boxes += o.kind == ObstacleKind::kBox;
    pillars += o.kind == ObstacleKind::kPillar;
    walkers += o.moving();
  }
  const std::string title = options.title.empty() ? w.name : options.title;
  text(img, title, {left, 30}, 0.75, kText, 2);
  auto n_of = [](int n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::string sub = fmt_num(w.size_x_m) + " x " + fmt_num(w.size_y_m) + " m, " +
                    n_of(static_cast<int>(w.obstacles.size()), "obstacle", "obstacles") + " (" +
                    n_of(persons, "person", "persons") + ", " + n_of(boxes, "box", "boxes") + ", " +
                    n_of(pillars, "pillar", "pillars") +
                    (walkers > 0 ? ", " + std::to_string(walkers) + " walking" : "") + ")";
  text(img, sub, {left, 55}, 0.5, kText, 1);

  std::vector<LegendEntry> legend{
      {LegendEntry::Swatch::kFill, kPerson, "person (parts seen from above)"},
      {LegendEntry::Swatch::kFill, kBox, "box"},
      {LegendEntry::Swatch::kFill, kPillar, "pillar"},
      {LegendEntry::Swatch::kDashed, kPerson, "walking path"},
      {LegendEntry::Swatch::kFill, 0.5 * kNoGo + 0.5 * kFloor, "no-go for robot centre"},
      {LegendEntry::Swatch::kRing, kStart,
       "start, " + fmt_m2(options.robot.radius_m) + " footprint"},
      {LegendEntry::Swatch::kRing, kGoal, "goal, r = " + fmt_num(w.goal_radius_m) + " m"},
  };
  if (any_walked(w)) {
    legend.insert(legend.begin() + 4,
                  {LegendEntry::Swatch::kLine, kPerson, "walked (reactive walker)"});
  }
  if (options.draw_shortest_path) {
    legend.push_back({LegendEntry::Swatch::kLine, kPlan,
                      plan.feasible
                          ? "shortest path " + fmt_num(std::round(plan.length_m * 100) / 100) + " m"
                          : "no path!"});
  }
  if (options.driven_path_m.size() >= 2) {
    legend.push_back(
        {LegendEntry::Swatch::kLine, kDriven,
         "driven path " +
             fmt_num(std::round(polyline_length_m(options.driven_path_m) * 100) / 100) + " m"});
  }
  if (grid) {
    legend.push_back({LegendEntry::Swatch::kFill, kGridFree, options.grid.label + ": free"});
    legend.push_back({LegendEntry::Swatch::kFill, kGridUnknown, options.grid.label + ": unknown"});
    legend.push_back(
        {LegendEntry::Swatch::kFill, kGridOccupied, options.grid.label + ": occupied"});
  }
  if (!options.tracks.samples.empty()) {
    const MapTracksLayer& t = options.tracks;
    legend.push_back({LegendEntry::Swatch::kFill, kTrack,
                      t.label + ", every " + fmt_num(t.trail_every_s) + " s"});
    legend.push_back({LegendEntry::Swatch::kLine, kTrack,
                      "its velocity (arrow: " + fmt_num(kTrackArrowS) + " s of it)"});
    legend.push_back({LegendEntry::Swatch::kDashed, kTrackPredicted,
                      "predicted " + fmt_num(t.predict_s) + " s, sigma ring"});
  }
  const int lx = left + static_cast<int>(std::ceil(sx * ppm)) + 50;
  draw_legend(img, lx, top + 20, legend);
  draw_scale_bar(img, v, lx, top + 20 + 26 * int(legend.size()) + 40);
  return img;
}

int map_legend_rows(const World& w, const MapImageOptions& options) {
  return 7 + (any_walked(w) ? 1 : 0) + (options.draw_shortest_path ? 1 : 0) +
         (options.driven_path_m.size() >= 2 ? 1 : 0) + (has_grid(options.grid) ? 3 : 0) +
         (options.tracks.samples.empty() ? 0 : 3);
}

std::string write_map_png(const World& w, const std::string& path, const MapImageOptions& options) {
  try {
    const cv::Mat img = render_map(w, options);
    if (!cv::imwrite(path, img)) return "cannot write map image \"" + path + "\"";
  } catch (const cv::Exception& e) {
    return "cannot write map image \"" + path + "\": " + e.what();
  }
  return {};
}

}  // namespace parallax::sim
