#include "firmware/telemetry/dds/dds_sink.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/exec/safety_supervisor.hpp"

namespace parallax::telemetry::dds {

namespace {

DiagLevel level_of(exec::SafetyState s) {
  switch (s) {
    case exec::SafetyState::kDegraded:
      return DiagLevel::kWarn;
    case exec::SafetyState::kSafeStop:
    case exec::SafetyState::kFault:
      return DiagLevel::kError;
    default:
      return DiagLevel::kOk;
  }
}

}  // namespace

DdsSink::DdsSink(const DdsSinkConfig& config, const hal::Clock& clock,
                 exec::DoubleBuffer<channels::OperatorCommand>& commands)
    : cfg_(config), clock_(clock), commands_out_(commands), dds_(config.telemetry) {}

void DdsSink::write(const TelemetryRecord& r) {
  ++counters_.records;
  publish_pose(r);
  switch (r.kind) {
    case RecordKind::kDecision:
      publish_decision(r);
      break;
    case RecordKind::kTransition:
      last_cause_ = r.cause;
      ++transitions_;
      publish_diagnostics(r);  // at once: an e-stop should not wait for the 1 Hz record
      break;
    case RecordKind::kDiagnostics:
      last_diagnostics_ = r.diagnostics;
      publish_diagnostics(r);
      break;
  }
}

void DdsSink::publish_pose(const TelemetryRecord& r) {
  const hal::TimeNs stamp = r.t_ns + cfg_.stamp_offset_ns;
  dds_.publish_cmd_vel(stamp, r.v_m_s, r.w_rad_s);
  OdomSample o;
  o.stamp_ns = stamp;
  o.x_m = r.pose.x_m;
  o.y_m = r.pose.y_m;
  o.yaw_rad = r.pose.yaw_rad;
  // The odometry estimates no velocity: the commanded one stands in (ramped, so close).
  o.v_m_s = r.v_m_s;
  o.w_rad_s = r.w_rad_s;
  dds_.publish_odom(o);
}

void DdsSink::publish_decision(const TelemetryRecord& r) {
  const channels::Decision& d = r.decision;
  decision_.stamp_ns = d.t_capture_ns + cfg_.stamp_offset_ns;
  decision_.decision_index = d.sequence;
  // The paper's seven values (Decision.msg); a motion policy's closing speeds are in the
  // JSONL decision line.
  std::copy_n(d.state.begin(), decision_.state.size(), decision_.state.begin());
  std::copy(d.q.begin(), d.q.end(), decision_.q_values.begin());
  decision_.action = d.action;
  decision_.v_m_s = d.v_m_s;
  decision_.w_rad_s = d.w_rad_s;
  dds_.publish_decision(decision_);

  // The kept (highest-scoring) boxes; positions by the pinhole model from the HFOV.
  const double fx = 0.5 * cfg_.image_width_px / std::tan(0.5 * cfg_.hfov_rad);
  const double cx = 0.5 * (cfg_.image_width_px - 1.0);
  const double cy = 0.5 * (cfg_.image_height_px - 1.0);
  const std::size_t n =
      std::min<std::size_t>({d.detections_kept, d.detections.size(), detections_.items.size()});
  detections_.stamp_ns = decision_.stamp_ns;
  detections_.count = n;
  for (std::size_t i = 0; i < n; ++i) {
    const channels::DetectionSummary& s = d.detections[i];
    DetectionSample& o = detections_.items[i];
    o = DetectionSample{};
    o.x0_px = s.x0_px;
    o.y0_px = s.y0_px;
    o.x1_px = s.x1_px;
    o.y1_px = s.y1_px;
    o.score = s.score;
    o.class_id = s.class_id;
    o.has_position = s.distance_m > 0.0F;
    if (o.has_position) {
      const double z = s.distance_m;
      o.x_m = (0.5 * static_cast<double>(s.x0_px + s.x1_px) - cx) / fx * z;
      o.y_m = (0.5 * static_cast<double>(s.y0_px + s.y1_px) - cy) / fx * z;  // square pixels
      o.z_m = z;
    }
  }
  dds_.publish_detections(detections_);
}

void DdsSink::publish_diagnostics(const TelemetryRecord& r) {
  const Diagnostics& g = last_diagnostics_;
  DiagnosticsSample& s = diagnostics_;
  const auto state = static_cast<exec::SafetyState>(r.supervisor_state);
  s.stamp_ns = r.t_ns + cfg_.stamp_offset_ns;
  s.supervisor_state = exec::to_string(state);
  s.last_cause = exec::to_string(static_cast<exec::SafetyCause>(last_cause_));
  s.supervisor_level = level_of(state);
  s.supervisor_transitions = transitions_;
  s.control_deadline_misses = g.control_deadline_misses;
  s.perception_deadline_misses = g.perception_deadline_misses;
  // Mean and max only (the record carries no percentile; p99 < 0 is left out).
  s.stages[0] = {"control_exec", g.control_exec_mean_ns * 1e-3, -1.0,
                 static_cast<double>(g.control_exec_max_ns) * 1e-3};
  s.stages[1] = {"end_to_end", g.end_to_end_mean_ns * 1e-3, -1.0,
                 static_cast<double>(g.end_to_end_max_ns) * 1e-3};
  s.stage_count = 2;
  s.frames = g.frames;
  s.frames_dropped = g.frames_dropped_late;
  s.can_rx_frames = g.can_rx_frames;
  s.can_tx_frames = g.can_tx_frames;
  s.can_errors = g.can_errors;
  // The inbox counts E2E rejections without telling CRC from counter failures.
  s.e2e_crc_errors = g.e2e_errors;
  s.e2e_counter_errors = 0;
  s.telemetry_dropped = g.telemetry_dropped;
  dds_.publish_diagnostics(s);
}

void DdsSink::poll() {
  const hal::TimeNs now_ns = clock_.now_ns() + cfg_.stamp_offset_ns;
  bool changed = false;
  GoalCommand goal;
  if (dds_.poll_goal(now_ns, goal)) {
    ++commands_.goal_sequence;
    commands_.goal_x_m = goal.x_m;
    commands_.goal_y_m = goal.y_m;
    ++counters_.goals_forwarded;
    changed = true;
  }
  EstopCommand estop;
  if (dds_.poll_estop(estop)) {
    if (estop.engage) {
      ++commands_.estop_engages;
      ++counters_.estops_forwarded;
      changed = true;
    }
    if (estop.release) ++counters_.releases_ignored;
  }
  if (changed) commands_out_.write(commands_);
}

}  // namespace parallax::telemetry::dds
