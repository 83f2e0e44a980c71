#include "sim_hal/plant/dc_motor.hpp"

#include <algorithm>

namespace parallax::sim {

MotorOutput dc_motor(const config::Motor& m, double command_v, double omega_rad_s) {
  MotorOutput o;
  o.voltage_v = std::clamp(command_v, -m.supply_voltage_v, m.supply_voltage_v);
  o.voltage_limited = o.voltage_v != command_v;
  const double ke = m.torque_constant_nm_a;
  const double free_current_a = (o.voltage_v - ke * omega_rad_s) / m.resistance_ohm;
  o.current_a = std::clamp(free_current_a, -m.max_current_a, m.max_current_a);
  o.current_limited = o.current_a != free_current_a;
  o.torque_nm = m.torque_constant_nm_a * o.current_a;
  return o;
}

double motor_time_constant_s(const config::Motor& m, double inertia_kg_m2) {
  const double k = m.torque_constant_nm_a;
  return inertia_kg_m2 * m.resistance_ohm / (k * k + m.viscous_friction_nm_s * m.resistance_ohm);
}

double motor_dc_gain_rad_s_per_v(const config::Motor& m) {
  const double k = m.torque_constant_nm_a;
  return k / (k * k + m.viscous_friction_nm_s * m.resistance_ohm);
}

double motor_steady_omega_rad_s(const config::Motor& m, double voltage_v) {
  return motor_dc_gain_rad_s_per_v(m) * voltage_v;
}

}  // namespace parallax::sim
