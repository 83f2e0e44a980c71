#include "sim_hal/motor/motor_controller_config.hpp"

#include <cmath>

#include "firmware/can/protocol.hpp"
#include "sim_hal/plant/dc_motor.hpp"

namespace parallax::sim {

namespace {

hal::TimeNs cycle_ns(std::uint32_t id, hal::TimeNs fallback_ns) {
  const can::MessageSpec* m = can::find_message(id);
  return m != nullptr && m->cycle_ms > 0 ? m->cycle_ms * hal::kNsPerMs : fallback_ns;
}

}  // namespace

MotorControllerConfig motor_controller_config(const config::RobotParams& params,
                                              double design_inertia_kg_m2, double closed_loop_s) {
  MotorControllerConfig c;
  c.command_timeout_ns =
      static_cast<hal::TimeNs>(std::llround(params.timing.motor_command_timeout_s * 1e9));
  c.feedback_period_ns = cycle_ns(can::ids::kWheelFbLeft, c.feedback_period_ns);
  c.heartbeat_period_ns = cycle_ns(can::ids::kHeartbeatLeft, c.heartbeat_period_ns);
  c.max_wheel_rad_s = params.limits.max_wheel_rad_s;
  c.encoder_ticks_per_rev = params.chassis.encoder_ticks_per_rev;
  c.gains = pi_gains_first_order(motor_dc_gain_rad_s_per_v(params.motor),
                                 motor_time_constant_s(params.motor, design_inertia_kg_m2),
                                 closed_loop_s, params.motor.supply_voltage_v);
  return c;
}

}  // namespace parallax::sim
