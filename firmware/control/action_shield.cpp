#include "firmware/control/action_shield.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace parallax::control {
namespace {

// True when a front probe of the footprint at (x, y, th) lies in space no view saw free.
bool enters_unseen(const ViewMemory& views, const Pose2& start, double x, double y, double th,
                   const ShieldConfig& c) {
  constexpr std::array<double, 3> kProbeRad{0.0, 0.5235987755982988, -0.5235987755982988};
  const double r = c.footprint_radius_m;
  const double exempt = r + c.unseen_exempt_m;
  for (const double phi : kProbeRad) {
    const double px = x + r * std::cos(th + phi);
    const double py = y + r * std::sin(th + phi);
    const double ex = px - start.x_m;
    const double ey = py - start.y_m;
    if (ex * ex + ey * ey <= exempt * exempt) continue;
    if (!views.seen_free(px, py)) return true;
  }
  return false;
}

// The SectorMemory's points as a probe, in squared metres (the comparisons the memory shield
// has always made, so its results are unchanged by the probe interface).
class MemoryProbe final : public ContactProbe {
 public:
  explicit MemoryProbe(const SectorMemory& memory) : memory_(memory) {}
  [[nodiscard]] double measure(double distance_m) const override { return distance_m * distance_m; }
  [[nodiscard]] bool nearer_than(double x_m, double y_m, double limit) const override {
    const std::size_t n = memory_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const MemoryPoint& p = memory_.point(i);
      const double dx = p.x_m - x_m;
      const double dy = p.y_m - y_m;
      if (dx * dx + dy * dy < limit) return true;
    }
    return false;
  }
  [[nodiscard]] double nearest(double x_m, double y_m, double limit) const override {
    double best = limit;
    const std::size_t n = memory_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const MemoryPoint& p = memory_.point(i);
      const double dx = p.x_m - x_m;
      const double dy = p.y_m - y_m;
      best = std::min(best, dx * dx + dy * dy);
    }
    return best;
  }

 private:
  const SectorMemory& memory_;
};

// The contact limit of a rollout, in the probe's measure: the reach (footprint + margin, plus
// margin_per_speed_s per m/s of the rollout's speed above the floor), and with
// contact_only_when_closer no farther than the start pose's nearest obstacle.
struct Reach {
  const ContactProbe& probe;
  double base_m;
  double per_speed_s;
  double floor_m_s;
  double start_limit;  // the start pose's nearest obstacle (measure), or +inf
  [[nodiscard]] double limit(double v_m_s) const {
    return std::min(probe.measure(base_m + per_speed_s * std::max(v_m_s - floor_m_s, 0.0)),
                    start_limit);
  }
};

Reach reach_for(const ContactProbe& obstacles, const Pose2& pose, const ShieldConfig& c,
                double floor_m_s, double v_top_m_s) {
  const double per_speed_s =
      std::isfinite(c.margin_per_speed_s) ? std::max(c.margin_per_speed_s, 0.0) : 0.0;
  Reach r{obstacles, c.footprint_radius_m + c.margin_m, per_speed_s, floor_m_s,
          std::numeric_limits<double>::infinity()};
  // Measured once, out to the largest reach any sample uses.
  if (c.contact_only_when_closer)
    r.start_limit = obstacles.nearest(pose.x_m, pose.y_m, r.limit(v_top_m_s));
  return r;
}

// First rollout step (1-based) whose pose touches an obstacle (nearer than the rollout's
// Reach limit, or a moving one where it will be) or enters unseen space; steps + 1 if none.
int first_contact(const Reach& reach, const ViewMemory* views, const Pose2& pose, double v_now,
                  double v_target, double omega, const ShieldConfig& c, int steps) {
  const ContactProbe& obstacles = reach.probe;
  // One reach for the whole rollout, of the faster of its start and its target speed.
  const double limit = reach.limit(std::max(v_now, v_target));
  const double dt = std::max(c.horizon_s, 0.0) / steps;
  const double dv = std::max(c.accel_m_s2, 1e-6) * dt;
  double x = pose.x_m;
  double y = pose.y_m;
  double th = pose.yaw_rad;
  double v = v_now;
  for (int s = 1; s <= steps; ++s) {
    const double v_next = std::clamp(v_target, v - dv, v + dv);
    const double vm = 0.5 * (v + v_next);
    const double thm = th + 0.5 * omega * dt;
    x += vm * dt * std::cos(thm);
    y += vm * dt * std::sin(thm);
    th += omega * dt;
    v = v_next;
    if (obstacles.nearer_than(x, y, limit)) return s;
    if (obstacles.touches_moving(x, y, s)) return s;
    if (views != nullptr && enters_unseen(*views, pose, x, y, th, c)) return s;
  }
  return steps + 1;
}

