#include "sim_hal/world/obstacle_motion.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::sim {

double walk_length_m(const Obstacle& o) {
  double total_m = 0.0;
  for (std::size_t i = 1; i < o.waypoints_m.size(); ++i) {
    total_m += (o.waypoints_m[i] - o.waypoints_m[i - 1]).norm();
  }
  return total_m;
}

std::vector<double> walk_breakpoints_s(const Obstacle& o, double t0_s, double t1_s) {
  std::vector<double> out;
  if (!o.moving() || !(t1_s > t0_s)) return out;
  if (o.stepped()) {
    // The track's step times (linear and constant-heading in between), up to its end.
    const double dt = o.track.step_s;
    const auto last = static_cast<double>(o.track.poses.size() - 1);
    const double k_end = std::min(std::floor(t1_s / dt), last);
    for (double k = std::max(std::floor(t0_s / dt), 0.0); k <= k_end; k += 1.0) {
      const double t = k * dt;
      if (t > t0_s && t < t1_s) out.push_back(t);
    }
    return out;
  }
  const double total_m = walk_length_m(o);
  if (total_m <= 1e-9) return out;
  // obstacle_pose_at holds still before t = 0, then walks the polyline forth and back:
  // arc length s = speed * t, period 2 L. Direction changes happen at the waypoints'
  // arc positions on the way out (cum_i) and on the way back (2 L - cum_i).
  std::vector<double> offsets_m;
  double cum_m = 0.0;
  offsets_m.push_back(0.0);
  for (std::size_t i = 1; i < o.waypoints_m.size(); ++i) {
    cum_m += (o.waypoints_m[i] - o.waypoints_m[i - 1]).norm();
    offsets_m.push_back(cum_m);
    if (i + 1 < o.waypoints_m.size()) offsets_m.push_back(2.0 * total_m - cum_m);
  }
  const double period_m = 2.0 * total_m;
  const double s0_m = o.speed_m_s * std::max(t0_s, 0.0);
  const double s1_m = o.speed_m_s * std::max(t1_s, 0.0);
  const auto k0 = static_cast<long long>(std::floor(s0_m / period_m));
  const auto k1 = static_cast<long long>(std::floor(s1_m / period_m));
  for (long long k = k0; k <= k1; ++k) {
    for (double off_m : offsets_m) {
      const double t = (static_cast<double>(k) * period_m + off_m) / o.speed_m_s;
      if (t > t0_s && t < t1_s) out.push_back(t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace parallax::sim
