#include "firmware/telemetry/dds/diagnostics_message.hpp"

#include <cinttypes>
#include <cstdarg>
#include <cstdio>

#include "firmware/telemetry/dds/ros_messages.hpp"

namespace parallax::telemetry::dds {

namespace {
enum StatusIndex : std::size_t { kSupervisor, kTiming, kPerception, kCan, kCommands };
}  // namespace

diagnostic_msgs_msg_dds__DiagnosticStatus_& DiagnosticsMessage::begin(std::size_t i,
                                                                      const char* name,
                                                                      DiagLevel level) {
  auto& st = statuses_[i];
  st = diagnostic_msgs_msg_dds__DiagnosticStatus_{};
  st.level = static_cast<std::uint8_t>(level);
  st.name = wire_string(name);
  st.hardware_id = wire_string("parallax");
  storage_[i].message[0] = '\0';
  st.message = storage_[i].message.data();
  storage_[i].count = 0;
  return st;
}

void DiagnosticsMessage::add(std::size_t status, const char* key, const char* fmt, ...) {
  Status& s = storage_[status];
  if (s.count >= kDiagMaxValues) return;
  const std::size_t i = s.count++;
  std::snprintf(s.keys[i].data(), kDiagKeyChars, "%s", key);
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(s.values[i].data(), kDiagValueChars, fmt, args);
  va_end(args);
  s.kv[i].key = s.keys[i].data();
  s.kv[i].value = s.values[i].data();
}

void DiagnosticsMessage::add_u64(std::size_t status, const char* key, std::uint64_t v) {
  add(status, key, "%" PRIu64, v);
}

void DiagnosticsMessage::finish(std::size_t status) {
  auto& st = statuses_[status];
  st.values._maximum = static_cast<std::uint32_t>(storage_[status].count);
  st.values._length = st.values._maximum;
  st.values._buffer = storage_[status].kv.data();
  st.values._release = false;
}

const diagnostic_msgs_msg_dds__DiagnosticArray_& DiagnosticsMessage::fill(
    const DiagnosticsSample& s, const CommandStats& c) {
  begin(kSupervisor, "parallax: safety supervisor", s.supervisor_level);
  std::snprintf(storage_[kSupervisor].message.data(), kDiagValueChars, "%s", s.supervisor_state);
  add(kSupervisor, "state", "%s", s.supervisor_state);
  add(kSupervisor, "last_cause", "%s", s.last_cause);
  add_u64(kSupervisor, "transitions", s.supervisor_transitions);
  finish(kSupervisor);

  const std::uint64_t misses = s.control_deadline_misses + s.perception_deadline_misses;
  begin(kTiming, "parallax: timing", misses > 0 ? DiagLevel::kWarn : DiagLevel::kOk);
  std::snprintf(storage_[kTiming].message.data(), kDiagValueChars, "%" PRIu64 " deadline misses",
                misses);
  add_u64(kTiming, "control_deadline_misses", s.control_deadline_misses);
  add_u64(kTiming, "perception_deadline_misses", s.perception_deadline_misses);
  const std::size_t stages = s.stage_count < kMaxStages ? s.stage_count : kMaxStages;
  for (std::size_t i = 0; i < stages; ++i) {
    const StageLatency& l = s.stages[i];
    char key[kDiagKeyChars];
    std::snprintf(key, sizeof key, "%s_mean_us", l.name);
    add(kTiming, key, "%.1f", l.mean_us);
    if (l.p99_us >= 0.0) {  // negative: not measured by this producer
      std::snprintf(key, sizeof key, "%s_p99_us", l.name);
      add(kTiming, key, "%.1f", l.p99_us);
    }
    std::snprintf(key, sizeof key, "%s_max_us", l.name);
    add(kTiming, key, "%.1f", l.max_us);
  }
  finish(kTiming);

  begin(kPerception, "parallax: perception", DiagLevel::kOk);
  std::snprintf(storage_[kPerception].message.data(), kDiagValueChars,
                "%" PRIu64 " frames, %" PRIu64 " dropped", s.frames, s.frames_dropped);
  add_u64(kPerception, "frames", s.frames);
  add_u64(kPerception, "frames_dropped", s.frames_dropped);
  finish(kPerception);

  const std::uint64_t can_bad = s.can_errors + s.e2e_crc_errors + s.e2e_counter_errors;
  begin(kCan, "parallax: can", can_bad > 0 ? DiagLevel::kWarn : DiagLevel::kOk);
  std::snprintf(storage_[kCan].message.data(), kDiagValueChars, "%" PRIu64 " errors", can_bad);
  add_u64(kCan, "rx_frames", s.can_rx_frames);
  add_u64(kCan, "tx_frames", s.can_tx_frames);
  add_u64(kCan, "errors", s.can_errors);
  add_u64(kCan, "e2e_crc_errors", s.e2e_crc_errors);
  add_u64(kCan, "e2e_counter_errors", s.e2e_counter_errors);
  finish(kCan);

  const std::uint64_t rejected = c.rejected.total();
  begin(kCommands, "parallax: commands", rejected > 0 ? DiagLevel::kWarn : DiagLevel::kOk);
  std::snprintf(storage_[kCommands].message.data(), kDiagValueChars, "%" PRIu64 " inputs rejected",
                rejected);
  for (std::size_t r = 1; r < kInputRejectCount; ++r) {
    const auto reason = static_cast<InputReject>(r);
    char key[kDiagKeyChars];
    std::snprintf(key, sizeof key, "rejected_%s", to_string(reason));
    add_u64(kCommands, key, c.rejected.get(reason));
  }
  add_u64(kCommands, "goals_accepted", c.goals_accepted);
  add_u64(kCommands, "estops_accepted", c.estops_accepted);
  add_u64(kCommands, "dds_write_failures", c.write_failures);
  add_u64(kCommands, "telemetry_dropped", s.telemetry_dropped);
  finish(kCommands);

  msg_ = diagnostic_msgs_msg_dds__DiagnosticArray_{};
  msg_.header.stamp = ros_stamp(s.stamp_ns);
  msg_.header.frame_id = wire_string("");
  msg_.status._maximum = static_cast<std::uint32_t>(kDiagStatuses);
  msg_.status._length = msg_.status._maximum;
  msg_.status._buffer = statuses_.data();
  msg_.status._release = false;
  return msg_;
}

}  // namespace parallax::telemetry::dds
