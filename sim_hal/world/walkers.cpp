#include "sim_hal/world/walkers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/obstacles.hpp"

namespace parallax::sim {
namespace {

using Vec = Eigen::Vector2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Walkers avoid every part up to about hip height (legs, boxes, pillars, a standing
// person's legs and torso), not only what the 0.30 m robot can touch.
constexpr double kWalkerAvoidHeight_m = 1.0;
constexpr double kMinTtc_s = 1e-3;                    // the cost of a velocity already in contact
constexpr int kHeadings = 16;                         // sampled directions about the preferred one
constexpr double kSpeedLevels[] = {0.33, 0.67, 1.0};  // × top speed, plus the preferred

// First τ ≥ 0 at which two circles, centres `d` apart (other − self), closing with velocity
// w (self − other), come within r_m; 0 if already within and closing, ∞ if never.
double time_to_collision_s(const Vec& d, const Vec& w, double r_m) {
  const double c = d.squaredNorm() - r_m * r_m;
  const double b = d.dot(w);
  if (c <= 0.0) return b > 0.0 ? 0.0 : kInf;
  if (b <= 0.0) return kInf;
  const double a = w.squaredNorm();
  const double disc = b * b - a * c;
  if (disc < 0.0) return kInf;
  return (b - std::sqrt(disc)) / a;
}

// Time until a circle of radius r at p moving with v reaches a wall of the arena.
double wall_ttc_s(const Vec& p, const Vec& v, double r, double size_x_m, double size_y_m) {
  double t = kInf;
  auto axis = [&](double x, double vx, double hi) {
    if (vx < 0.0) t = std::min(t, std::max(x - r, 0.0) / -vx);
    if (vx > 0.0) t = std::min(t, std::max(hi - r - x, 0.0) / vx);
  };
  axis(p.x(), v.x(), size_x_m);
  axis(p.y(), v.y(), size_y_m);
  return t;
}

struct Agent {
  Vec p{0, 0};
  Vec v{0, 0};
  double yaw = 0.0;
  double r = 0.0;
  bool reactive = false;
  std::size_t obstacle = 0;
};

struct StepContext {
  const World& w;
  const RobotSeen& robot;
  const WalkerParams& p;
  const std::vector<Footprint>& statics;
  const std::vector<Agent>& agents;
  double t_s;
};

// The walker's preferred velocity: towards its target waypoint at its own speed. Moves the
// target on (back and forth along the list) when reached.
Vec preferred_velocity(Obstacle& o, const Vec& pos, bool robot_near_target, const WalkerParams& p) {
  WalkerTrack& tr = o.track;
  const std::size_t n = o.waypoints_m.size();
  for (int guard = 0; guard < 2; ++guard) {
    const double d = (o.waypoints_m[tr.target] - pos).norm();
    // A robot standing on the target: people give up on that point and turn back.
    if (d > p.waypoint_reached_m && !(robot_near_target && d < 1.0)) break;
    if (tr.target + 1 >= n) tr.direction = -1;
    if (tr.target == 0) tr.direction = 1;
    tr.target = static_cast<std::size_t>(static_cast<long>(tr.target) + tr.direction);
    robot_near_target = false;
  }
  const Vec to = o.waypoints_m[tr.target] - pos;
  const double d = to.norm();
  if (d < 1e-9) return {0, 0};
  return (o.speed_m_s * std::min(1.0, d / (o.speed_m_s * p.step_s + 1e-9))) * to / d;
}

// 1 / time-to-collision cost terms of velocity c for agent a (without the weight).
// Static obstacles and walls count up to static_horizon_s ahead.
double collision_cost(const StepContext& s, const Agent& a, const Vec& c, bool sees_robot,
                      const std::vector<const Footprint*>& near_statics, double static_horizon_s) {
  double cost = 0.0;
  auto add = [&](double ttc, double horizon) {
    if (ttc < horizon) cost = std::max(cost, 1.0 / std::max(ttc, kMinTtc_s));
  };
  if (sees_robot) {
    add(time_to_collision_s(s.robot.position_m - a.p, c - s.robot.velocity_m_s,
                            a.r + s.robot.radius_m + s.p.personal_space_m),
        s.p.horizon_s);
  }
  for (const Agent& b : s.agents) {
    if (&b == &a) continue;
    const Vec d = b.p - a.p;
    if (d.norm() > s.p.sight_range_m || !walker_sees(a.p, a.yaw, b.p, s.p)) continue;
    // Reciprocal: another reactive walker takes half of the avoidance.
    const Vec w = b.reactive ? Vec(2.0 * c - a.v - b.v) : Vec(c - b.v);
    add(time_to_collision_s(d, w, a.r + b.r + s.p.walker_gap_m), s.p.horizon_s);
  }
  const double h = static_horizon_s;
  for (const Footprint* f : near_statics) {
    if (signed_distance_m(*f, a.p) < a.r) {
      // Already touching: only moving away is free.
      const Vec away = a.p - closest_point_m(*f, a.p);
      add(c.dot(away) < 0.0 ? 0.0 : kInf, h);
      continue;
    }
    if (const auto tau = sweep_footprint(*f, a.p, c * h, a.r)) add(*tau * h, h);
  }
  add(wall_ttc_s(a.p, c, a.r, s.w.size_x_m, s.w.size_y_m), h);
  return cost;
}

// The velocity agent a steers towards this step.
Vec choose_velocity(const StepContext& s, const Agent& a, Obstacle& o) {
  WalkerTrack& tr = o.track;
  const double robot_d = (s.robot.position_m - a.p).norm();
  if (robot_d <= s.p.sight_range_m && walker_sees(a.p, a.yaw, s.robot.position_m, s.p))
    tr.robot_seen_s = s.t_s;
  const bool sees_robot = s.t_s - tr.robot_seen_s <= s.p.memory_s;
  const double keep_m = a.r + s.robot.radius_m + s.p.personal_space_m;
  const bool robot_near_target =
      sees_robot && (o.waypoints_m[tr.target] - s.robot.position_m).norm() < keep_m;
  Vec v_pref = preferred_velocity(o, a.p, robot_near_target, s.p);  // returned as is when free
  const double top = s.p.max_speed_factor * o.speed_m_s;
  std::vector<const Footprint*> near;
  const double reach_m = a.r + top * s.p.static_horizon_s;
  for (const Footprint& f : s.statics) {
    if (signed_distance_m(f, a.p) < reach_m) near.push_back(&f);
  }
  // The polyline keeps clear of static obstacles and walls up to its waypoints (the
  // generators check it), so on the way to the target they count only up to it.
  const double to_target_s =
      (o.waypoints_m[tr.target] - a.p).norm() / std::max(v_pref.norm(), 1e-9);
  const double h_pref = std::min(s.p.static_horizon_s, to_target_s);
  if (collision_cost(s, a, v_pref, sees_robot, near, h_pref) == 0.0) return v_pref;
  Vec best = v_pref;
  double best_cost = kInf;
  const double base = v_pref.norm() > 1e-9 ? std::atan2(v_pref.y(), v_pref.x()) : a.yaw;
  auto consider = [&](const Vec& c) {
    const double h = c == v_pref ? h_pref : s.p.static_horizon_s;
    const double cost =
        (c - v_pref).norm() + s.p.avoid_weight * collision_cost(s, a, c, sees_robot, near, h);
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  };
  consider(v_pref);
  consider(a.v);
  consider({0, 0});
  for (int k = 0; k < kHeadings; ++k) {
    const double h = base + 2.0 * std::numbers::pi * k / kHeadings;
    const Vec dir(std::cos(h), std::sin(h));
    for (double level : kSpeedLevels)
      consider(level * top * dir);
    consider(o.speed_m_s * dir);
  }
  return best;
}

}  // namespace

bool walker_sees(const Eigen::Vector2d& walker_m, double yaw_rad, const Eigen::Vector2d& target_m,
                 const WalkerParams& p) {
  const Vec d = target_m - walker_m;
  const double dist = d.norm();
  if (dist > p.sight_range_m) return false;
  if (dist < 1e-9) return true;
  const Vec facing(std::cos(yaw_rad), std::sin(yaw_rad));
  return facing.dot(d) >= dist * std::cos(p.sight_half_angle_rad) - 1e-12;
}

bool has_reactive_walkers(const World& w) {
  return std::any_of(w.obstacles.begin(), w.obstacles.end(),
                     [](const Obstacle& o) { return o.reactive(); });
}

void reset_walkers(World& w) {
  for (Obstacle& o : w.obstacles)
    o.track = {};
}

void advance_walkers(World& w, double t_s, const RobotSeen& robot, const WalkerParams& p) {
  // Called every plant tick: when the tracks already cover t_s, return before allocating.
  const auto first = std::find_if(w.obstacles.begin(), w.obstacles.end(),
                                  [](const Obstacle& o) { return o.reactive(); });
  if (first == w.obstacles.end()) return;
  if (const WalkerTrack& tr = first->track;
      !tr.poses.empty() && static_cast<double>(tr.poses.size() - 1) * tr.step_s >= t_s - 1e-9)
    return;
  std::vector<std::size_t> reactive;
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    if (w.obstacles[i].reactive()) reactive.push_back(i);
  }
  if (reactive.empty()) return;
  for (std::size_t i : reactive) {
    Obstacle& o = w.obstacles[i];
    if (!o.track.poses.empty()) continue;
    o.track = {};
    o.track.step_s = p.step_s;
    o.track.poses.push_back(polyline_pose_at(o, 0.0));
    const Vec first = o.waypoints_m[1] - o.waypoints_m[0];
    o.track.velocity_m_s = first.norm() > 1e-9 ? Vec(o.speed_m_s * first.normalized()) : Vec(0, 0);
  }
  const WalkerTrack& lead = w.obstacles[reactive.front()].track;
  const double dt = lead.step_s;
  auto covered_s = [&] { return static_cast<double>(lead.poses.size() - 1) * dt; };
  if (covered_s() >= t_s - 1e-9) return;
  const std::vector<Footprint> statics =
      robot_level_footprints(w, 0.0, {0.0, kWalkerAvoidHeight_m}, Movers::kExclude);
  std::vector<Agent> agents;
  std::vector<Vec> chosen;
  while (covered_s() < t_s - 1e-9) {
    const std::size_t k = lead.poses.size() - 1;
    const double t_k = static_cast<double>(k) * dt;
    agents.clear();
    for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
      const Obstacle& o = w.obstacles[i];
      if (!o.moving()) continue;
      Agent a;
      a.obstacle = i;
      a.r = bounding_radius_m(o);
      a.reactive = o.reactive();
      if (a.reactive) {
        const Pose2d& q = o.track.poses[k];
        a.p = {q.x_m, q.y_m};
        a.yaw = q.yaw_rad;
        a.v = o.track.velocity_m_s;
      } else {
        const Pose2d q = polyline_pose_at(o, t_k);
        const Pose2d q2 = polyline_pose_at(o, t_k + 1e-3);
        a.p = {q.x_m, q.y_m};
        a.yaw = q.yaw_rad;
        a.v = Vec(q2.x_m - q.x_m, q2.y_m - q.y_m) / 1e-3;
      }
      agents.push_back(a);
    }
    const StepContext s{w, robot, p, statics, agents, t_k};
    chosen.assign(agents.size(), Vec(0, 0));
    for (std::size_t j = 0; j < agents.size(); ++j) {
      if (agents[j].reactive)
        chosen[j] = choose_velocity(s, agents[j], w.obstacles[agents[j].obstacle]);
    }
    for (std::size_t j = 0; j < agents.size(); ++j) {
      const Agent& a = agents[j];
      if (!a.reactive) continue;
      Obstacle& o = w.obstacles[a.obstacle];
      Vec dv = chosen[j] - a.v;
      const double dv_max = p.max_accel_m_s2 * dt;
      if (dv.norm() > dv_max) dv *= dv_max / dv.norm();
      Vec v = a.v + dv;
      const double top = p.max_speed_factor * o.speed_m_s;
      if (v.norm() > top) v *= top / v.norm();
      Vec q = a.p + v * dt;
      q.x() = std::clamp(q.x(), a.r, std::max(a.r, w.size_x_m - a.r));
      q.y() = std::clamp(q.y(), a.r, std::max(a.r, w.size_y_m - a.r));
      v = (q - a.p) / dt;
      const double yaw = v.norm() > 0.05 ? std::atan2(v.y(), v.x()) : a.yaw;
      o.track.velocity_m_s = v;
      o.track.poses.push_back({q.x(), q.y(), yaw});
    }
  }
}

}  // namespace parallax::sim
