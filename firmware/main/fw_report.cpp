#include "firmware/main/fw_report.hpp"

#include <cinttypes>
#include <cstdio>

namespace parallax::fw {

namespace {

// A tiny JSON writer: enough for flat objects of numbers, strings and nested objects.
class Json {
 public:
  void open(const char* key = nullptr) {
    sep();
    if (key != nullptr) name(key);
    s_ += '{';
    first_ = true;
  }
  void close() {
    s_ += '}';
    first_ = false;
  }
  void open_array(const char* key) {
    sep();
    name(key);
    s_ += '[';
    first_ = true;
  }
  void close_array() {
    s_ += ']';
    first_ = false;
  }
  void str(const char* key, const std::string& v) {
    sep();
    if (key != nullptr) name(key);
    quoted(v);
  }
  void num(const char* key, double v) {
    sep();
    if (key != nullptr) name(key);
    char b[40];
    std::snprintf(b, sizeof b, "%.6g", v);
    s_ += b;
  }
  void u64(const char* key, std::uint64_t v) {
    sep();
    if (key != nullptr) name(key);
    s_ += std::to_string(v);
  }
  void boolean(const char* key, bool v) {
    sep();
    name(key);
    s_ += v ? "true" : "false";
  }
  // A value that is JSON text already (a nested object).
  void raw(const char* key, const std::string& json) {
    sep();
    name(key);
    s_ += json;
  }
  [[nodiscard]] const std::string& text() const { return s_; }

 private:
  void sep() {
    if (!first_) s_ += ',';
    first_ = false;
  }
  void name(const char* k) {
    quoted(k);
    s_ += ':';
  }
  void quoted(const std::string& v) {
    s_ += '"';
    for (const char c : v) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        s_ += ' ';
      } else {
        s_ += c;
      }
    }
    s_ += '"';
  }
  std::string s_;
  bool first_ = true;
};

void latency(Json& j, const char* key, const exec::LatencyStats& l) {
  j.open(key);
  j.u64("count", l.count());
  j.num("p50_us", static_cast<double>(l.percentile_ns(0.5)) * 1e-3);
  j.num("p99_us", static_cast<double>(l.percentile_ns(0.99)) * 1e-3);
  j.num("max_us", static_cast<double>(l.max_ns()) * 1e-3);
  j.num("mean_us", l.mean_ns() * 1e-3);
  j.close();
}

void task(Json& j, const char* key, const exec::TaskStats& s) {
  j.open(key);
  j.u64("releases", s.releases);
  j.u64("deadline_misses", s.deadline_misses);
  j.u64("skipped_releases", s.skipped_releases);
  j.u64("max_consecutive_misses", s.max_consecutive_misses);
  latency(j, "exec_firmware_clock", s.exec);
  latency(j, "response_firmware_clock", s.response);
  j.close();
}

void config_section(Json& j, const RunFacts& f) {
  j.open("config");
  j.str("can", f.can_spec);
  j.str("clock", f.clock_spec);
  j.str("camera", f.camera_spec);
  j.str("executive", f.executive);
  j.boolean("band_helper", f.band_helper);
  j.u64("detect_workers", f.detect_workers);
  j.str("kernel_isa", f.kernel_isa);
  j.str("detector", f.detector);
  j.str("policy", f.policy);
  j.str("calibration", f.calibration);
  j.boolean("memory", f.memory);
  j.str("depth", f.fused_depth ? "fused" : "objects");
  j.open_array("start");
  for (double v : f.start)
    j.num(nullptr, v);
  j.close_array();
  j.open_array("goal");
  for (double v : f.goal)
    j.num(nullptr, v);
  j.close_array();
  j.str("realtime", f.realtime);
  j.str("cpu_wakeup_latency", f.cpu_wakeup_latency);
  j.num("feedback_timeout_ms", f.feedback_timeout_ms);
  j.close();
  if (!f.parameters_json.empty()) j.raw("parameters", f.parameters_json);
}

void heap_section(Json& j, const RunFacts& f) {
  j.open("heap");
  j.boolean("monitor_active", f.heap_monitor_active);
  j.u64("allocations_after_init", f.heap_allocations_after_init);
  j.u64("task_thread_allocations_after_init", f.hot_thread_allocations_after_init);
  j.u64("bytes_after_init", f.heap_bytes_after_init);
  j.close();
}