// ShieldConfig::keep_turn_direction_when_blocked, on a turn-in-place result.
void keep_turn_direction(ShieldResult& r, const ActionConfig& a, const ShieldConfig& c,
                         double omega_rad_s) {
  if (!std::isfinite(omega_rad_s) || std::fabs(omega_rad_s) < c.keep_turn_min_rad_s) return;
  auto sense = [](double w) { return (w > 0.0 ? 1 : 0) - (w < 0.0 ? 1 : 0); };
  const int turning = sense(omega_rad_s);
  bool any_same_sense = false;
  for (std::size_t k = 0; k < kActions; ++k) {
    any_same_sense = any_same_sense || (r.allowed[k] && sense(a.angular_rad_s[k]) == turning);
  }
  if (!any_same_sense) return;
  for (std::size_t k = 0; k < kActions; ++k) {
    if (sense(a.angular_rad_s[k]) != turning) r.allowed[k] = false;
  }
}

// ShieldConfig::person_stop_distance_m: no forward motion; once slow, the turns at v = 0
// whose rollout is free, else stopped.
ShieldResult person_stop(const Reach& reach, const ViewMemory* views, const Pose2& pose,
                         double v_now, const ActionConfig& a, const ShieldConfig& c, int steps,
                         double omega_rad_s) {
  ShieldResult r;
  r.contact_step.fill(0);
  r.speed_m_s.fill(0.0);
  const bool may_turn = v_now < c.person_turn_below_m_s;
  for (std::size_t k = 0; k < kActions && may_turn; ++k) {
    if (a.angular_rad_s[k] == 0.0) continue;
    r.contact_step[k] = first_contact(reach, views, pose, v_now, 0.0, a.angular_rad_s[k], c, steps);
    if (r.contact_step[k] > steps) {
      r.allowed[k] = true;
      r.turning_in_place = true;
    }
  }
  if (r.turning_in_place) {
    if (c.keep_turn_direction_when_blocked) keep_turn_direction(r, a, c, omega_rad_s);
    r.reason = ShieldReason::kPersonTurnInPlace;
    return r;
  }
  r.allowed[kActions / 2] = true;  // a mask keeps a bit set; the command is (0, 0)
  r.stopped = true;
  r.reason = ShieldReason::kPersonStopped;
  return r;
}

}  // namespace

bool person_ahead(const PersonSightings* people, const Pose2& pose, const ShieldConfig& c) {
  if (people == nullptr || !(c.person_stop_distance_m > 0.0)) return false;
  const double ahead_m = people->nearest_ahead_m(
      pose, c.footprint_radius_m + c.person_corridor_margin_m, c.person_moving_min_m_s > 0.0);
  return ahead_m - c.footprint_radius_m <= c.person_stop_distance_m;
}

const char* to_string(ShieldReason r) {
  switch (r) {
    case ShieldReason::kClear:
      return "clear";
    case ShieldReason::kGoverned:
      return "governed";
    case ShieldReason::kTurnInPlace:
      return "turn-in-place";
    case ShieldReason::kStoppedBlocked:
      return "stopped-blocked";
    case ShieldReason::kStoppedBadPose:
      return "stopped-bad-pose";
    case ShieldReason::kLatestContact:
      return "latest-contact";
    case ShieldReason::kPersonTurnInPlace:
      return "person-turn-in-place";
    case ShieldReason::kPersonStopped:
      return "person-stopped";
  }
  return "?";
}

