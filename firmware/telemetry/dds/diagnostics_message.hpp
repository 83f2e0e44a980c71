// DiagnosticsSample + the DDS layer's own input/output counters ->
// diagnostic_msgs/DiagnosticArray, in fixed storage (no allocation after construction).
//
// Statuses (ROS convention "<node>: <component>", hardware_id "parallax"):
//   parallax: safety supervisor  level from the sample; state, last_cause, transitions
//   parallax: timing             deadline misses per task; <stage>_{mean,p99,max}_us
//   parallax: perception         frames, frames_dropped
//   parallax: can                rx/tx frames, errors, E2E CRC and counter errors
//   parallax: commands           rejected inputs per reason, accepted goals and estops,
//                                DDS write failures, telemetry records dropped
// Counters are cumulative since start; a WARN level means "non-zero since start".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "firmware/telemetry/dds/input_validation.hpp"
#include "firmware/telemetry/dds/telemetry_samples.hpp"

namespace parallax::telemetry::dds {

struct CommandStats {
  RejectionCounters rejected{};
  std::uint64_t goals_accepted = 0;
  std::uint64_t estops_accepted = 0;
  std::uint64_t write_failures = 0;
};

inline constexpr std::size_t kDiagStatuses = 5;
inline constexpr std::size_t kDiagMaxValues = 4 + 3 * kMaxStages;
inline constexpr std::size_t kDiagKeyChars = 40;
inline constexpr std::size_t kDiagValueChars = 48;

class DiagnosticsMessage {
 public:
  DiagnosticsMessage() = default;
  DiagnosticsMessage(const DiagnosticsMessage&) = delete;
  DiagnosticsMessage& operator=(const DiagnosticsMessage&) = delete;

  // Valid until the next fill(). Values that do not fit are truncated, never overflow.
  const diagnostic_msgs_msg_dds__DiagnosticArray_& fill(const DiagnosticsSample& s,
                                                        const CommandStats& c);

 private:
  struct Status {
    std::array<diagnostic_msgs_msg_dds__KeyValue_, kDiagMaxValues> kv{};
    std::array<std::array<char, kDiagKeyChars>, kDiagMaxValues> keys{};
    std::array<std::array<char, kDiagValueChars>, kDiagMaxValues> values{};
    std::array<char, kDiagValueChars> message{};
    std::size_t count = 0;
  };
  diagnostic_msgs_msg_dds__DiagnosticStatus_& begin(std::size_t i, const char* name,
                                                    DiagLevel level);
  void add(std::size_t status, const char* key, const char* fmt, ...)
      __attribute__((format(printf, 4, 5)));
  void add_u64(std::size_t status, const char* key, std::uint64_t v);
  void finish(std::size_t status);

  diagnostic_msgs_msg_dds__DiagnosticArray_ msg_{};
  std::array<diagnostic_msgs_msg_dds__DiagnosticStatus_, kDiagStatuses> statuses_{};
  std::array<Status, kDiagStatuses> storage_{};
};

}  // namespace parallax::telemetry::dds
