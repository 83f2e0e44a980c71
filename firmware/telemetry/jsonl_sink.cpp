#include "firmware/telemetry/jsonl_sink.hpp"

#include <array>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <system_error>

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

// One line, built in a fixed buffer and handed to stdio (fwrite) in pieces whenever the
// buffer would overflow and at the end: no printf. Why: once any printf hook is registered
// in the process, glibc sends every printf-family call through its positional slow path,
// which takes a 2 KB scratch buffer from malloc for a format of more than about 14
// conversions (glibc 2.36; parallax-fw loads such a hook: libquadmath's, through OpenCV,
// LAPACK and libgfortran). The diagnostics line has 15, so each one allocated. Numbers are
// std::to_chars, which never allocates; "%.Nf" and to_chars(fixed, N) both round the
// binary value exactly, so the text is the same as the printf it replaced.
class Line {
 public:
  explicit Line(std::FILE* f) : file_(f) {}
  ~Line() { spill(); }
  Line(const Line&) = delete;
  Line& operator=(const Line&) = delete;

  Line& text(std::string_view s) {
    if (s.size() > kCapacity - used_) spill();
    if (s.size() > kCapacity) {
      std::fwrite(s.data(), 1, s.size(), file_);
      return *this;
    }
    std::memcpy(buffer_.data() + used_, s.data(), s.size());
    used_ += s.size();
    return *this;
  }
  // "%.<precision>f"
  Line& fixed(double v, int precision) {
    std::array<char, kNumberChars> tmp{};
    const std::to_chars_result res =
        std::to_chars(tmp.data(), tmp.data() + tmp.size(), v, std::chars_format::fixed, precision);
    return text(res.ec == std::errc{}
                    ? std::string_view(tmp.data(), static_cast<std::size_t>(res.ptr - tmp.data()))
                    : std::string_view("null"));
  }
  Line& u64(std::uint64_t v) {
    std::array<char, 24> tmp{};
    const std::to_chars_result res = std::to_chars(tmp.data(), tmp.data() + tmp.size(), v);
    return text(std::string_view(tmp.data(), static_cast<std::size_t>(res.ptr - tmp.data())));
  }
  Line& boolean(bool b) { return text(b ? "true" : "false"); }

 private:
  void spill() {
    if (used_ > 0) std::fwrite(buffer_.data(), 1, used_, file_);
    used_ = 0;
  }
  static constexpr std::size_t kCapacity = 1024;
  // The longest fixed-point double: 309 integer digits, a sign, a point and the decimals
  // (at most 5 here).
  static constexpr std::size_t kNumberChars = 330;
  std::FILE* file_;
  std::array<char, kCapacity> buffer_{};
  std::size_t used_ = 0;
};

// The person tracker's tracks, only when it runs: without it the line is as it was.
void write_people(Line& l, const channels::Decision& d) {
  if (!d.people_tracked) return;
  l.text(",\"people\":[");
  for (std::size_t i = 0; i < d.people_kept && i < d.people.size(); ++i) {
    const channels::PersonSummary& p = d.people[i];
    l.text(i == 0 ? "{\"id\":" : ",{\"id\":").u64(p.id);
    l.text(",\"x\":").fixed(p.x_m, 3).text(",\"y\":").fixed(p.y_m, 3);
    l.text(",\"vx\":").fixed(p.vx_mps, 3).text(",\"vy\":").fixed(p.vy_mps, 3);
    l.text(",\"sigma\":").fixed(p.sigma_m, 3).text(",\"confirmed\":").boolean(p.confirmed);
    l.text("}");
  }
  const channels::PeopleRefusals& r = d.people_refused;
  l.text("],\"people_refused\":{\"nonfinite_depth\":").u64(r.nonfinite_depth);
  l.text(",\"out_of_range\":").u64(r.out_of_range).text(",\"at_capacity\":").u64(r.at_capacity);
  l.text(",\"jumps\":").u64(r.jumps).text("}");
}

void write_pose(Line& l, const TelemetryRecord& r) {
  l.text("\"pose\":[").fixed(r.pose.x_m, 4).text(",").fixed(r.pose.y_m, 4).text(",");
  l.fixed(r.pose.yaw_rad, 4).text("]");
}