ShieldResult shield_actions(const ContactProbe& obstacles, const Pose2& pose,
                            double heading_error_rad, double speed_m_s, const ActionConfig& a,
                            const ShieldConfig& c, const std::array<float, kActions>& q,
                            const ViewMemory* views, double omega_rad_s,
                            const PersonSightings* people) {
  ShieldResult r;
  const int steps = std::clamp(c.rollout_steps, 1, kMaxShieldSteps);
  const int levels = std::clamp(c.speed_levels, 1, kMaxSpeedLevels);
  const double v_now = std::isfinite(speed_m_s) ? std::max(speed_m_s, 0.0) : 0.0;
  const double floor_m_s = a.min_speed_fraction * a.v_base_m_s;
  if (c.stop_when_blocked &&
      !(std::isfinite(pose.x_m) && std::isfinite(pose.y_m) && std::isfinite(pose.yaw_rad))) {
    // No rollout means anything from a NaN pose: stand still (the straight action's bit).
    r.allowed[kActions / 2] = true;
    r.contact_step.fill(0);
    r.stopped = true;
    r.reason = ShieldReason::kStoppedBadPose;
    return r;
  }
  // Contact: nearer than the reach, and with contact_only_when_closer also nearer than the
  // start pose's nearest obstacle (the same probe query, so a sample at the start pose is
  // never nearer than itself).
  const Reach reach = reach_for(obstacles, pose, c, floor_m_s, std::max(a.v_base_m_s, v_now));
  if (person_ahead(people, pose, c))
    return person_stop(reach, views, pose, v_now, a, c, steps, omega_rad_s);
  bool changed = false;  // some action forbidden or slowed
  for (std::size_t k = 0; k < kActions; ++k) {
    const BodyVelocity bv = action_velocity(k, heading_error_rad, a);
    const double v_min = std::min(bv.v_m_s, floor_m_s);
    r.speed_m_s[k] = v_min;
    r.contact_step[k] = 0;
    for (int j = 0; j < levels; ++j) {
      const double v = levels == 1 ? bv.v_m_s : bv.v_m_s - (bv.v_m_s - v_min) * j / (levels - 1);
      const int contact = first_contact(reach, views, pose, v_now, v, bv.omega_rad_s, c, steps);
      r.contact_step[k] = contact;
      r.speed_m_s[k] = v;
      if (contact > steps) {
        r.allowed[k] = true;
        break;
      }
    }
    r.any_safe = r.any_safe || r.allowed[k];
    changed = changed || !r.allowed[k] || r.speed_m_s[k] != bv.v_m_s;
  }
  if (r.any_safe) {
    r.reason = changed ? ShieldReason::kGoverned : ShieldReason::kClear;
    return r;
  }
  if (c.turn_in_place_when_blocked) {
    for (std::size_t k = 0; k < kActions; ++k) {
      if (a.angular_rad_s[k] == 0.0) continue;
      if (first_contact(reach, views, pose, v_now, 0.0, a.angular_rad_s[k], c, steps) > steps) {
        r.allowed[k] = true;
        r.speed_m_s[k] = 0.0;
        r.contact_step[k] = steps + 1;
        r.turning_in_place = true;
      }
    }
    if (r.turning_in_place) {
      if (c.keep_turn_direction_when_blocked) keep_turn_direction(r, a, c, omega_rad_s);
      r.reason = ShieldReason::kTurnInPlace;
      return r;
    }
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < kActions; ++k) {
    if (r.contact_step[k] > r.contact_step[best] ||
        (r.contact_step[k] == r.contact_step[best] && q[k] > q[best]))
      best = k;
  }
  r.allowed[best] = true;
  r.reason = ShieldReason::kLatestContact;
  if (c.stop_when_blocked) {
    r.stopped = true;
    r.speed_m_s[best] = 0.0;
    r.reason = ShieldReason::kStoppedBlocked;
  }
  return r;
}

ShieldResult shield_actions(const SectorMemory& memory, const Pose2& pose, double heading_error_rad,
                            double speed_m_s, const ActionConfig& a, const ShieldConfig& c,
                            const std::array<float, kActions>& q, const ViewMemory* views,
                            double omega_rad_s, const PersonSightings* people) {
  return shield_actions(MemoryProbe(memory), pose, heading_error_rad, speed_m_s, a, c, q, views,
                        omega_rad_s, people);
}

std::size_t shielded_greedy(const std::array<float, kActions>& q, const ShieldResult& r) {
  std::size_t best = kActions;
  for (std::size_t k = 0; k < kActions; ++k) {
    if (!r.allowed[k]) continue;
    if (best == kActions || q[k] > q[best]) best = k;
  }
  return best == kActions ? kActions / 2 : best;
}

BodyVelocity shielded_velocity(std::size_t action, const ShieldResult& r, const ActionConfig& a) {
  if (r.stopped) return {0.0, 0.0};
  const std::size_t k = action < kActions ? action : kActions / 2;
  return {r.speed_m_s[k], a.angular_rad_s[k]};
}

ActionChoice choose_action(const std::array<float, kActions>& q, const ShieldResult* shield,
                           double heading_error_rad, const ActionConfig& a) {
  ActionChoice c;
  if (shield != nullptr) {
    c.action = shielded_greedy(q, *shield);
    c.velocity = shielded_velocity(c.action, *shield, a);
    return c;
  }
  c.action = 0;
  for (std::size_t k = 1; k < kActions; ++k) {
    if (q[k] > q[c.action]) c.action = k;
  }
  c.velocity = action_velocity(c.action, heading_error_rad, a);
  return c;
}

}  // namespace parallax::control