void supervisor_section(Json& j, const exec::SafetySupervisor& s) {
  j.open("supervisor");
  j.str("final_state", exec::to_string(s.state()));
  j.str("last_cause", exec::to_string(s.last_cause()));
  j.u64("transitions", s.transitions());
  // The longest time between two control steps on the firmware's clock (SAFETY.md, loop
  // gap: above loop_gap_max_ms a driving robot latches SAFE_STOP).
  j.num("max_step_gap_ms", static_cast<double>(s.max_step_gap_ns()) * 1e-6);
  j.num("max_step_gap_at_s", static_cast<double>(s.max_step_gap_at_ns()) * 1e-9);
  j.num("loop_gap_max_ms", static_cast<double>(s.config().loop_gap_max_ns) * 1e-6);
  // What refused the latest refused operator reset ("none": no reset was refused).
  j.str("reset_refused_by", exec::to_string(s.reset_refused_by()));
  j.open_array("history");
  for (std::size_t i = 0; i < s.history_size(); ++i) {
    const exec::TransitionRecord& r = s.history(i);
    j.open();
    j.num("t_s", static_cast<double>(r.t_ns) * 1e-9);
    j.str("from", exec::to_string(r.from));
    j.str("to", exec::to_string(r.to));
    j.str("cause", exec::to_string(r.cause));
    j.close();
  }
  j.close_array();
  j.open("cause_counts");
  for (std::size_t c = 0; c < exec::kSafetyCauseCount; ++c) {
    const auto cause = static_cast<exec::SafetyCause>(c);
    if (s.cause_count(cause) != 0) j.u64(exec::to_string(cause), s.cause_count(cause));
  }
  j.close();
  j.close();
}

void control_section(Json& j, const app::ControlTask& c, const RunParts& p) {
  const app::ControlCounters& k = c.counters();
  j.open("control");
  j.str("mission_end", app::to_string(c.mission_end()));
  j.boolean("goal_reached_by_odometry", c.goal_reached());
  j.open_array("goal");  // the goal driven to at the end (an operator may have moved it)
  j.num(nullptr, c.goal_x_m());
  j.num(nullptr, c.goal_y_m());
  j.close_array();
  j.u64("operator_goals", k.operator_goals);
  j.u64("operator_estops", k.operator_estops);
  const control::Pose2& pose = c.odometry().pose();
  j.open_array("odometry_pose");
  j.num(nullptr, pose.x_m);
  j.num(nullptr, pose.y_m);
  j.num(nullptr, pose.yaw_rad);
  j.close_array();
  j.num("odometry_distance_m", c.odometry().distance_m());
  j.u64("cycles", k.cycles);
  j.u64("commands_sent", k.commands_sent);
  j.u64("commands_enabled", k.commands_enabled);
  j.u64("send_errors", k.send_errors);
  j.u64("commands_unauthenticated", k.commands_unauthenticated);  // no key: MAC zero
  j.u64("secoc_syncs_sent", k.syncs_sent);
  j.u64("secoc_trip", c.command_trip());
  j.u64("rx_frames", k.rx_frames);
  j.u64("rx_budget_exhausted", k.rx_budget_exhausted);
  j.u64("feedback_frames_left", k.feedback_frames[0]);
  j.u64("feedback_frames_right", k.feedback_frames[1]);
  j.u64("heartbeat_frames", k.heartbeat_frames);
  j.u64("estop_frames", k.estop_frames);
  j.u64("mc_fault_e2e_frames", k.mc_fault_e2e_frames);  // feedback with FaultE2E
  j.u64("mc_refused_commands_left", c.mc_refused_commands()[0]);
  j.u64("mc_refused_commands_right", c.mc_refused_commands()[1]);
  j.u64("reset_frames", k.reset_frames);                    // authentic OP_RESET requests
  j.u64("reset_frames_rejected", k.reset_frames_rejected);  // forged or replayed OP_RESET
  j.u64("decode_errors", k.decode_errors);
  j.u64("decisions_used", k.decisions_used);
  j.u64("decision_stale_cycles", k.decisions_stale);
  j.u64("telemetry_dropped", k.telemetry_dropped);
  const can::WheelCommand& w = c.last_command();
  j.open("last_wheel_command");
  j.num("left_rad_s", w.left_omega_rad_s);
  j.num("right_rad_s", w.right_omega_rad_s);
  j.boolean("enable", w.enable);
  j.close();
  if (p.control_stats != nullptr) task(j, "task", *p.control_stats);
  if (p.control_exec_real != nullptr) latency(j, "exec_real", *p.control_exec_real);
  j.close();
  const can::InboxCounters& in = c.inbox_counters();
  j.open("can");
  j.u64("accepted", in.accepted);
  j.u64("unknown_id", in.unknown_id);
  j.u64("bad_frame", in.bad_frame);
  j.u64("wrong_length", in.wrong_length);
  j.u64("e2e_rejected", in.e2e_rejected);
  j.u64("decode_errors", in.decode_errors);
  if (p.can != nullptr) {
    j.u64("bus_tx_frames", p.can->tx_frames);
    j.u64("bus_rx_frames", p.can->rx_frames);
    j.u64("bus_rx_filtered", p.can->rx_filtered);
    j.u64("bus_rx_error_frames", p.can->rx_error_frames);
    j.u64("bus_rx_malformed", p.can->rx_malformed);
    j.u64("bus_tx_dropped", p.can->tx_dropped);
    j.u64("bus_io_errors", p.can->io_errors);
    j.u64("bus_off_events", p.can->bus_off_events);
  }
  j.close();
  j.u64("e2e_errors", c.e2e_errors());
  latency(j, "end_to_end_latency", c.end_to_end());
}

