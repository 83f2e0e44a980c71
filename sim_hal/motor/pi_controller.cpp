#include "sim_hal/motor/pi_controller.hpp"

#include <algorithm>

namespace parallax::sim {

double PiController::update(double setpoint_rad_s, double measured_rad_s, double dt_s,
                            int external_limit) {
  const double error = setpoint_rad_s - measured_rad_s;
  const double p_v = gains_.kp_v_per_rad_s * error;
  const double max_v = gains_.max_output_v;
  const double unclamped_v = p_v + integral_v_;
  const int clamp_limit = unclamped_v > max_v ? 1 : (unclamped_v < -max_v ? -1 : 0);
  const bool pushes_into_limit =
      (clamp_limit > 0 && error > 0.0) || (clamp_limit < 0 && error < 0.0) ||
      (external_limit > 0 && error > 0.0) || (external_limit < 0 && error < 0.0);
  double next_v = integral_v_;
  if (pushes_into_limit) {
    if (gains_.plant_gain_rad_s_per_v > 0.0 && has_last_) {
      next_v += (measured_rad_s - last_measured_rad_s_) / gains_.plant_gain_rad_s_per_v;
    }
  } else if (dt_s > 0.0) {
    next_v += gains_.ki_v_per_rad * error * dt_s;
  }
  // The integral alone never needs more than the full output range.
  integral_v_ = std::clamp(next_v, -max_v, max_v);
  last_measured_rad_s_ = measured_rad_s;
  has_last_ = true;
  saturated_ = clamp_limit != 0 || external_limit != 0;
  return std::clamp(p_v + integral_v_, -max_v, max_v);
}

void PiController::reset() {
  integral_v_ = 0.0;
  has_last_ = false;
  saturated_ = false;
}

PiGains pi_gains_first_order(double plant_gain_rad_s_per_v, double plant_tau_s,
                             double closed_loop_s, double max_output_v) {
  PiGains g;
  g.kp_v_per_rad_s = plant_tau_s / (plant_gain_rad_s_per_v * closed_loop_s);
  g.ki_v_per_rad = 1.0 / (plant_gain_rad_s_per_v * closed_loop_s);
  g.max_output_v = max_output_v;
  g.plant_gain_rad_s_per_v = plant_gain_rad_s_per_v;
  return g;
}

}  // namespace parallax::sim
