// The motor controller's velocity loop: PI from speed error to motor voltage.
//
// Anti-windup: while the output is saturated in the direction the error pushes (supply
// clamp, or the driver's current limit), the integral does not integrate the error; it
// follows the measured speed through the plant model instead (dI = dω/K). Why: with
// pole–zero-cancelling gains the integral of a settled loop equals ω/K plus a disturbance
// part, and keeping exactly that relation through a saturation means the loop leaves it
// on its designed first-order path. Freezing the integral instead (plain conditional
// integration) leaves it inconsistent with the speed, and the mismatch then decays with
// the slow plant pole: a tail of ~0.4 s after a full-speed brake. With plant gain 0 the
// integral just freezes.
#pragma once

namespace parallax::sim {

struct PiGains {
  double kp_v_per_rad_s = 0.0;
  double ki_v_per_rad = 0.0;            // V per (rad/s · s)
  double max_output_v = 0.0;            // output clamp ±max_output_v (the supply)
  double plant_gain_rad_s_per_v = 0.0;  // K of the plant, for the anti-windup (0: freeze)
};

class PiController {
 public:
  explicit PiController(PiGains gains) : gains_(gains) {}

  // One update of dt_s. `external_limit` is the sign of a saturation the output clamp does
  // not see (the driver's current limit: +1 while it clips positive current, −1 negative,
  // 0 none); it is treated like the output clamp.
  double update(double setpoint_rad_s, double measured_rad_s, double dt_s, int external_limit = 0);
  void reset();

  [[nodiscard]] double integral_v() const { return integral_v_; }
  [[nodiscard]] bool saturated() const { return saturated_; }
  [[nodiscard]] const PiGains& gains() const { return gains_; }

 private:
  PiGains gains_;
  double integral_v_ = 0.0;
  double last_measured_rad_s_ = 0.0;
  bool has_last_ = false;
  bool saturated_ = false;
};

// Gains by pole–zero cancellation for a first-order plant ω/u = K/(τ·s + 1): the PI zero
// cancels the plant pole and the closed loop becomes first order with time constant
// `closed_loop_s`: kp = τ/(K·T), ki = 1/(K·T).
PiGains pi_gains_first_order(double plant_gain_rad_s_per_v, double plant_tau_s,
                             double closed_loop_s, double max_output_v);

}  // namespace parallax::sim
