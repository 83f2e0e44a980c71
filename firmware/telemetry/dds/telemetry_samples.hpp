// What DdsTelemetry publishes, as plain values (no DDS types, no firmware record types), so
// any producer can fill them: the firmware's telemetry sink, the simulator, a test.
// Times are in the caller's clock (see input_validation.hpp on time bases); units in names.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"

namespace parallax::telemetry::dds {

struct OdomSample {
  hal::TimeNs stamp_ns = 0;
  double x_m = 0.0;  // world (odom) frame
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double v_m_s = 0.0;  // measured body velocity (base_link frame)
  double w_rad_s = 0.0;
  // Diagonal variances of x, y, yaw and of v, w; 0 = not estimated. The other covariance
  // entries are published as 0 (z, roll, pitch are fixed by the ground: also 0).
  double var_x_m2 = 0.0;
  double var_y_m2 = 0.0;
  double var_yaw_rad2 = 0.0;
  double var_v_m2_s2 = 0.0;
  double var_w_rad2_s2 = 0.0;
};

inline constexpr std::size_t kDecisionStateSize = 7;
inline constexpr std::size_t kDecisionActions = 5;

struct DecisionSample {
  hal::TimeNs stamp_ns = 0;  // capture time of the frame decided on
  std::uint64_t decision_index = 0;
  std::array<float, kDecisionStateSize> state{};
  std::array<float, kDecisionActions> q_values{};
  std::uint8_t action = 0;
  double v_m_s = 0.0;
  double w_rad_s = 0.0;
};

inline constexpr std::size_t kMaxPublishedDetections = 32;  // = perception::kMaxDetections

struct DetectionSample {
  // Box corners in left-image pixels (x0 <= x1, y0 <= y1).
  float x0_px = 0.0F;
  float y0_px = 0.0F;
  float x1_px = 0.0F;
  float y1_px = 0.0F;
  float score = 0.0F;
  std::uint8_t class_id = 0;  // perception::DetectorClass
  // Stereo depth of the object and where that puts it in base_link; valid=false: no depth.
  bool has_position = false;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
};

struct DetectionsSample {
  hal::TimeNs stamp_ns = 0;  // capture time of the frame
  std::array<DetectionSample, kMaxPublishedDetections> items{};
  std::size_t count = 0;
};

inline constexpr std::size_t kMaxStages = 8;

struct StageLatency {
  const char* name = "";  // static string, e.g. "detector"
  double mean_us = 0.0;
  double p99_us = 0.0;  // < 0: not measured (left out of the message)
  double max_us = 0.0;
};

// diagnostic_msgs/DiagnosticStatus levels.
enum class DiagLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };

struct DiagnosticsSample {
  hal::TimeNs stamp_ns = 0;
  // Safety supervisor (exec::to_string of its state and of the last transition's cause).
  const char* supervisor_state = "";
  const char* last_cause = "";
  DiagLevel supervisor_level = DiagLevel::kOk;
  std::uint32_t supervisor_transitions = 0;
  // Timing.
  std::uint64_t control_deadline_misses = 0;
  std::uint64_t perception_deadline_misses = 0;
  std::array<StageLatency, kMaxStages> stages{};
  std::size_t stage_count = 0;
  // Perception.
  std::uint64_t frames = 0;
  std::uint64_t frames_dropped = 0;
  // CAN and its end-to-end protection.
  std::uint64_t can_rx_frames = 0;
  std::uint64_t can_tx_frames = 0;
  std::uint64_t can_errors = 0;
  std::uint64_t e2e_crc_errors = 0;
  std::uint64_t e2e_counter_errors = 0;
  // The telemetry queue (records dropped because the drain thread fell behind).
  std::uint64_t telemetry_dropped = 0;
};

}  // namespace parallax::telemetry::dds
