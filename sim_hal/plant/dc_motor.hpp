// The DC motor and its driver, referred to the wheel shaft, as pure functions of the
// configuration: the plant integrates them, the tests compare against the closed forms and
// the motor controllers derive their PI gains from them (so nothing is tuned twice).
#pragma once

#include "firmware/config/robot_params.hpp"

namespace parallax::sim {

struct MotorOutput {
  double voltage_v = 0.0;  // terminal voltage after the supply clamp
  double current_a = 0.0;  // after the driver's current limit
  double torque_nm = 0.0;
  bool voltage_limited = false;
  bool current_limited = false;
};

// Armature inductance is neglected (electrical time constant ≪ mechanical), so the
// current follows the voltage at once: i = (u − ke·ω)/R, then the driver clamps it.
// kt = ke in SI units (config: torque_constant_nm_a doubles as V·s/rad).
MotorOutput dc_motor(const config::Motor& m, double command_v, double omega_rad_s);

// Linearised first-order response of one wheel with inertia `inertia_kg_m2` (no clamps):
// J·dω/dt = kt·(u − ke·ω)/R − b·ω, i.e. ω(s)/u(s) = K / (τ·s + 1).
double motor_time_constant_s(const config::Motor& m, double inertia_kg_m2);
double motor_dc_gain_rad_s_per_v(const config::Motor& m);
double motor_steady_omega_rad_s(const config::Motor& m, double voltage_v);

}  // namespace parallax::sim
