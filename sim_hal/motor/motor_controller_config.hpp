// Parameters of an emulated motor controller. Everything derives from the robot's
// configuration and the DBC (message periods), so the defaults need no tuning of their
// own: only the closed-loop speed time constant is a choice made here.
#pragma once

#include "firmware/config/robot_params.hpp"
#include "hal/clock.hpp"
#include "sim_hal/motor/pi_controller.hpp"

namespace parallax::sim {

struct MotorControllerConfig {
  hal::TimeNs command_timeout_ns = 200 * hal::kNsPerMs;   // brake without a valid command
  hal::TimeNs feedback_period_ns = 10 * hal::kNsPerMs;    // WHEEL_FB_L/R
  hal::TimeNs heartbeat_period_ns = 100 * hal::kNsPerMs;  // MC_HEARTBEAT_L/R
  hal::TimeNs speed_window_ns = 10 * hal::kNsPerMs;       // encoder speed estimate
  double max_wheel_rad_s = 20.0;                          // setpoints are clamped to ±this
  PiGains gains{};
  // Stall: the driver current-limits while the wheel stays slower than stall_omega_rad_s
  // for stall_time_ns. Reported (FaultStall, heartbeat FAULT), the loop keeps running.
  double stall_omega_rad_s = 0.5;
  hal::TimeNs stall_time_ns = 300 * hal::kNsPerMs;
  std::int32_t encoder_ticks_per_rev = 4096;
  // WHEEL_CMD freshness (firmware/can/SECOC.md, "Trips and synchronisation"): commands are
  // accepted only after an authentic SECOC_SYNC; syncs below secoc_sync_floor (one more
  // than the last sync accepted before a restart, from the node's non-volatile storage;
  // 0: none) are replays.
  bool secoc_require_sync = true;
  std::uint64_t secoc_sync_floor = 0;
};

// Defaults for `params`. The PI is designed for a wheel of inertia design_inertia_kg_m2
// (DiffDrivePlant::straight_line_inertia_kg_m2() for the plant it drives) to give a
// first-order closed loop of closed_loop_s.
MotorControllerConfig motor_controller_config(const config::RobotParams& params,
                                              double design_inertia_kg_m2,
                                              double closed_loop_s = 0.03);

}  // namespace parallax::sim
