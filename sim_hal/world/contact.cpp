#include "sim_hal/world/contact.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/obstacle_motion.hpp"

namespace parallax::sim {
namespace {

using Vec = Eigen::Vector2d;

// First τ in [0, 1] at which a + b τ is inside the axis-aligned box |x| <= h (slab test).
std::optional<double> sweep_point_aabb(const Vec& a, const Vec& b, const Vec& h) {
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 2; ++i) {
    if (b[i] == 0.0) {
      if (std::abs(a[i]) > h[i]) return std::nullopt;
      continue;
    }
    double t_in = (-h[i] - a[i]) / b[i];
    double t_out = (h[i] - a[i]) / b[i];
    if (t_in > t_out) std::swap(t_in, t_out);
    lo = std::max(lo, t_in);
    hi = std::min(hi, t_out);
    if (lo > hi) return std::nullopt;
  }
  return lo;
}

// First τ at which the robot centre a + b τ leaves [r, sx - r] × [r, sy - r].
std::optional<double> sweep_walls(const Vec& a, const Vec& b, double sx, double sy, double r) {
  const std::array<double, 2> lo{r, r};
  const std::array<double, 2> hi{sx - r, sy - r};
  double best = 2.0;
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (a[i] < lo[k] || a[i] > hi[k]) return 0.0;
    if (b[i] > 0.0) best = std::min(best, (hi[k] - a[i]) / b[i]);
    if (b[i] < 0.0) best = std::min(best, (lo[k] - a[i]) / b[i]);
  }
  if (best <= 1.0) return best;
  return std::nullopt;
}

// Earliest τ for one part given the robot centre relative to the obstacle's frame.
std::optional<double> sweep_part(const Part& p, const Vec& a, const Vec& b, double r) {
  if (p.shape == Part::Shape::kCylinder)
    return sweep_point_circle(a, b, p.centre_m, p.radius_m + r);
  const Eigen::Rotation2Dd inv(-p.yaw_rad);
  return sweep_point_rounded_box(inv * (a - p.centre_m), inv * b, p.half_extent_m, r);
}

void keep_earliest(Contact& best, const Contact& c) {
  if (c.hit && (!best.hit || c.t_s < best.t_s)) best = c;
}

}  // namespace

std::optional<double> sweep_point_circle(const Vec& a, const Vec& b, const Vec& centre,
                                         double radius_m) {
  const Vec d = a - centre;
  const double c = d.squaredNorm() - radius_m * radius_m;
  if (c <= 0.0) return 0.0;
  const double qa = b.squaredNorm();
  if (qa == 0.0) return std::nullopt;
  const double qb = d.dot(b);  // half of the usual B
  const double disc = qb * qb - qa * c;
  if (disc < 0.0) return std::nullopt;
  // Outside at τ = 0, so the smaller root is the entry; negative means moving away.
  const double tau = (-qb - std::sqrt(disc)) / qa;
  if (tau < 0.0 || tau > 1.0) return std::nullopt;
  return tau;
}

std::optional<double> sweep_point_rounded_box(const Vec& a, const Vec& b, const Vec& h, double r) {
  // The rounded box is the union of two grown rectangles and four corner discs; the first
  // entry into a union is the earliest first entry into any member.
  std::optional<double> best;
  auto take = [&](std::optional<double> t) {
    if (t && (!best || *t < *best)) best = t;
  };
  take(sweep_point_aabb(a, b, {h.x() + r, h.y()}));
  take(sweep_point_aabb(a, b, {h.x(), h.y() + r}));
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0})
      take(sweep_point_circle(a, b, {sx * h.x(), sy * h.y()}, r));
  }
  return best;
}

std::optional<double> sweep_footprint(const Footprint& f, const Vec& a, const Vec& b,
                                      double radius_m) {
  if (f.shape == Part::Shape::kCylinder) {
    return sweep_point_circle(a, b, f.centre_m, f.radius_m + radius_m);
  }
  const Eigen::Rotation2Dd inv(-f.yaw_rad);
  return sweep_point_rounded_box(inv * (a - f.centre_m), inv * b, f.half_extent_m, radius_m);
}

