// builtin_interfaces/Time <-> nanoseconds. ROS 2 time is {int32 sec, uint32 nanosec} with
// nanosec in [0, 1e9): -1.5 s is {-2, 500000000}. Pure functions (validation uses them).
#pragma once

#include <cstdint>
#include <optional>

namespace parallax::telemetry::dds {

struct RosTime {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

inline constexpr std::int64_t kRosNsPerS = 1'000'000'000;

// Saturates at the int32 seconds range (year 2038 for epoch times).
constexpr RosTime to_ros_time(std::int64_t t_ns) {
  std::int64_t sec = t_ns / kRosNsPerS;
  std::int64_t rem = t_ns % kRosNsPerS;
  if (rem < 0) {
    rem += kRosNsPerS;
    --sec;
  }
  if (sec > INT32_MAX) return {INT32_MAX, static_cast<std::uint32_t>(kRosNsPerS - 1)};
  if (sec < INT32_MIN) return {INT32_MIN, 0};
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

// Empty when nanosec is out of range (a malformed stamp, not a time).
constexpr std::optional<std::int64_t> from_ros_time(std::int32_t sec, std::uint32_t nanosec) {
  if (nanosec >= static_cast<std::uint32_t>(kRosNsPerS)) return std::nullopt;
  return static_cast<std::int64_t>(sec) * kRosNsPerS + static_cast<std::int64_t>(nanosec);
}

}  // namespace parallax::telemetry::dds
