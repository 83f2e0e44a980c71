#include "sim_hal/world/world_check.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/text_format.hpp"

namespace parallax::sim {
namespace {

constexpr double kTol_m = 1e-9;  // round-off allowance for parts flush with a wall

bool finite(const Eigen::Vector2d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

class Checker {
 public:
  explicit Checker(const World& w) : w_(w) {}
  [[nodiscard]] const std::string& error() const { return error_; }

  // Records the first failure only; later checks become no-ops.
  bool fail(const std::string& path, const std::string& what) {
    if (error_.empty()) error_ = path + ": " + what;
    return false;
  }
  bool finite_num(const std::string& path, double v) {
    return std::isfinite(v) || fail(path, "must be a finite number");
  }
  bool positive(const std::string& path, double v) {
    if (!finite_num(path, v)) return false;
    return v > 0.0 || fail(path, "must be > 0, got " + fmt_num(v));
  }
  bool in_range(const std::string& path, double v, double lo, double hi) {
    if (!finite_num(path, v)) return false;
    return (v >= lo && v <= hi) ||
           fail(path, "must be in [" + fmt_num(lo) + ", " + fmt_num(hi) + "], got " + fmt_num(v));
  }
  bool inside(const std::string& path, const Eigen::Vector2d& p) {
    if (!finite(p)) return fail(path, "must be finite numbers");
    const bool ok = p.x() > 0.0 && p.x() < w_.size_x_m && p.y() > 0.0 && p.y() < w_.size_y_m;
    return ok || fail(path, fmt_point(p) + " is outside the arena " + arena());
  }
  bool box_inside(const std::string& path, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                  const char* what) {
    const bool ok = lo.x() >= -kTol_m && lo.y() >= -kTol_m && hi.x() <= w_.size_x_m + kTol_m &&
                    hi.y() <= w_.size_y_m + kTol_m;
    return ok || fail(path, std::string(what) + " reaches outside the arena " + arena() +
                                " (spans x " + fmt_num(lo.x()) + ".." + fmt_num(hi.x()) + ", y " +
                                fmt_num(lo.y()) + ".." + fmt_num(hi.y()) + ")");
  }
  std::string arena() const {
    return "[0, " + fmt_num(w_.size_x_m) + "] x [0, " + fmt_num(w_.size_y_m) + "] m";
  }

 private:
  const World& w_;
  std::string error_;
};

bool check_part(Checker& c, const Part& p, const std::string& path) {
  if (p.shape == Part::Shape::kCylinder) {
    if (!c.positive(path + ".radius_m", p.radius_m)) return false;
  } else {
    if (!c.positive(path + ".half_extent_m[0]", p.half_extent_m.x())) return false;
    if (!c.positive(path + ".half_extent_m[1]", p.half_extent_m.y())) return false;
    if (!c.finite_num(path + ".yaw_rad", p.yaw_rad)) return false;
  }
  if (!finite(p.centre_m)) return c.fail(path + ".centre_m", "must be finite numbers");
  if (!c.finite_num(path + ".z_min_m", p.z_min_m)) return false;
  if (!(p.z_min_m >= 0.0))
    return c.fail(path + ".z_min_m", "must be >= 0, got " + fmt_num(p.z_min_m));
  if (!c.finite_num(path + ".z_max_m", p.z_max_m)) return false;
  if (!(p.z_max_m > p.z_min_m)) {
    return c.fail(path + ".z_max_m",
                  "must be > z_min_m (" + fmt_num(p.z_min_m) + "), got " + fmt_num(p.z_max_m));
  }
  return true;
}

bool check_obstacle(Checker& c, const Obstacle& o, const std::string& path) {
  if (o.id <= 0) return c.fail(path + ".id", "must be > 0, got " + std::to_string(o.id));
  if (!c.inside(path + ".position_m", o.position_m)) return false;
  if (!c.finite_num(path + ".yaw_rad", o.yaw_rad)) return false;
  if (o.parts.empty()) return c.fail(path + ".parts", "must hold at least one part");
  for (std::size_t k = 0; k < o.parts.size(); ++k) {
    if (!check_part(c, o.parts[k], path + ".parts[" + std::to_string(k) + "]")) return false;
  }
  if (!c.in_range(path + ".speed_m_s", o.speed_m_s, 0.0, 3.0)) return false;
  if (o.speed_m_s > 0.0 && o.waypoints_m.size() < 2) {
    return c.fail(path + ".waypoints_m", "a moving obstacle needs at least 2 waypoints");
  }
  if (o.walker == WalkerBehaviour::kReactive && !o.moving()) {
    return c.fail(path + ".walker",
                  "\"reactive\" is for a walking obstacle (2+ waypoints and speed_m_s > 0)");
  }
  for (std::size_t k = 0; k < o.waypoints_m.size(); ++k) {
    const std::string wp = path + ".waypoints_m[" + std::to_string(k) + "]";
    if (!c.inside(wp, o.waypoints_m[k])) return false;
    if (o.moving()) {
      // Heading varies along the walk, so use the rotation-free bounding circle.
      const double r = bounding_radius_m(o);
      const Eigen::Vector2d rr(r, r);
      if (!c.box_inside(wp, o.waypoints_m[k] - rr, o.waypoints_m[k] + rr, "the walking obstacle")) {
        return false;
      }
    }
  }
  if (o.moving()) return true;
  const Eigen::Rotation2Dd rot(o.yaw_rad);
  for (std::size_t k = 0; k < o.parts.size(); ++k) {
    const Part& p = o.parts[k];
    PlacedPart pp;
    pp.part = &p;
    pp.centre_m = o.position_m + rot * p.centre_m;
    pp.yaw_rad = o.yaw_rad + p.yaw_rad;
    const auto [lo, hi] = bounds_m(footprint_of(pp));
    if (!c.box_inside(path + ".parts[" + std::to_string(k) + "]", lo, hi, "footprint")) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string check_world(const World& w) {
  Checker c(w);
  if (!c.in_range("size_x_m", w.size_x_m, 0.5, kMaxArenaSide_m)) return c.error();
  if (!c.in_range("size_y_m", w.size_y_m, 0.5, kMaxArenaSide_m)) return c.error();
  if (!c.positive("wall_height_m", w.wall_height_m)) return c.error();
  if (!c.inside("start", {w.start.x_m, w.start.y_m})) return c.error();
  if (!c.finite_num("start.yaw_rad", w.start.yaw_rad)) return c.error();
  if (!c.inside("goal_m", w.goal_m)) return c.error();
  if (!c.positive("goal_radius_m", w.goal_radius_m)) return c.error();
  if (!c.in_range("light_level", w.light_level, 0.5, 1.5)) return c.error();
  std::map<int, std::size_t> first_use;
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    const std::string path = "obstacles[" + std::to_string(i) + "]";
    const Obstacle& o = w.obstacles[i];
    const auto [it, fresh] = first_use.emplace(o.id, i);
    if (!fresh) {
      return path + ".id: " + std::to_string(o.id) + " is already used by obstacles[" +
             std::to_string(it->second) + "]";
    }
    if (!check_obstacle(c, o, path)) return c.error();
  }
  return {};
}

}  // namespace parallax::sim
