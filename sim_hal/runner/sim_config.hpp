// Configuration of one parallax-sim run (command-line options map onto it 1:1).
#pragma once

#include <cstdint>
#include <string>

namespace parallax::sim {

enum class SimClockMode : std::uint8_t {
  kLockstep,  // the simulator owns time and waits for the firmware each step
  kRealtime,  // time follows CLOCK_MONOTONIC (optionally scaled)
};

struct SimConfig {
  std::string world_spec = "paper6x6";  // see make_world.hpp
  std::string can_spec = "udp:sim";     // udp:NAME or socketcan:IFACE
  SimClockMode clock = SimClockMode::kLockstep;
  std::string channel = "sim";  // names the camera and lockstep shared memory
  double duration_s = 120.0;    // simulated time limit
  double camera_rate_hz = 10.0;
  bool stop_at_goal = true;
  double realtime_speed = 1.0;
  double attach_timeout_s = 30.0;    // lockstep: how long to wait for a firmware
  double firmware_timeout_s = 10.0;  // lockstep: real time a firmware step may take
  double encoder_noise_ticks = 0.0;
  double render_noise_sigma = 2.0;
  std::string can_log_path;     // candump log of every frame on the bus
  std::string report_path;      // JSON summary
  std::string map_path;         // top-down PNG with the driven path
  std::string trajectory_path;  // JSON samples (t, x, y, yaw) at 100 Hz
  bool quiet = false;
};

}  // namespace parallax::sim
