#include "firmware/telemetry/jsonl_sink.hpp"

#include <cinttypes>

#include "firmware/control/action_shield.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/mapping/subgoal_planner.hpp"

namespace parallax::telemetry {

namespace {
const char* state_name(std::uint8_t s) {
  return exec::to_string(static_cast<exec::SafetyState>(s));
}
double seconds(hal::TimeNs t) {
  return static_cast<double>(t) * 1e-9;
}

// The person tracker's tracks, only when it runs: without it the line is as it was.
void write_people(std::FILE* f, const channels::Decision& d) {
  if (!d.people_tracked) return;
  std::fprintf(f, ",\"people\":[");
  for (std::size_t i = 0; i < d.people_kept && i < d.people.size(); ++i) {
    const channels::PersonSummary& p = d.people[i];
    std::fprintf(f,
                 "%s{\"id\":%" PRIu32
                 ",\"x\":%.3f,\"y\":%.3f,\"vx\":%.3f,\"vy\":%.3f,\"sigma\":%.3f,"
                 "\"confirmed\":%s}",
                 i == 0 ? "" : ",", p.id, static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                 static_cast<double>(p.vx_mps), static_cast<double>(p.vy_mps),
                 static_cast<double>(p.sigma_m), p.confirmed ? "true" : "false");
  }
  const channels::PeopleRefusals& r = d.people_refused;
  std::fprintf(f,
               "],\"people_refused\":{\"nonfinite_depth\":%" PRIu32 ",\"out_of_range\":%" PRIu32
               ",\"at_capacity\":%" PRIu32 ",\"jumps\":%" PRIu32 "}",
               r.nonfinite_depth, r.out_of_range, r.at_capacity, r.jumps);
}

// One decision line.
void write_decision(std::FILE* f, double t, const TelemetryRecord& r) {
  const channels::Decision& d = r.decision;
  std::fprintf(f,
               "{\"kind\":\"decision\",\"t\":%.4f,\"state\":\"%s\",\"pose\":[%.4f,%.4f,%.4f],"
               "\"v\":%.4f,\"w\":%.4f,\"seq\":%" PRIu64 ",\"frame\":%" PRIu64
               ",\"t_capture\":%.4f,\"state7\":[",
               t, state_name(r.supervisor_state), r.pose.x_m, r.pose.y_m, r.pose.yaw_rad, r.v_m_s,
               r.w_rad_s, d.sequence, d.frame_counter, seconds(d.t_capture_ns));
  for (std::size_t i = 0; i < control::kStateSize; ++i) {
    std::fprintf(f, "%s%.5f", i == 0 ? "" : ",", static_cast<double>(d.state[i]));
  }
  // The motion state's closing speeds (m/s per sector), only with a motion policy.
  if (d.state_size > control::kStateSize) {
    std::fprintf(f, "],\"closing_mps\":[");
    for (std::size_t i = control::kStateSize; i < d.state.size(); ++i) {
      std::fprintf(f, "%s%.3f", i == control::kStateSize ? "" : ",",
                   static_cast<double>(d.state[i]));
    }
  }
  std::fprintf(f, "],\"q\":[");
  for (std::size_t i = 0; i < d.q.size(); ++i) {
    std::fprintf(f, "%s%.5f", i == 0 ? "" : ",", static_cast<double>(d.q[i]));
  }
  std::fprintf(f,
               "],\"action\":%u,\"allowed\":%u,\"shield_fallback\":%s,\"cmd\":[%.4f,%.4f],"
               "\"detection_count\":%u,\"detections\":[",
               static_cast<unsigned>(d.action), static_cast<unsigned>(d.allowed_mask),
               d.shield_fallback ? "true" : "false", d.v_m_s, d.w_rad_s,
               static_cast<unsigned>(d.detection_count));
  for (std::size_t i = 0; i < d.detections_kept && i < d.detections.size(); ++i) {
    const channels::DetectionSummary& s = d.detections[i];
    std::fprintf(f,
                 "%s{\"class\":%u,\"score\":%.3f,\"box\":[%.1f,%.1f,%.1f,%.1f],"
                 "\"distance_m\":%.3f}",
                 i == 0 ? "" : ",", static_cast<unsigned>(s.class_id), static_cast<double>(s.score),
                 static_cast<double>(s.x0_px), static_cast<double>(s.y0_px),
                 static_cast<double>(s.x1_px), static_cast<double>(s.y1_px),
                 static_cast<double>(s.distance_m));
  }
  // The local map's target (the subgoal or the goal) and plan outcome.
  std::fprintf(f, "],\"shield\":\"%s\",\"target\":[%.4f,%.4f],\"subgoal\":%s,\"plan\":\"%s\"",
               control::to_string(static_cast<control::ShieldReason>(d.shield_reason)),
               d.target_x_m, d.target_y_m, d.subgoal_active ? "true" : "false",
               mapping::to_string(static_cast<mapping::PlanStatus>(d.plan_status)));
  write_people(f, d);
  std::fprintf(f, "}\n");
}

}  // namespace

JsonlSink::~JsonlSink() {
  if (file_ != nullptr) std::fclose(file_);
}

bool JsonlSink::open(const char* path) {
  file_ = std::fopen(path, "w");
  if (file_ == nullptr) return false;
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  return true;
}

void JsonlSink::write(const TelemetryRecord& r) {
  if (file_ == nullptr) return;
  std::FILE* f = file_;
  const double t = seconds(r.t_ns);
  switch (r.kind) {
    case RecordKind::kDecision:
      write_decision(f, t, r);
      break;
    case RecordKind::kTransition:
      std::fprintf(f,
                   "{\"kind\":\"transition\",\"t\":%.4f,\"from\":\"%s\",\"to\":\"%s\","
                   "\"cause\":\"%s\",\"pose\":[%.4f,%.4f,%.4f]}\n",
                   t, state_name(r.previous_state), state_name(r.supervisor_state),
                   exec::to_string(static_cast<exec::SafetyCause>(r.cause)), r.pose.x_m, r.pose.y_m,
                   r.pose.yaw_rad);
      break;
    case RecordKind::kDiagnostics: {
      const Diagnostics& g = r.diagnostics;
      std::fprintf(f,
                   "{\"kind\":\"diagnostics\",\"t\":%.4f,\"state\":\"%s\",\"pose\":[%.4f,%.4f,"
                   "%.4f],\"control_cycles\":%" PRIu64 ",\"can_rx\":%" PRIu64 ",\"can_tx\":%" PRIu64
                   ",\"can_errors\":%" PRIu64 ",\"e2e_errors\":%" PRIu64 ",\"frames\":%" PRIu64
                   ",\"frames_dropped_late\":%" PRIu64 ",\"decisions\":%" PRIu64
                   ",\"telemetry_dropped\":%" PRIu64 ",\"loop_gaps\":%" PRIu64 "}\n",
                   t, state_name(r.supervisor_state), r.pose.x_m, r.pose.y_m, r.pose.yaw_rad,
                   g.control_cycles, g.can_rx_frames, g.can_tx_frames, g.can_errors, g.e2e_errors,
                   g.frames, g.frames_dropped_late, g.decisions, g.telemetry_dropped, g.loop_gaps);
      break;
    }
  }
  ++lines_;
}

void JsonlSink::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

}  // namespace parallax::telemetry