// The local map's bad input and events per reason (the grid's, the planner's, and with
// track_people the person tracker's), totals.
void local_map_section(Json& j, const mapping::LocalMap& m) {
  const mapping::GridCounters& g = m.grid().counters();
  j.open("local_map");
  j.u64("frames", m.counters().frames);
  j.u64("subgoal_frames", m.counters().subgoal_frames);
  j.u64("plan_failures", m.counters().plan_failures);
  j.u64("tight_plans", m.counters().tight_plans);
  j.open("grid");
  j.u64("nonfinite_depth", g.nonfinite_depth);
  j.u64("negative_depth", g.negative_depth);
  j.u64("bad_column", g.bad_column);
  j.u64("nonfinite_pose", g.nonfinite_pose);
  j.u64("odometry_jumps", g.odometry_jumps);
  j.u64("bad_time", g.bad_time);
  j.u64("pose_outside_grid", g.pose_outside_grid);
  j.u64("grid_resets", g.grid_resets);
  j.u64("occupied_cells_at_end", static_cast<std::uint64_t>(m.grid().occupied_cells()));
  j.close();
  const mapping::PlannerCounters& p = m.planner().counters();
  j.open("planner");
  j.u64("calls", p.calls);
  for (int s = 0; s < mapping::kPlanStatusCount; ++s)
    j.u64(mapping::to_string(static_cast<mapping::PlanStatus>(s)),
          p.by_status[static_cast<std::size_t>(s)]);
  j.u64("goal_projected", p.goal_projected);
  j.u64("goal_relocated", p.goal_relocated);
  j.u64("start_relocated", p.start_relocated);
  j.u64("expansions", p.expansions);
  j.close();
  if (m.config().track_people) {  // the tracker runs only then; the default report is as before
    const mapping::TrackerCounters& t = m.tracker().counters();
    j.open("people");
    j.u64("person_boxes_excluded", m.counters().person_boxes_excluded);
    j.u64("person_columns_cleared", m.counters().person_columns_cleared);
    j.u64("detections", t.detections);
    j.u64("nonfinite_depth", t.nonfinite_depth);
    j.u64("depth_out_of_range", t.depth_out_of_range);
    j.u64("bad_column", t.bad_column);
    j.u64("detections_dropped", t.detections_dropped);
    j.u64("births", t.births);
    j.u64("births_dropped", t.births_dropped);
    j.u64("confirmations", t.confirmations);
    j.u64("tentative_deleted", t.tentative_deleted);
    j.u64("deleted_missed", t.deleted_missed);
    j.u64("deleted_coasted", t.deleted_coasted);
    j.u64("deleted_uncertain", t.deleted_uncertain);
    j.u64("jumps_refused", t.jumps_refused);
    j.u64("nonfinite_pose", t.nonfinite_pose);
    j.u64("bad_time", t.bad_time);
    j.u64("resets", t.resets);
    j.u64("tracks_at_end", static_cast<std::uint64_t>(m.tracker().tracks().size()));
    if (m.config().remember_walks) {
      const mapping::WalkCounters& w = m.walks().counters();
      j.open("walks");
      j.u64("started", w.started);
      j.u64("adopted", w.adopted);
      j.u64("turns", w.turns);
      j.u64("merged", w.merged);
      j.u64("forgotten", w.forgotten);
      j.u64("dropped", w.dropped);
      j.u64("bad_input", w.bad_input);
      j.u64("walks_at_end", static_cast<std::uint64_t>(m.walks().walks().size()));
      j.close();
    }
    j.close();
  }
  j.close();
}

