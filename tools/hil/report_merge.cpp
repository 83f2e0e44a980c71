#include "tools/hil/report_merge.hpp"

#include <cmath>
#include <csignal>
#include <limits>
#include <vector>

#include "tools/hil/json_lookup.hpp"

namespace parallax::hil {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// A counter the firmware may report at the top level, under "counters", or per task.
std::optional<double> counter(const json& fw, const char* name) {
  if (!fw.is_object()) return std::nullopt;
  const std::string n = name;
  for (const std::string& key : {n, "counters." + n, "totals." + n}) {
    if (const json* v = find_any(fw, {key.c_str()}); v && v->is_number()) return v->get<double>();
  }
  // Per-task counters: {"tasks": [{"name":..., "deadline_misses": 0}, ...]} or an object,
  // or parallax-fw's {"control": {"task": {...}}, "perception": {"task": {...}}}.
  double sum = 0;
  bool any = false;
  auto add = [&](const json& t) {
    if (t.is_object() && t.contains(n) && t[n].is_number()) {
      sum += t[n].get<double>();
      any = true;
    }
  };
  if (const json* tasks = find_any(fw, {"tasks"})) {
    for (const auto& t : *tasks)
      add(t);
  }
  for (const char* part : {"control.task", "perception.task"}) {
    if (const json* t = find_any(fw, {part})) add(*t);
  }
  if (any) return sum;
  return std::nullopt;
}

ordered_json as_json(std::optional<double> v) {
  if (!v) return nullptr;
  if (std::floor(*v) == *v && std::fabs(*v) < 9e15) return static_cast<std::int64_t>(*v);
  return *v;
}

// Stage statistics: {"stages": {"detect": {...}}} or [{"name": "detect", ...}].
ordered_json stage_latencies(const json& fw) {
  ordered_json out = ordered_json::object();
  const json* stages = find_any(fw, {"latency_us", "stage_latency_us", "stage_latency", "stages",
                                     "latency", "perception.stages_real", "perception.stages"});
  if (stages == nullptr) return out;
  auto add = [&](const std::string& name, const json& stat) {
    if (name == "e2e" || name == "end_to_end") return;  // reported on its own
    ordered_json s = latency_summary_us(stat);
    if (!s.is_null()) out[name] = s;
  };
  if (stages->is_object()) {
    for (auto it = stages->begin(); it != stages->end(); ++it)
      add(it.key(), it.value());
  } else if (stages->is_array()) {
    for (const auto& s : *stages) {
      if (s.is_object() && s.contains("name") && s["name"].is_string())
        add(s["name"].get<std::string>(), s);
    }
  }
  return out;
}

}  // namespace

double path_ratio(double path_length_m, double shortest_path_m) {
  if (!(shortest_path_m > 0.0) || !std::isfinite(path_length_m)) return 0.0;
  return path_length_m / shortest_path_m;
}

ordered_json latency_summary_us(const json& stat) {
  if (!stat.is_object()) return nullptr;
  const auto p50 = micros_of(stat, "p50");
  const auto p99 = micros_of(stat, "p99");
  const auto max = micros_of(stat, "max");
  if (!p50 && !p99 && !max) return nullptr;
  ordered_json s;
  s["p50"] = as_json(p50);
  s["p99"] = as_json(p99);
  s["max"] = as_json(max);
  if (const json* c = find_any(stat, {"count", "n", "samples"}); c && c->is_number())
    s["count"] = *c;
  return s;
}