// One decision line.
void write_decision(Line& l, double t, const TelemetryRecord& r) {
  const channels::Decision& d = r.decision;
  l.text("{\"kind\":\"decision\",\"t\":").fixed(t, 4);
  l.text(",\"state\":\"").text(state_name(r.supervisor_state)).text("\",");
  write_pose(l, r);
  l.text(",\"v\":").fixed(r.v_m_s, 4).text(",\"w\":").fixed(r.w_rad_s, 4);
  l.text(",\"seq\":").u64(d.sequence).text(",\"frame\":").u64(d.frame_counter);
  l.text(",\"t_capture\":").fixed(seconds(d.t_capture_ns), 4).text(",\"state7\":[");
  for (std::size_t i = 0; i < control::kStateSize; ++i) {
    l.text(i == 0 ? "" : ",").fixed(d.state[i], 5);
  }
  // The motion state's closing speeds (m/s per sector), only with a motion policy.
  if (d.state_size > control::kStateSize) {
    l.text("],\"closing_mps\":[");
    for (std::size_t i = control::kStateSize; i < d.state.size(); ++i) {
      l.text(i == control::kStateSize ? "" : ",").fixed(d.state[i], 3);
    }
  }
  l.text("],\"q\":[");
  for (std::size_t i = 0; i < d.q.size(); ++i) {
    l.text(i == 0 ? "" : ",").fixed(d.q[i], 5);
  }
  l.text("],\"action\":").u64(d.action).text(",\"allowed\":").u64(d.allowed_mask);
  l.text(",\"shield_fallback\":").boolean(d.shield_fallback);
  l.text(",\"cmd\":[").fixed(d.v_m_s, 4).text(",").fixed(d.w_rad_s, 4).text("]");
  l.text(",\"detection_count\":").u64(d.detection_count).text(",\"detections\":[");
  for (std::size_t i = 0; i < d.detections_kept && i < d.detections.size(); ++i) {
    const channels::DetectionSummary& s = d.detections[i];
    l.text(i == 0 ? "{\"class\":" : ",{\"class\":").u64(s.class_id);
    l.text(",\"score\":").fixed(s.score, 3).text(",\"box\":[").fixed(s.x0_px, 1).text(",");
    l.fixed(s.y0_px, 1).text(",").fixed(s.x1_px, 1).text(",").fixed(s.y1_px, 1);
    l.text("],\"distance_m\":").fixed(s.distance_m, 3).text("}");
  }
  // The local map's target (the subgoal or the goal) and plan outcome.
  l.text("],\"shield\":\"")
      .text(control::to_string(static_cast<control::ShieldReason>(d.shield_reason)));
  l.text("\",\"target\":[").fixed(d.target_x_m, 4).text(",").fixed(d.target_y_m, 4);
  l.text("],\"subgoal\":").boolean(d.subgoal_active).text(",\"plan\":\"");
  l.text(mapping::to_string(static_cast<mapping::PlanStatus>(d.plan_status))).text("\"");
  write_people(l, d);
  l.text("}\n");
}

void write_transition(Line& l, double t, const TelemetryRecord& r) {
  l.text("{\"kind\":\"transition\",\"t\":").fixed(t, 4);
  l.text(",\"from\":\"").text(state_name(r.previous_state));
  l.text("\",\"to\":\"").text(state_name(r.supervisor_state));
  l.text("\",\"cause\":\"").text(exec::to_string(static_cast<exec::SafetyCause>(r.cause)));
  l.text("\",");
  write_pose(l, r);
  l.text("}\n");
}

void write_diagnostics(Line& l, double t, const TelemetryRecord& r) {
  const Diagnostics& g = r.diagnostics;
  l.text("{\"kind\":\"diagnostics\",\"t\":").fixed(t, 4);
  l.text(",\"state\":\"").text(state_name(r.supervisor_state)).text("\",");
  write_pose(l, r);
  l.text(",\"control_cycles\":").u64(g.control_cycles);
  l.text(",\"can_rx\":").u64(g.can_rx_frames).text(",\"can_tx\":").u64(g.can_tx_frames);
  l.text(",\"can_errors\":").u64(g.can_errors).text(",\"e2e_errors\":").u64(g.e2e_errors);
  l.text(",\"frames\":").u64(g.frames);
  l.text(",\"frames_dropped_late\":").u64(g.frames_dropped_late);
  l.text(",\"decisions\":").u64(g.decisions);
  l.text(",\"telemetry_dropped\":").u64(g.telemetry_dropped);
  l.text(",\"loop_gaps\":").u64(g.loop_gaps).text("}\n");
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
  Line l(file_);
  const double t = seconds(r.t_ns);
  switch (r.kind) {
    case RecordKind::kDecision:
      write_decision(l, t, r);
      break;
    case RecordKind::kTransition:
      write_transition(l, t, r);
      break;
    case RecordKind::kDiagnostics:
      write_diagnostics(l, t, r);
      break;
  }
  ++lines_;
}

void JsonlSink::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

}  // namespace parallax::telemetry
