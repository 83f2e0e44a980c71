#include "firmware/control/actions.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/control/reward.hpp"

namespace parallax::control {

BodyVelocity action_velocity(std::size_t action, double heading_error_rad, const ActionConfig& c) {
  const std::size_t a = action < kActions ? action : kActions / 2;
  const double omega = c.angular_rad_s[a];
  double factor = c.min_speed_fraction;
  if (std::isfinite(heading_error_rad)) {
    const double predicted = heading_error_rad - omega * c.decision_period_s;
    factor = std::clamp(heading_factor(predicted), c.min_speed_fraction, 1.0);
  }
  return {c.v_base_m_s * factor, omega};
}

}  // namespace parallax::control