void perception_section(Json& j, const app::PerceptionTask& t, const exec::TaskStats* stats) {
  const app::PerceptionCounters& k = t.counters();
  j.open("perception");
  j.u64("jobs", k.jobs);
  j.u64("processed", k.processed);
  j.u64("decisions", k.decisions);
  j.u64("no_frame", k.no_frame);
  j.u64("test_stalled", k.test_stalled);
  j.u64("not_newer", k.not_newer);
  j.u64("dropped_late", k.dropped_late);
  j.u64("skipped_by_camera", k.skipped_frames);
  j.u64("frozen", k.frozen);
  j.u64("disconnected", k.disconnected);
  j.u64("camera_errors", k.camera_errors);
  j.u64("rectify_errors", k.rectify_errors);
  j.u64("detector_errors", k.detector_errors);
  j.u64("depth_errors", k.depth_errors);
  j.u64("detections", k.detections);
  j.u64("boxes_matched_on_helper", k.boxes_matched_on_helper);
  const app::StageStats& st = t.stages();
  j.open("stages_real");
  latency(j, "capture", st.capture);
  latency(j, "rectify", st.rectify);
  latency(j, "detect", st.detect);
  latency(j, "depth", st.depth);
  latency(j, "bands", st.bands);
  latency(j, "state", st.state);
  if (t.local_map() != nullptr) latency(j, "local_map", st.local_map);
  latency(j, "policy", st.policy);
  latency(j, "total", st.total);
  j.close();
  j.open("shield_reasons");
  for (std::size_t r = 0; r < k.shield_reasons.size(); ++r)
    j.u64(control::to_string(static_cast<control::ShieldReason>(r)), k.shield_reasons[r]);
  j.close();
  if (const mapping::LocalMap* m = t.local_map(); m != nullptr) local_map_section(j, *m);
  if (stats != nullptr) task(j, "task", *stats);
  j.close();
}

void dds_section(Json& j, const DdsFacts& d) {
  j.open("dds");
  j.boolean("ok", d.ok);
  j.str("config", d.config);
  j.str("security", d.security);
  j.u64("domain", d.domain);
  j.u64("records", d.records);
  j.u64("write_failures", d.write_failures);
  j.u64("goals_accepted", d.goals_accepted);
  j.u64("estops_accepted", d.estops_accepted);
  j.u64("goals_forwarded", d.goals_forwarded);
  j.u64("estops_forwarded", d.estops_forwarded);
  j.u64("rejected_total", d.rejected_total);
  j.open("rejected");
  for (const auto& [reason, n] : d.rejected)
    j.u64(reason.c_str(), n);
  j.close();
  j.close();
}

}  // namespace

std::string report_json(const RunFacts& f, const RunParts& p) {
  Json j;
  j.open();
  j.str("outcome", f.outcome);
  j.u64("exit_code", static_cast<std::uint64_t>(f.exit_code));
  j.str("message", f.message);
  config_section(j, f);
  j.str("clock_loss", f.clock_loss);
  j.u64("clock_losses", f.clock_losses);
  j.u64("clock_reattachments", f.clock_reattachments);
  j.num("t_start_s", f.t_start_s);
  j.num("firmware_time_s", f.firmware_time_s);
  j.num("wall_time_s", f.wall_time_s);
  heap_section(j, f);
  if (p.supervisor != nullptr) supervisor_section(j, *p.supervisor);
  if (p.control != nullptr) control_section(j, *p.control, p);
  if (p.perception != nullptr) perception_section(j, *p.perception, p.perception_stats);
  if (p.camera != nullptr) {
    // Frames the camera refused as damaged (hal::CameraIntegrity; the shared-memory camera:
    // hal/sim_link/camera_channel.hpp, "Integrity"), never decoded.
    const hal::CameraIntegrity c = p.camera->integrity();
    j.open("camera_channel");
    j.u64("torn_frames", c.torn_frames);
    j.u64("corrupt_frames", c.corrupt_frames);
    j.u64("torn_retries", c.torn_retries);
    j.u64("corrupt_headers", c.corrupt_headers);
    j.close();
  }
  j.num("utilisation_firmware_clock", p.utilisation);
  j.open("telemetry");
  j.str("file", f.telemetry_file);
  j.u64("written", f.telemetry_written);
  j.u64("dropped", f.telemetry_dropped);
  j.close();
  if (f.dds.enabled) dds_section(j, f.dds);
  if (!f.grid_dir.empty()) {
    j.open("grid_files");
    j.str("dir", f.grid_dir);
    j.boolean("ok", f.grid_files_ok);
    j.u64("snapshots", f.grid_snapshots);
    j.u64("snapshots_missed", f.grid_snapshots_missed);
    j.open_array("stems");
    for (const std::string& stem : f.grid_files)
      j.str(nullptr, stem);
    j.close_array();
    j.close();
  }
  j.close();
  return j.text() + "\n";
}

bool write_report(const std::string& path, const std::string& json) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(json.data(), 1, json.size(), f) == json.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace parallax::fw