ordered_json supervisor_transitions(const json& fw) {
  ordered_json out = ordered_json::array();
  if (!fw.is_object()) return out;
  // The first of these that is a list (parallax-fw's "supervisor.transitions" is a count).
  const json* list = nullptr;
  for (const char* key : {"supervisor.transitions", "supervisor.history", "supervisor_transitions",
                          "transitions", "safety.transitions"}) {
    const json* v = find_any(fw, {key});
    if (v != nullptr && v->is_array()) {
      list = v;
      break;
    }
  }
  if (list == nullptr) return out;
  auto text = [](const json& j, std::initializer_list<const char*> keys) -> ordered_json {
    const json* v = find_any(j, keys);
    if (v == nullptr) return nullptr;
    return v->is_string() ? ordered_json(v->get<std::string>()) : ordered_json(v->dump());
  };
  for (const auto& t : *list) {
    if (!t.is_object()) continue;
    ordered_json r;
    const auto ts = seconds_of(t, "t");
    r["t_s"] = ts ? ordered_json(*ts) : ordered_json(nullptr);
    r["from"] = text(t, {"from", "from_state"});
    r["to"] = text(t, {"to", "to_state", "state"});
    r["cause"] = text(t, {"cause", "reason"});
    out.push_back(r);
  }
  return out;
}

double transition_delay_s(const json& transitions, std::initializer_list<const char*> states,
                          double after_s, double last_seen_s, std::string* state) {
  for (const auto& t : transitions) {
    if (!t.is_object() || !t.contains("to") || !t["to"].is_string()) continue;
    const std::string to = t["to"].get<std::string>();
    bool wanted = false;
    for (const char* s : states)
      wanted = wanted || loose_name(to) == loose_name(s);
    if (!wanted || !t.contains("t_s") || !t["t_s"].is_number()) continue;
    const double ts = t["t_s"].get<double>();
    if (ts < after_s - 1e-9) continue;
    if (state != nullptr) *state = to;
    return std::max(0.0, ts - last_seen_s);
  }
  return -1.0;
}