Contact first_contact_among(const std::vector<Footprint>& footprints, double size_x_m,
                            double size_y_m, const Vec& p0_m, const Vec& p1_m, double t0_s,
                            double t1_s, double radius_m) {
  t1_s = std::max(t1_s, t0_s);
  const Vec b = p1_m - p0_m;
  Contact best;
  auto report = [&](double tau, int id, const Footprint* f) {
    Contact c;
    c.hit = true;
    c.t_s = t0_s + tau * (t1_s - t0_s);
    c.robot_centre_m = p0_m + tau * b;
    c.obstacle_id = id;
    c.point_m = f != nullptr
                    ? closest_point_m(*f, c.robot_centre_m)
                    : wall_clearance(size_x_m, size_y_m, c.robot_centre_m, radius_m).nearest_m;
    keep_earliest(best, c);
  };
  if (auto tau = sweep_walls(p0_m, b, size_x_m, size_y_m, radius_m)) report(*tau, 0, nullptr);
  for (const Footprint& f : footprints) {
    std::optional<double> tau;
    if (f.shape == Part::Shape::kCylinder) {
      tau = sweep_point_circle(p0_m, b, f.centre_m, f.radius_m + radius_m);
    } else {
      const Eigen::Rotation2Dd inv(-f.yaw_rad);
      tau = sweep_point_rounded_box(inv * (p0_m - f.centre_m), inv * b, f.half_extent_m, radius_m);
    }
    if (tau) report(*tau, f.obstacle_id, &f);
  }
  return best;
}

Contact first_contact(const World& w, const Vec& p0_m, const Vec& p1_m, double t0_s, double t1_s,
                      const RobotDisc& robot, Movers movers) {
  t1_s = std::max(t1_s, t0_s);
  const double span_s = t1_s - t0_s;
  // Robot centre at time t (a frozen-time sweep when span_s == 0 maps τ straight through).
  auto robot_at = [&](double t) -> Vec {
    return span_s > 0.0 ? Vec(p0_m + (t - t0_s) / span_s * (p1_m - p0_m)) : p0_m;
  };
  Contact best =
      first_contact_among({}, w.size_x_m, w.size_y_m, p0_m, p1_m, t0_s, t1_s, robot.radius_m);
  for (const Obstacle& o : w.obstacles) {
    if (movers == Movers::kExclude && o.moving()) continue;
    std::vector<double> times{t0_s};
    for (double t : walk_breakpoints_s(o, t0_s, t1_s))
      times.push_back(t);
    times.push_back(t1_s);
    for (std::size_t k = 0; k + 1 < times.size(); ++k) {
      const double ta = times[k];
      const double tb = times[k + 1];
      if (k > 0 && tb <= ta) continue;
      if (best.hit && best.t_s < ta) break;  // cannot beat an earlier contact
      const Pose2d pa = obstacle_pose_at(o, ta);
      const Pose2d pb = obstacle_pose_at(o, tb);
      // Yaw is constant inside a piece; at its ends obstacle_pose_at may already report
      // the neighbouring piece's heading, so sample the middle.
      const double yaw = obstacle_pose_at(o, 0.5 * (ta + tb)).yaw_rad;
      const Vec qa(pa.x_m, pa.y_m);
      const Vec qb(pb.x_m, pb.y_m);
      const Vec ra = span_s > 0.0 ? robot_at(ta) : p0_m;
      const Vec rb = span_s > 0.0 ? robot_at(tb) : p1_m;
      const Eigen::Rotation2Dd inv(-yaw);
      const Vec a = inv * (ra - qa);
      const Vec b = inv * ((rb - qb) - (ra - qa));
      std::optional<double> tau;
      const Part* touched = nullptr;
      for (const Part& p : o.parts) {
        if (!can_touch_robot(p, robot.height_m)) continue;
        const auto t = sweep_part(p, a, b, robot.radius_m);
        if (t && (!tau || *t < *tau)) {
          tau = t;
          touched = &p;
        }
      }
      if (!tau) continue;
      Contact c;
      c.hit = true;
      c.t_s = ta + *tau * (tb - ta);
      c.robot_centre_m = ra + *tau * (rb - ra);
      c.obstacle_id = o.id;
      PlacedPart pp;
      pp.part = touched;
      pp.obstacle_id = o.id;
      pp.kind = o.kind;
      pp.centre_m = qa + *tau * (qb - qa) + Eigen::Rotation2Dd(yaw) * touched->centre_m;
      pp.yaw_rad = yaw + touched->yaw_rad;
      c.point_m = closest_point_m(footprint_of(pp), c.robot_centre_m);
      keep_earliest(best, c);
      break;  // later pieces of this obstacle come later in time
    }
  }
  return best;
}

double speed_into_contact_m_s(const Contact& c, const Eigen::Vector2d& robot_velocity_m_s) {
  const Vec towards = c.point_m - c.robot_centre_m;
  const double d = towards.norm();
  if (!(d > 1e-12)) return 0.0;
  return robot_velocity_m_s.dot(towards) / d;
}

bool robot_at_fault(const Contact& c, const Eigen::Vector2d& robot_velocity_m_s,
                    double threshold_m_s) {
  return c.hit && speed_into_contact_m_s(c, robot_velocity_m_s) > threshold_m_s;
}

}  // namespace parallax::sim
