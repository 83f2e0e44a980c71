// How a DiffDrivePlant is driven and which effects it models. The physical values come
// from config::RobotParams; these are the simulation's choices.
#pragma once

#include <cstdint>

#include "sim_hal/plant/wheel_pair.hpp"

namespace parallax::sim {

enum class InputMode : std::uint8_t {
  kVoltage,     // motor terminal voltages in, wheel speeds follow the motor dynamics
  kWheelSpeed,  // wheel speeds imposed (closed-form tests, scripted driving)
};

struct PlantOptions {
  InputMode mode = InputMode::kVoltage;
  // RK4 step: advance_s() splits a duration into equal steps no longer than this. 1 kHz is
  // ~18 steps per motor time constant, where RK4's error is far below the encoder's.
  double substep_s = 1e-3;
  // Each wheel also carries the robot's mass and yaw inertia (the wheels are coupled
  // through the chassis). Off: each wheel sees only the motor's reflected inertia, the
  // textbook τ = J·R/(kt·ke + b·R).
  bool chassis_inertia = true;
  // Longitudinal slip factor s per wheel: the contact point moves at (1 − s)·r·ω while the
  // encoder sees ω, so odometry over-estimates the distance. 0 = rolling without slip.
  WheelPair<double> slip{};
  double encoder_noise_ticks = 0.0;  // 1σ edge jitter per sample; 0 = quantisation only
  std::uint64_t seed = 1;            // encoder noise
};

}  // namespace parallax::sim