namespace {

// An exit status (ChildProcess: 128 + signal) of a process that died of a fault signal:
// segmentation fault, abort, bus error, illegal instruction, arithmetic error. Not the
// signals a stop sends (SIGTERM, SIGKILL, SIGINT).
bool died_of_fault(int exit_code) {
  const int sig = exit_code - 128;
  return sig == SIGSEGV || sig == SIGABRT || sig == SIGBUS || sig == SIGILL || sig == SIGFPE;
}

// The run as the simulator saw it: outcome (parallax-hil's stop overrides it), world, time,
// path and clearance. Returns the simulated time.
double merge_run(const json& sim, const MissionInfo& info, ordered_json& r) {
  const bool have_sim = sim.is_object();
  std::string outcome = have_sim && sim.contains("outcome") && sim["outcome"].is_string()
                            ? sim["outcome"].get<std::string>()
                            : "sim_failed";
  // parallax-hil stopping the run overrides what the simulator made of it.
  if (!info.stopped_by.empty()) outcome = info.stopped_by;
  // A crash is a defect whatever the robot did, even one after the goal (the firmware's
  // teardown): it is the outcome, so that parallax-hil exits non-zero; what the simulator
  // saw stays in sim_report.
  if (died_of_fault(info.firmware_exit)) {
    outcome = "firmware_crashed";
  } else if (died_of_fault(info.sim_exit)) {
    outcome = "sim_crashed";
  }
  r["outcome"] = outcome;
  r["world"] = info.world;
  r["world_name"] = info.world_name;
  r["seed"] = info.seed;
  r["clock"] = info.clock;
  r["can"] = info.can;
  r["firmware"] = info.firmware_kind;
  r["firmware_path"] = info.firmware;
  const double time_s = have_sim ? number_or(sim, {"time_s"}, 0.0) : 0.0;
  r["time_s"] = time_s;
  const double length_m = have_sim ? number_or(sim, {"path_length_m"}, 0.0) : 0.0;
  const double shortest_m = info.shortest_path_m >= 0.0
                                ? info.shortest_path_m
                                : (have_sim ? number_or(sim, {"shortest_path_m"}, 0.0) : 0.0);
  r["path_length_m"] = length_m;
  r["shortest_path_m"] = shortest_m;
  r["path_ratio"] = path_ratio(length_m, shortest_m);
  r["min_clearance_m"] = have_sim ? as_json(number_or(sim, {"min_clearance_m"}, NAN)) : nullptr;
  // NaN: not reported; 1e9: the simulator's "no sample yet" value.
  if (r["min_clearance_m"].is_number() && !(r["min_clearance_m"].get<double>() < 1e8))
    r["min_clearance_m"] = nullptr;
  r["final_goal_distance_m"] =
      have_sim ? as_json(number_or(sim, {"final_goal_distance_m"}, 0.0)) : nullptr;
  // Collisions split by fault (the simulator's classification: the robot moving into the
  // contact or not); null fault when the simulator did not say.
  const bool collided = outcome == "collision";
  const bool fault_known =
      have_sim && sim.contains("collision_at_fault") && sim["collision_at_fault"].is_boolean();
  const bool at_fault = fault_known && sim["collision_at_fault"].get<bool>();
  r["collisions"] = collided ? 1 : 0;
  r["collisions_at_fault"] =
      collided && !fault_known ? ordered_json(nullptr) : ordered_json(collided && at_fault ? 1 : 0);
  r["collision_at_fault"] =
      collided && fault_known ? ordered_json(at_fault) : ordered_json(nullptr);
  return time_s;
}

// r[out_name]: the first of the firmware's counters `names` it reports; null and named in
// `missing` when it reports none.
void fw_counter(const json& fw, const char* out_name, std::initializer_list<const char*> names,
                ordered_json& r, std::vector<std::string>& missing) {
  std::optional<double> v;
  for (const char* n : names) {
    if ((v = counter(fw, n))) break;
  }
  if (!v) missing.emplace_back(out_name);
  r[out_name] = as_json(v);
}

// The firmware's real-time counters: deadline misses, dropped frames, heap allocations.
void merge_realtime(const json& fw, ordered_json& r, std::vector<std::string>& missing) {
  const bool have_fw = fw.is_object();
  fw_counter(fw, "deadline_misses", {"deadline_misses"}, r, missing);
  // parallax-fw: frames that arrived while perception was busy, plus frames the camera
  // produced that perception never got (counter gaps).
  if (have_fw && !counter(fw, "dropped_frames") &&
      find_any(fw, {"perception.dropped_late"}) != nullptr) {
    const double late = number_or(fw, {"perception.dropped_late"}, 0.0);
    const double skipped = number_or(fw, {"perception.skipped_by_camera"}, 0.0);
    r["dropped_frames"] = as_json(late + skipped);
    r["dropped_frames_detail"] = {{"dropped_late", as_json(late)},
                                  {"skipped_by_camera", as_json(skipped)}};
  } else {
    fw_counter(fw, "dropped_frames", {"dropped_frames", "frames_dropped"}, r, missing);
  }
  // The firmware's guarantee is about its task threads (control, perception); with --dds the
  // process also runs Cyclone's threads, which allocate by design, so that figure is kept
  // apart as heap_allocs_after_init_all_threads.
  fw_counter(fw, "heap_allocs_after_init",
             {"heap_allocs_after_init", "heap.task_thread_allocations_after_init",
              "allocs_after_init", "heap.allocations_after_init"},
             r, missing);
  if (have_fw && find_any(fw, {"heap.allocations_after_init"}) != nullptr) {
    r["heap_allocs_after_init_all_threads"] =
        as_json(number_or(fw, {"heap.allocations_after_init"}, 0.0));
  }
}

// CAN: every frame on the bus (the simulator's log) and every error either end saw.
void merge_can(const json& sim, const json& fw, ordered_json& r,
               std::vector<std::string>& missing) {
  const bool have_sim = sim.is_object();
  r["can_frames"] = have_sim ? as_json(number_or(sim, {"can_frames_logged"}, 0.0)) : nullptr;
  double mc_rejected = 0;
  if (have_sim) {
    for (const char* side : {"left", "right"}) {
      const std::string key = std::string("motor_controllers.") + side + ".commands_rejected";
      mc_rejected += number_or(sim, {key.c_str()}, 0.0);
    }
  }
  std::optional<double> fw_can = counter(fw, "can_errors");
  if (!fw_can) {
    // parallax-fw's names: E2E rejections, inbox and bus errors, failed sends.
    for (const char* n :
         {"e2e_errors", "can_rx_errors", "can_tx_errors", "can.bad_frame", "can.wrong_length",
          "can.decode_errors", "can.bus_rx_error_frames", "can.bus_rx_malformed",
          "can.bus_tx_dropped", "can.bus_io_errors", "control.send_errors"}) {
      if (auto v = counter(fw, n)) fw_can = fw_can.value_or(0.0) + *v;
    }
  }
  if (!fw_can) missing.emplace_back("can_errors (firmware side)");
  r["can_errors"] = as_json(mc_rejected + fw_can.value_or(0.0));
  r["can_errors_detail"] = {{"motor_controllers_rejected", as_json(mc_rejected)},
                            {"firmware", as_json(fw_can)}};
}

// Stage latencies and the end-to-end latency.
void merge_latency(const json& fw, ordered_json& r, std::vector<std::string>& missing) {
  r["latency_us"] = stage_latencies(fw);
  if (fw.is_object() && r["latency_us"].empty()) missing.emplace_back("latency_us");
  ordered_json e2e;
  if (const json* e = find_any(
          fw, {"e2e_latency_us", "end_to_end_latency_us", "e2e_latency", "end_to_end_latency",
               "end_to_end", "latency_us.e2e", "latency_us.end_to_end", "e2e"}))
    e2e = latency_summary_us(*e);
  if (e2e.is_null()) missing.emplace_back("e2e_latency_us");
  r["e2e_latency_us"] = e2e;
}

// The supervisor's transitions and final state; the firmware's last time and outcome; after
// a killed simulator, how soon the firmware stopped the wheels.
void merge_supervisor(const json& fw, const MissionInfo& info, ordered_json& r,
                      std::vector<std::string>& missing) {
  ordered_json sup;
  sup["transitions"] = supervisor_transitions(fw);
  const json* final_state =
      find_any(fw, {"supervisor.state", "supervisor.final_state", "final_state"});
  if (final_state != nullptr && final_state->is_string()) {
    sup["final_state"] = *final_state;
  } else if (!sup["transitions"].empty()) {
    sup["final_state"] = sup["transitions"].back()["to"];
  } else {
    sup["final_state"] = nullptr;
    missing.emplace_back("supervisor");
  }
  r["supervisor"] = sup;
  const auto fw_last = fw.is_object() ? seconds_of(fw, "last_time") : std::nullopt;
  r["firmware_last_time_s"] = fw_last ? ordered_json(*fw_last) : ordered_json(nullptr);
  const json* fw_outcome = find_any(fw, {"outcome"});
  r["firmware_outcome"] = fw_outcome ? ordered_json(*fw_outcome) : ordered_json(nullptr);
  if (info.sim_killed_at_s >= 0.0) {
    const double last_seen = fw_last.value_or(info.sim_killed_at_s);
    // SAFE_STOP is what the brief asks for; FAULT (latched) also stops the wheels, so both
    // are reported: which state came first, and when.
    const double d = safe_stop_delay_s(sup["transitions"], last_seen - 0.5, last_seen);
    std::string safe_state;
    const double ds = transition_delay_s(sup["transitions"], {"SAFE_STOP", "FAULT"},
                                         last_seen - 0.5, last_seen, &safe_state);
    auto or_null = [](double v) { return v >= 0 ? ordered_json(v) : ordered_json(nullptr); };
    r["sim_killed"] = {{"at_sim_s", info.sim_killed_at_s},
                       {"last_seen_s", last_seen},
                       {"safe_stop_delay_s", or_null(d)},
                       {"safe_state", ds >= 0 ? ordered_json(safe_state) : ordered_json(nullptr)},
                       {"safe_state_delay_s", or_null(ds)}};
  }
}

// The second simulator's robot starts again at the start pose; a firmware latched in
// SAFE_STOP must not move it. Its motor controllers count what the firmware sent.
ordered_json sim_restart_summary(const json& fw, const MissionInfo& info) {
  const json& s2 = info.restarted_sim_report;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto num_or_null = [](double v) {
    return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr);
  };
  auto both = [&](const char* key) {
    return number_or(s2, {(std::string("motor_controllers.left.") + key).c_str()}, nan) +
           number_or(s2, {(std::string("motor_controllers.right.") + key).c_str()}, nan);
  };
  return {
      {"started_at_wall_s", info.sim_restarted_at_wall_s},
      {"sim_exit", info.restarted_sim_exit},
      {"firmware_reattached", num_or_null(number_or(fw, {"clock_reattachments"}, nan))},
      {"time_s", num_or_null(number_or(s2, {"time_s"}, nan))},
      {"path_length_m", num_or_null(number_or(s2, {"path_length_m"}, nan))},
      {"firmware_steps", num_or_null(number_or(s2, {"firmware_steps"}, nan))},
      {"wheel_commands_applied", num_or_null(both("commands_applied"))},
      {"wheel_commands_refused", num_or_null(both("commands_rejected") + both("commands_replayed") +
                                             both("commands_spoofed") + both("commands_unkeyed"))},
      // Commands the new controllers refused while waiting for the firmware's next SECOC_SYNC.
      {"wheel_commands_not_synced", num_or_null(both("commands_not_synced"))},
      {"sim_report", s2.is_object() ? ordered_json(s2) : ordered_json(nullptr)}};
}

}  // namespace

