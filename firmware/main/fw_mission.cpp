#include "firmware/main/fw_mission.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "firmware/can/key_holder.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "firmware/main/fw_config.hpp"
#include "firmware/mapping/grid_snapshot.hpp"
#include "firmware/perception/kernel_path.hpp"
#include "hal/counter_file.hpp"
#include "hal/key_file.hpp"
#include "hal/realtime.hpp"

namespace parallax::fw {

namespace {

// Each task thread is marked hot for the heap monitor (its allocations after init are the
// ones the no-heap rule is about; Cyclone's threads and the drain thread are not). With
// --realtime: SCHED_FIFO priorities rate-monotonic (control above perception); perception
// pinned to the last CPU, control to the band helper's CPU when there is a helper (its
// short jobs then preempt the helper's bands, never the detector on the critical path;
// end-to-end p99 was lower this way than with control beside perception,
// docs/experiments/readme-history.md), else to the last CPU too; memory locked once.
class TaskThreadHook final : public exec::ThreadHook {
 public:
  void on_thread_start(std::size_t task_index, const exec::TaskSpec& spec) override {
    core::mark_this_thread_hot();
    if (!realtime_) return;
    hal::RealtimeRequest r;
    r.priority = task_index == kControlTask ? 80 : 60;
    r.cpu = task_index == kControlTask ? control_cpu_ : cpu_;
    r.lock_memory = task_index == kControlTask;
    const hal::RealtimeResult res = hal::apply_realtime(r);
    std::printf("parallax-fw: realtime %s: %s\n", spec.name,
                res.all_granted() ? "granted" : res.text());
    if (!res.all_granted()) all_granted_ = false;
  }
  bool realtime_ = false;
  int cpu_ = 0;  // the last online CPU
  int control_cpu_ = 0;
  bool all_granted_ = true;
};

// Lockstep: the tasks on this thread, on the simulator's clock. When the simulator died or
// hung: SAFE_STOP at once (clock_lost), then, if asked, wait for a restarted one and go on
// with it, latched in SAFE_STOP (it commands zero with enable off; only an operator reset
// would leave it, SAFETY.md). Every pass needs a new simulator process within
// --clock-reattach-s, else the run ends here. `loss_counted`: the last loss is counted.
exec::RunResult run_lockstep(const Options& o, hal::Board& board, Mission& m, hal::TimeNs t_start,
                             RunFacts& facts, bool& loss_counted) {
  hal::Clock& clock = board.clock();
  core::mark_this_thread_hot();  // the tasks run on this thread
  exec::RunResult rr = m.executive.run_cyclic(clock, t_start);
  while (o.clock_reattach_s > 0.0 && rr.reason == exec::StopReason::kClockStopped &&
         board.clock_loss() != hal::ClockLoss::kShutdown) {
    ++facts.clock_losses;
    loss_counted = true;
    m.control->clock_lost_cycle();
    if (!board.reattach_clock(static_cast<hal::TimeNs>(o.clock_reattach_s * 1e9))) break;
    loss_counted = false;
    if (!o.quiet) {
      std::printf("parallax-fw: clock re-attached to a restarted simulator at %.3f s\n",
                  static_cast<double>(clock.now_ns() - t_start) * 1e-9);
      std::fflush(stdout);
    }
    const std::uint64_t wakeups = rr.wakeups;
    rr = m.executive.continue_cyclic(clock);
    rr.wakeups += wakeups;
  }
  return rr;
}

// Real time: one thread per task. Start a little later so every task thread exists before
// the first release (the heap baseline is taken at the first control job).
exec::RunResult run_realtime(const Options& o, hal::Board& board, long cpus, Mission& m,
                             hal::TimeNs t_start, RunFacts& facts) {
  TaskThreadHook hook;
  hook.realtime_ = o.realtime;
  hook.cpu_ = static_cast<int>(std::max(1L, cpus)) - 1;
  hook.control_cpu_ = m.control_cpu >= 0        ? m.control_cpu
                      : m.band_helper.running() ? m.helper_start.cpu
                                                : hook.cpu_;
  const exec::RunResult rr =
      m.executive.run_threaded(board.clock(), t_start + 50 * hal::kNsPerMs, &hook);
  if (o.realtime) facts.realtime = hook.all_granted_ ? "granted" : "partly granted (see log)";
  return rr;
}

}  // namespace

double wall_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void Host::on_first_cycle() {
  hot_allocs_ = core::hot_thread_heap_allocations();
  heap_allocs_ = core::heap_allocations();
  heap_bytes_ = core::heap_bytes_allocated();
}

void HelperStart::on_start(void* context) {
  core::mark_this_thread_hot();
  const auto* h = static_cast<const HelperStart*>(context);
  if (!h->realtime) return;
  const hal::RealtimeResult res = hal::apply_realtime({60, h->cpu, false});
  std::printf("parallax-fw: realtime band helper: %s\n",
              res.all_granted() ? "granted" : res.text());
}

void DetectWorkerStart::on_start(void* context, unsigned worker) {
  core::mark_this_thread_hot();
  const auto* d = static_cast<const DetectWorkerStart*>(context);
  if (!d->realtime) return;
  const hal::RealtimeResult res = hal::apply_realtime({60, d->cpu[worker], false});
  std::printf("parallax-fw: realtime detect worker %u: %s\n", worker,
              res.all_granted() ? "granted" : res.text());
}

RunFacts base_facts(const Options& o) {
  RunFacts f;
  f.clock_spec = o.clock;
  f.can_spec = o.can;
  f.camera_spec = o.camera;
  f.detector = o.detector;
  f.policy = o.policy;
  f.calibration = o.calibration;
  f.fused_depth = o.depth == "fused";
  f.memory = o.memory != "off";
  f.start[0] = o.start[0];
  f.start[1] = o.start[1];
  f.start[2] = o.start[2];
  f.goal[0] = o.goal[0];
  f.goal[1] = o.goal[1];
  f.telemetry_file = o.telemetry;
  f.realtime = o.realtime ? "requested" : "off";
  f.heap_monitor_active = core::heap_monitor_active();
  f.clock_loss = hal::to_string(hal::ClockLoss::kNone);
  f.parameters_json = parameters_json(o);
  return f;
}

Refusal load_models(const Options& o, Mission& m, can::SecOcKey& key) {
  const app::ModelPaths paths{o.detector.c_str(), o.policy.c_str(), o.calibration.c_str()};
  if (!m.models.load(paths)) return {kExitModels, m.models.error()};
  std::string key_error;
  if (hal::load_key_file(o.can_key, key, key_error) != hal::KeyFileStatus::kOk)
    return {kExitKey, key_error};
  return {};
}

Refusal wire_tasks(const Options& o, hal::Board& board, long cpus, Mission& m, can::SecOcKey& key) {
  const bool lockstep = board.clock_kind() == hal::ClockKind::kLockstep;
  const bool telemetry_on = !o.telemetry.empty() || o.dds;
  m.control = std::make_unique<app::ControlTask>(
      control_config(o, m.robot), board.clock(), board.can(), m.supervisor, m.decisions,
      m.camera_health, m.pose, m.host, telemetry_on ? &m.telemetry : nullptr);
  m.control->set_profiling_clock(board.profiling_clock());
  const bool keyed = m.control->set_command_key(key);
  can::secure_zero(key);  // the cipher context holds the schedule; no other copy stays around
  if (!keyed) return {kExitKey, "mbed TLS refused the CAN key"};
  if (!o.secoc_trip_file.empty()) {
    // Stored before the first command: a crash may skip a trip, never reuse one.
    std::uint64_t trip = 0;
    std::string trip_error;
    if (!hal::next_counter_file(o.secoc_trip_file, can::kSecOcMaxTrip, trip, trip_error) ||
        !m.control->set_command_trip(static_cast<std::uint32_t>(trip)))
      return {kExitKey, trip_error.empty() ? "SecOC trip out of range" : trip_error,
              "--secoc-trip-file"};
  }
  if (o.dds) m.control->set_operator_commands(&m.operator_commands);

  const control::PolicyMeta& meta = m.models.policy().meta();
  app::PerceptionConfig pc = perception_config(
      o, m.robot,
      {meta.uses_sector_memory(), meta.uses_action_shield(), meta.uses_occupancy_grid(),
       meta.uses_subgoal(), meta.tracks_people(), meta.uses_motion()});
  m.use_memory = pc.use_memory;
  if (!lockstep) pc.decision_event = &m.decision_ready;
  pc.test_stall_blocks = !lockstep;  // its own thread only in the threaded executive
  // CPUs with --realtime, from the last down: perception, the detector's workers, the band
  // helper, then control on a CPU of its own when one is left (else with the band helper,
  // whose bands its short jobs then preempt rather than the detector).
  const int last_cpu = static_cast<int>(cpus) - 1;
  int next_cpu = last_cpu - 1;
  const auto workers = static_cast<unsigned>(std::max(0, o.detect_workers));
  if (workers > 0 && cpus > 1) {
    m.detect_start.realtime = o.realtime;
    for (unsigned i = 0; i < workers; ++i)
      m.detect_start.cpu[i] = std::max(0, next_cpu--);
    if (m.detect_pool.start(workers, &DetectWorkerStart::on_start, &m.detect_start))
      pc.detect_parallel = &m.detect_workers;
  }
  if (o.band_helper && cpus > 1) {
    m.helper_start.realtime = o.realtime;
    m.helper_start.cpu = std::max(0, next_cpu--);  // perception runs on the last CPU
    m.band_helper.start(&HelperStart::on_start, &m.helper_start);
    pc.band_helper = &m.band_helper;
  }
  if (m.detect_pool.helpers() > 0 && next_cpu >= 0) m.control_cpu = next_cpu;
  m.perception =
      std::make_unique<app::PerceptionTask>(pc, board.clock(), board.profiling_clock(),
                                            board.camera(), m.decisions, m.camera_health, m.pose);
  if (const auto e =
          m.perception->init(m.models.detector(), m.models.calibration(), m.models.policy());
      !e.ok()) {
    // The files passed their own checks but do not fit this camera / firmware.
    return {kExitModels, std::string(e.message.data()) + " (" + o.detector + ", " + o.policy +
                             ", " + o.calibration + ")"};
  }
  const TaskSpecs specs = task_specs(m.robot, lockstep, &m.decision_ready);
  if (!m.executive.add(specs.control, *m.control) ||
      !m.executive.add(specs.perception, *m.perception)) {
    return {kExitUsage, std::string("executive: ") + m.executive.last_error()};
  }
  return {};
}

bool open_telemetry(const Options& o, Mission& m) {
  if (o.telemetry.empty()) return true;
  if (!m.jsonl.open(o.telemetry.c_str())) return false;
  m.sinks.add(m.jsonl);
  return true;
}

void start_telemetry(const Options& o, Mission& m) {
  if (m.extra_sink) m.sinks.add(*m.extra_sink);
  if (o.telemetry.empty() && !o.dds) return;
  m.drain = std::make_unique<telemetry::TelemetryDrain>(m.telemetry, m.sinks);
  m.drain->start();
}

RunEnd run(const Options& o, hal::Board& board, long cpus, Mission& m, RunFacts& facts) {
  facts.band_helper = m.band_helper.running();
  facts.detect_workers = m.detect_pool.helpers();
  facts.memory = m.use_memory;
  facts.feedback_timeout_ms = static_cast<double>(m.supervisor.config().feedback_timeout_ns) * 1e-6;
  hal::Clock& clock = board.clock();
  const hal::TimeNs t_start = clock.now_ns();
  const bool lockstep = board.clock_kind() == hal::ClockKind::kLockstep;
  facts.executive = lockstep ? "cyclic" : "threaded";
  facts.kernel_isa = perception::optimised_isa();
  if (o.realtime && o.cpu_wakeup_latency_us >= 0) {
    if (m.wakeup_latency.hold(o.cpu_wakeup_latency_us)) {
      facts.cpu_wakeup_latency = std::to_string(o.cpu_wakeup_latency_us) + " us held";
    } else {
      facts.cpu_wakeup_latency = m.wakeup_latency.text();
    }
    std::printf("parallax-fw: realtime CPU wake-up latency: %s\n",
                facts.cpu_wakeup_latency.c_str());
  }
  if (lockstep && o.realtime) {
    const hal::RealtimeResult res = hal::apply_realtime({80, -1, true});
    facts.realtime = res.all_granted() ? "granted" : res.text();
    std::printf("parallax-fw: realtime (one thread): %s\n", facts.realtime.c_str());
  }
  if (!o.quiet) {
    std::printf(
        "parallax-fw: %s executive on %s, camera %s, CAN %s; start (%.3f, %.3f, %.3f) "
        "goal (%.3f, %.3f)\n",
        facts.executive.c_str(), o.clock.c_str(), o.camera.c_str(), o.can.c_str(), o.start[0],
        o.start[1], o.start[2], o.goal[0], o.goal[1]);
    std::fflush(stdout);
  }
  m.control->set_end_time(t_start + static_cast<hal::TimeNs>(o.duration_s * 1e9));
  bool loss_counted = false;
  const exec::RunResult rr = lockstep ? run_lockstep(o, board, m, t_start, facts, loss_counted)
                                      : run_realtime(o, board, cpus, m, t_start, facts);
  const std::uint64_t heap_end = core::heap_allocations();
  const std::uint64_t hot_end = core::hot_thread_heap_allocations();
  const std::uint64_t heap_bytes_end = core::heap_bytes_allocated();

  // One last cycle commands zero (enable off unless still driving).
  RunEnd end;
  end.reason = rr.reason;
  end.loss = board.clock_loss();
  m.control->final_cycle(!clock_lost(end));
  if (m.drain) m.drain->stop();

  facts.clock_loss = hal::to_string(end.loss);
  if (clock_lost(end) && !loss_counted) ++facts.clock_losses;
  facts.clock_reattachments = board.clock_reattachments();
  facts.heap_allocations_after_init = heap_end - m.host.heap_allocs_;
  facts.hot_thread_allocations_after_init = hot_end - m.host.hot_allocs_;
  facts.heap_bytes_after_init = heap_bytes_end - m.host.heap_bytes_;
  facts.t_start_s = static_cast<double>(t_start) * 1e-9;
  facts.firmware_time_s = static_cast<double>(clock.now_ns() - t_start) * 1e-9;
  facts.wall_time_s = wall_s() - m.wall_start_s;
  end.final_state = m.supervisor.state();
  end.last_cause = m.supervisor.last_cause();
  end.mission_end = m.control->mission_end();
  end.goal_reached = m.control->goal_reached();
  return end;
}

void finish_facts(const RunEnd& end, const Mission& m, RunFacts& facts) {
  facts.telemetry_written = m.drain ? m.drain->written() : 0;
  facts.telemetry_dropped = m.telemetry.dropped();
  const Outcome out = classify(end);
  facts.outcome = out.outcome;
  facts.message = out.message;
  facts.exit_code = out.exit_code;
}

RunParts run_parts(const Mission& m, hal::Board& board) {
  RunParts parts;
  parts.control = m.control.get();
  parts.perception = m.perception.get();
  parts.supervisor = &m.supervisor;
  parts.control_stats = &m.executive.stats(kControlTask);
  parts.perception_stats = &m.executive.stats(kPerceptionTask);
  parts.control_exec_real = &m.control->exec_real();
  parts.can = &board.can().counters();
  parts.camera = &board.camera();
  parts.utilisation = m.executive.utilisation();
  return parts;
}

void write_grid_outputs(const Options& o, const Mission& m, RunFacts& facts) {
  const mapping::LocalMap* map = m.perception ? m.perception->local_map() : nullptr;
  if (map == nullptr) return;
  std::string dir = o.grid_dir;
  if (dir.empty() && !o.report.empty()) {
    const std::filesystem::path parent = std::filesystem::path(o.report).parent_path();
    dir = parent.empty() ? "." : parent.string();
  }
  if (dir.empty()) return;
  facts.grid_dir = dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  auto write = [&](const std::string& stem, const mapping::GridSnapshot& s, const char* kind) {
    if (mapping::write_grid_files(dir.c_str(), stem.c_str(), s, facts.t_start_s, kind)) {
      facts.grid_files.push_back(stem);
    } else {
      facts.grid_files_ok = false;
      std::fprintf(stderr, "parallax-fw: cannot write the grid file %s/%s\n", dir.c_str(),
                   stem.c_str());
    }
  };
  if (const mapping::GridSnapshots* shots = m.perception->grid_snapshots(); shots != nullptr) {
    facts.grid_snapshots = shots->count();
    facts.grid_snapshots_missed = shots->missed();
    for (std::size_t i = 0; i < shots->count(); ++i) {
      const mapping::GridSnapshot& s = shots->at(i);
      char stem[32];
      std::snprintf(stem, sizeof stem, "grid_t%03ld", std::lround(s.t_s - facts.t_start_s));
      write(stem, s, "snapshot");
    }
  }
  // The end: the last frame's time and pose (the grid has not changed since).
  const app::Decision& last = m.perception->last_decision();
  auto end = std::make_unique<mapping::GridSnapshot>();
  if (!mapping::take_grid_snapshot(map->grid(), static_cast<double>(last.t_capture_ns) * 1e-9,
                                   {last.pose.x_m, last.pose.y_m, last.pose.yaw_rad}, *end)) {
    facts.grid_files_ok = false;
    return;
  }
  write("grid_end", *end, "end");
}

void write_outcome(const Options& o, const RunFacts& facts, const RunParts& parts) {
  if (!o.report.empty()) {
    if (!write_report(o.report, report_json(facts, parts))) {
      std::fprintf(stderr, "parallax-fw: cannot write the report %s\n", o.report.c_str());
    }
  }
  std::printf("parallax-fw: %s (%s)\n", facts.outcome.c_str(), facts.message.c_str());
}

int refuse(const Options& o, Mission* m, const Refusal& r) {
  if (r.exit_code != kExitModels && r.exit_code != kExitKey && r.exit_code != kExitSecurity) {
    std::fprintf(stderr, "parallax-fw: %s\n", r.message.c_str());
    return r.exit_code;
  }
  RunFacts f = base_facts(o);
  const bool models = r.exit_code == kExitModels;
  f.outcome = models                         ? "model_check_failed"
              : r.exit_code == kExitSecurity ? "dds_security_refused"
                                             : "can_key_refused";
  f.exit_code = r.exit_code;
  f.message = "mission refused: " + r.message + (models ? "" : std::string(" (see ") + r.see + ")");
  std::fprintf(stderr, "parallax-fw: %s\n", f.message.c_str());
  RunParts parts;
  // A model refusal reports the supervisor's FAULT; a key refusal starts nothing.
  if (models && m != nullptr) {
    exec::SafetyInputs in;
    in.models_ok = false;
    m->supervisor.step(in);
    parts.supervisor = &m->supervisor;
  }
  write_outcome(o, f, parts);
  return r.exit_code;
}

void print_summary(const RunFacts& facts, const Mission& m) {
  const auto& st = m.perception->stages();
  std::printf(
      "parallax-fw: %.1f s firmware time, %.1f s wall; control %llu cycles, %llu deadline "
      "misses; perception %llu decisions, %llu late frames dropped; detect p50 %.1f ms; "
      "end-to-end p50 %.1f ms; heap allocations after init %llu\n",
      facts.firmware_time_s, facts.wall_time_s,
      static_cast<unsigned long long>(m.control->counters().cycles),
      static_cast<unsigned long long>(m.executive.stats(kControlTask).deadline_misses),
      static_cast<unsigned long long>(m.perception->counters().decisions),
      static_cast<unsigned long long>(m.perception->counters().dropped_late),
      static_cast<double>(st.detect.percentile_ns(0.5)) * 1e-6,
      static_cast<double>(m.control->end_to_end().percentile_ns(0.5)) * 1e-6,
      static_cast<unsigned long long>(facts.heap_allocations_after_init));
}

}  // namespace parallax::fw