ordered_json merge_reports(const json& sim, const json& fw, const MissionInfo& info) {
  ordered_json r;
  const bool have_sim = sim.is_object();
  const bool have_fw = fw.is_object();
  const double time_s = merge_run(sim, info, r);
  std::vector<std::string> missing;
  merge_realtime(fw, r, missing);
  merge_can(sim, fw, r, missing);
  merge_latency(fw, r, missing);
  merge_supervisor(fw, info, r, missing);
  if (info.sim_restarted_at_wall_s >= 0.0) r["sim_restart"] = sim_restart_summary(fw, info);
  if (info.cpu_hog_started_at_s >= 0.0) {
    r["cpu_hog"] = {{"started_at_s", info.cpu_hog_started_at_s},
                    {"cpu", info.cpu_hog_cpu},
                    {"duration_s", info.cpu_hog_duration_s},
                    {"cpu_s", info.cpu_hog_cpu_s}};
  }
  if (info.fw_killed_at_s >= 0.0 || info.fw_stopped_at_s >= 0.0) {
    auto or_null = [](double v) { return v >= 0 ? ordered_json(v) : ordered_json(nullptr); };
    r["firmware_signals"] = {{"killed_at_s", or_null(info.fw_killed_at_s)},
                             {"stopped_at_s", or_null(info.fw_stopped_at_s)},
                             {"continued_at_s", or_null(info.fw_continued_at_s)}};
  }
  r["wall_s"] = info.wall_s;
  r["realtime_factor"] = info.wall_s > 0 ? time_s / info.wall_s : 0.0;
  r["exit_codes"] = {{"sim", info.sim_exit}, {"firmware", info.firmware_exit}};
  r["missing_from_firmware"] = have_fw ? ordered_json(missing) : ordered_json("no report");
  r["sim_report"] = have_sim ? ordered_json(sim) : ordered_json(nullptr);
  r["firmware_report"] = have_fw ? ordered_json(fw) : ordered_json(nullptr);
  return r;
}

}  // namespace parallax::hil
