// parallax-fw: the Parallax controller. The composition root: it parses the command line,
// loads and checks the model files, opens the board (hal/board.hpp — the only hardware
// interface it sees), wires the control and perception/decision tasks to the executive and
// the telemetry path, runs the mission and writes the report.
//
//   parallax-fw --can udp:X --clock lockstep:X --camera shm:X
//               --start 0.5 0.5 0.7854 --goal 5.5 5.5 --report fw.json --telemetry fw.jsonl
//               [--dds [cyclonedds.xml]]
//
// Telemetry leaves through the lock-free queue to the drain thread, which writes JSON lines
// and/or DDS (--dds); the drain thread also polls DDS goals and e-stops and hands the
// accepted ones to the control task through a DoubleBuffer. The tasks never call DDS.
//
// A lockstep clock runs the tasks on one thread (Executive::run_cyclic: deterministic); the
// realtime clock runs one thread per task (run_threaded), with SCHED_FIFO/affinity/mlockall
// when --realtime is given.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "firmware/app/app_channels.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/app/mission_host.hpp"
#include "firmware/app/model_store.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/control/robot_configs.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "firmware/exec/double_buffer.hpp"
#include "firmware/exec/executive.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/main/fw_options.hpp"
#include "firmware/main/fw_report.hpp"
#include "firmware/telemetry/jsonl_sink.hpp"
#include "firmware/telemetry/tee_sink.hpp"
#include "firmware/telemetry/telemetry_drain.hpp"
#if PARALLAX_FW_DDS
#include "firmware/telemetry/dds/dds_sink.hpp"
#endif
#include "hal/board.hpp"
#include "hal/key_file.hpp"
#include "hal/realtime.hpp"

namespace {

using parallax::config::kDefaultRobot;
namespace app = parallax::app;
namespace exec = parallax::exec;
namespace fw = parallax::fw;

constexpr int kExitOk = 0;
constexpr int kExitStopped = 1;
constexpr int kExitUsage = 2;
constexpr int kExitModels = 3;
constexpr int kExitBoard = 4;
constexpr int kExitKey = 5;  // the WHEEL_CMD key file was refused (firmware/can/SECOC.md)

constexpr std::size_t kControlTask = 0;  // add() order
constexpr std::size_t kPerceptionTask = 1;
using Exec = exec::Executive<2>;

Exec* g_exec = nullptr;  // for the signal handler only

extern "C" void on_signal(int /*sig*/) {
  if (g_exec != nullptr) g_exec->request_stop();  // one atomic store: async-signal-safe
}

double wall_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The executive as the control task's host; takes the heap baseline at the first job.
class Host final : public app::MissionHost {
 public:
  explicit Host(Exec& e) : exec_(e) {}
  [[nodiscard]] std::uint32_t control_consecutive_misses() const override {
    return exec_.live_consecutive_misses(kControlTask);
  }
  void request_stop() override { exec_.request_stop(); }
  void on_first_cycle() override {
    hot_allocs_ = parallax::core::hot_thread_heap_allocations();
    heap_allocs_ = parallax::core::heap_allocations();
    heap_bytes_ = parallax::core::heap_bytes_allocated();
  }
  [[nodiscard]] app::DeadlineMisses deadline_misses() const override {
    return {exec_.live_deadline_misses(kControlTask), exec_.live_deadline_misses(kPerceptionTask)};
  }
  std::uint64_t heap_allocs_ = 0;
  std::uint64_t hot_allocs_ = 0;
  std::uint64_t heap_bytes_ = 0;

 private:
  Exec& exec_;
};

// Each task thread is marked hot for the heap monitor (its allocations after init are the
// ones the no-heap rule is about; Cyclone's threads and the drain thread are not). With
// --realtime: SCHED_FIFO priorities rate-monotonic (control above perception); perception
// pinned to the last CPU, control to the band helper's CPU when there is a helper (its
// short jobs then preempt the helper's bands, never the detector on the critical path;
// 3 realtime runs each, docs/experiments: end-to-end p99 10.9 ms this way, 14.5 ms with
// control beside perception), else to the last CPU too; memory locked once.
class TaskThreadHook final : public exec::ThreadHook {
 public:
  void on_thread_start(std::size_t task_index, const exec::TaskSpec& spec) override {
    parallax::core::mark_this_thread_hot();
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
  int cpu_ = 0;  // set to the last online CPU in main()
  int control_cpu_ = 0;
  bool all_granted_ = true;
};

// The band helper's thread (PerceptionConfig::band_helper): hot for the heap monitor like
// the task threads; with --realtime, SCHED_FIFO at perception's priority, pinned to the CPU
// before perception's, so that the detector and the bands run at the same time.
struct HelperStart {
  bool realtime = false;
  int cpu = 0;
  static void on_start(void* context) {
    parallax::core::mark_this_thread_hot();
    const auto* h = static_cast<const HelperStart*>(context);
    if (!h->realtime) return;
    const hal::RealtimeResult res = hal::apply_realtime({60, h->cpu, false});
    std::printf("parallax-fw: realtime band helper: %s\n",
                res.all_granted() ? "granted" : res.text());
  }
};

// Everything the run needs, allocated once at init (several MiB: model bytes, arenas).
struct Mission {
  parallax::telemetry::TelemetryQueue telemetry;
  app::ModelStore models;
  exec::DoubleBuffer<app::CameraHealth> camera_health;
  exec::DoubleBuffer<app::PoseSample> pose;
  exec::SafetySupervisor supervisor;
  exec::DoubleBuffer<app::Decision> decisions;
  hal::Event decision_ready;  // perception → control, realtime mode (see the task specs)
  exec::DoubleBuffer<app::OperatorCommand> operator_commands;  // drain thread → control
  Exec executive;
  HelperStart helper_start;
  exec::HelperThread band_helper;  // declared last: stopped first, before the tasks go
};

#if PARALLAX_FW_DDS
namespace dds = parallax::telemetry::dds;

// The DDS sink for --dds: ROS stamps on the shared simulation time under lockstep, on
// system time (what ROS nodes stamp with) in real time.
std::unique_ptr<dds::DdsSink> make_dds_sink(const fw::Options& o, hal::Clock& clock, bool lockstep,
                                            Mission& m) {
  dds::DdsSinkConfig c;
  c.telemetry.dds.domain_id = static_cast<std::uint32_t>(o.dds_domain);
  c.telemetry.dds.cyclonedds_config = o.dds_config.c_str();
  c.telemetry.goal.arena.x_min_m = o.dds_arena_m[0];
  c.telemetry.goal.arena.y_min_m = o.dds_arena_m[1];
  c.telemetry.goal.arena.x_max_m = o.dds_arena_m[2];
  c.telemetry.goal.arena.y_max_m = o.dds_arena_m[3];
  c.telemetry.goal.arena.wall_margin_m = kDefaultRobot.chassis.footprint_radius_m;
  if (!lockstep) {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    c.stamp_offset_ns =
        static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec - clock.now_ns();
  }
  c.image_width_px = kDefaultRobot.camera.width_px;
  c.image_height_px = kDefaultRobot.camera.height_px;
  c.hfov_rad = kDefaultRobot.camera.hfov_rad;
  return std::make_unique<dds::DdsSink>(c, clock, m.operator_commands);
}

void dds_facts(const fw::Options& o, const dds::DdsSink& s, fw::DdsFacts& f) {
  f.enabled = true;
  f.ok = s.ok();
  f.config = o.dds_config;
  f.domain = static_cast<unsigned>(o.dds_domain);
  const dds::CommandStats& c = s.dds().command_stats();
  f.records = s.counters().records;
  f.write_failures = c.write_failures;
  f.goals_accepted = c.goals_accepted;
  f.estops_accepted = c.estops_accepted;
  f.goals_forwarded = s.counters().goals_forwarded;
  f.estops_forwarded = s.counters().estops_forwarded;
  f.rejected_total = c.rejected.total();
  for (std::size_t r = 1; r < dds::kInputRejectCount; ++r) {
    const auto reason = static_cast<dds::InputReject>(r);
    f.rejected.emplace_back(dds::to_string(reason), c.rejected.get(reason));
  }
}
#endif

fw::RunFacts base_facts(const fw::Options& o) {
  fw::RunFacts f;
  f.clock_spec = o.board.clock;
  f.can_spec = o.board.can;
  f.camera_spec = o.board.camera;
  f.detector = o.detector;
  f.policy = o.policy;
  f.calibration = o.calibration;
  f.fused_depth = o.fused_depth;
  f.memory = o.memory != 0;
  f.start[0] = o.start_x_m;
  f.start[1] = o.start_y_m;
  f.start[2] = o.start_yaw_rad;
  f.goal[0] = o.goal_x_m;
  f.goal[1] = o.goal_y_m;
  f.telemetry_file = o.telemetry;
  f.realtime = o.realtime ? "requested" : "off";
  f.heap_monitor_active = parallax::core::heap_monitor_active();
  f.clock_loss = hal::to_string(hal::ClockLoss::kNone);
  return f;
}

void finish(const fw::Options& o, const fw::RunFacts& facts, const fw::RunParts& parts) {
  if (!o.report.empty()) {
    if (!fw::write_report(o.report, fw::report_json(facts, parts))) {
      std::fprintf(stderr, "parallax-fw: cannot write the report %s\n", o.report.c_str());
    }
  }
  std::printf("parallax-fw: %s (%s)\n", facts.outcome.c_str(), facts.message.c_str());
}

// A model that fails its checks: the supervisor latches FAULT, the mission is refused.
int refuse_models(const fw::Options& o, Mission& m, const std::string& why) {
  exec::SafetyInputs in;
  in.models_ok = false;
  m.supervisor.step(in);
  fw::RunFacts f = base_facts(o);
  f.outcome = "model_check_failed";
  f.exit_code = kExitModels;
  f.message = "mission refused: " + why;
  std::fprintf(stderr, "parallax-fw: %s\n", f.message.c_str());
  fw::RunParts parts;
  parts.supervisor = &m.supervisor;
  finish(o, f, parts);
  return kExitModels;
}

// A refused key file: no wheel command would be accepted, so no mission is started.
int refuse_key(const fw::Options& o, const std::string& why) {
  fw::RunFacts f = base_facts(o);
  f.outcome = "can_key_refused";
  f.exit_code = kExitKey;
  f.message = "mission refused: " + why + " (see --can-key)";
  std::fprintf(stderr, "parallax-fw: %s\n", f.message.c_str());
  finish(o, f, fw::RunParts{});
  return kExitKey;
}

}  // namespace

int main(int argc, char** argv) {
  fw::Options o;
  std::string err;
  switch (fw::parse_options(argc, argv, o, err)) {
    case fw::ParseResult::kHelp:
      std::fputs(fw::usage_text(), stdout);
      return kExitOk;
    case fw::ParseResult::kError:
      std::fprintf(stderr, "parallax-fw: %s\n%s", err.c_str(), fw::usage_text());
      return kExitUsage;
    case fw::ParseResult::kOk:
      break;
  }
  const double wall0 = wall_s();
  auto m = std::make_unique<Mission>();

  if (o.feedback_timeout_ms > 0.0) {
    exec::SafetyConfig sc;
    sc.feedback_timeout_ns = static_cast<hal::TimeNs>(o.feedback_timeout_ms * 1e6);
    m->supervisor = exec::SafetySupervisor(sc);
  }

  // ---- models: checked before anything touches the hardware ---------------------------
  const app::ModelPaths paths{o.detector.c_str(), o.policy.c_str(), o.calibration.c_str()};
  if (!m->models.load(paths)) return refuse_models(o, *m, m->models.error());
  parallax::can::SecOcKey can_key{};
  std::string key_error;
  if (hal::load_key_file(o.can_key, can_key, key_error) != hal::KeyFileStatus::kOk)
    return refuse_key(o, key_error);

  // ---- board ---------------------------------------------------------------------------
  hal::OpenedBoard opened = hal::open_board(o.board);
  if (!opened.board) {
    std::fprintf(stderr, "parallax-fw: %s\n", opened.error.c_str());
    return kExitBoard;
  }
  hal::Board& board = *opened.board;
  const bool lockstep = board.clock_kind() == hal::ClockKind::kLockstep;

  // ---- tasks ---------------------------------------------------------------------------
  const auto& robot = kDefaultRobot;
  const hal::TimeNs control_period =
      static_cast<hal::TimeNs>(std::llround(1e9 / robot.timing.control_rate_hz));
  const hal::TimeNs camera_period =
      static_cast<hal::TimeNs>(std::llround(1e9 / robot.camera.rate_hz));
  Host host(m->executive);

  app::ControlConfig cc;
  cc.period_ns = control_period;
  cc.start = {o.start_x_m, o.start_y_m, o.start_yaw_rad};
  cc.goal_x_m = o.goal_x_m;
  cc.goal_y_m = o.goal_y_m;
  cc.goal_radius_m = o.goal_radius_m;
  cc.limits = parallax::control::kinematic_limits(robot);
  cc.odometry = parallax::control::odometry_geometry(robot);
  cc.models_ok = true;
#if !PARALLAX_FW_DDS
  if (o.dds) {
    std::fprintf(stderr, "parallax-fw: --dds: this build has no Cyclone DDS\n");
    return kExitUsage;
  }
#endif
  const bool telemetry_on = !o.telemetry.empty() || o.dds;
  auto control = std::make_unique<app::ControlTask>(cc, board.clock(), board.can(), m->supervisor,
                                                    m->decisions, m->camera_health, m->pose, host,
                                                    telemetry_on ? &m->telemetry : nullptr);
  control->set_profiling_clock(board.profiling_clock());
  if (!control->set_command_key(can_key)) return refuse_key(o, "mbed TLS refused the CAN key");
  can_key.fill(0);  // the cipher context holds the schedule; no other copy stays around
  if (o.dds) control->set_operator_commands(&m->operator_commands);

  app::PerceptionConfig pc;
  pc.camera_period_ns = camera_period;
  pc.goal_x_m = o.goal_x_m;
  pc.goal_y_m = o.goal_y_m;
  pc.start = cc.start;
  // As the policy was trained, unless forced (a contradiction is refused at init).
  pc.use_memory = o.memory < 0 ? m->models.policy().meta().uses_sector_memory() : o.memory == 1;
  pc.use_shield = m->models.policy().meta().uses_action_shield();
  if (o.shield_margin_m >= 0.0) pc.shield.margin_m = o.shield_margin_m;
  pc.shield.avoid_unseen = o.shield_unseen;
  pc.shield.turn_in_place_when_blocked = o.shield_turn_in_place;
  pc.shield.keep_turn_direction_when_blocked = o.shield_keep_turn;
  pc.shield.memory_keep_within_m = o.shield_memory_keep_m;
  pc.shield.memory_body_depth_m = o.shield_memory_body_m;
  pc.shield_governor = o.shield_governor;
  pc.depth_mode = o.fused_depth ? parallax::perception::DepthMode::kFused
                                : parallax::perception::DepthMode::kObjectsOnly;
  // The robot's size, limits and camera: the shield's reach and ramp, the memory's and the
  // state's camera geometry, Eq. 7's top speed (robot_configs.hpp).
  pc.shield = parallax::control::with_robot(pc.shield, robot);
  pc.memory = parallax::control::with_robot(pc.memory, robot);
  pc.state = parallax::control::with_robot(pc.state, robot);
  pc.actions = parallax::control::with_robot(pc.actions, robot);
  if (!lockstep) pc.decision_event = &m->decision_ready;
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (o.band_helper && cpus > 1) {
    m->helper_start.realtime = o.realtime;
    m->helper_start.cpu = static_cast<int>(cpus) - 2;  // perception runs on the last CPU
    m->band_helper.start(&HelperStart::on_start, &m->helper_start);
    pc.band_helper = &m->band_helper;
  }
  auto perception = std::make_unique<app::PerceptionTask>(pc, board.clock(),
                                                          board.profiling_clock(), board.camera(),
                                                          m->decisions, m->camera_health, m->pose);
  if (const auto e =
          perception->init(m->models.detector(), m->models.calibration(), m->models.policy());
      !e.ok()) {
    // The files passed their own checks but do not fit this camera / firmware.
    return refuse_models(o, *m,
                         std::string(e.message.data()) + " (" + o.detector + ", " + o.policy +
                             ", " + o.calibration + ")");
  }

  exec::TaskSpec control_spec{"control", control_period, control_period, 0};
  // Perception 1 ms after the camera instant, so under lockstep it sees the frame of that
  // instant (the simulator renders it in the tick after the firmware ran).
  exec::TaskSpec perception_spec{"perception", camera_period, camera_period, hal::kNsPerMs};
  // In real time the camera's phase is its own: perception starts when a frame arrives
  // (not up to a period later), and the control task also runs the moment a decision is
  // written (not up to 10 ms later). Frame → wheel command is then the perception job
  // plus one control job (firmware/exec/EXECUTIVE.md). Lockstep keeps the fixed grid.
  if (!lockstep) {
    perception_spec.input_driven = true;
    control_spec.wake_event = &m->decision_ready;
  }
  if (!m->executive.add(control_spec, *control) ||
      !m->executive.add(perception_spec, *perception)) {
    std::fprintf(stderr, "parallax-fw: executive: %s\n", m->executive.last_error());
    return kExitUsage;
  }

  // ---- telemetry -----------------------------------------------------------------------
  parallax::telemetry::JsonlSink sink;
  parallax::telemetry::TeeSink<2> sinks;
#if PARALLAX_FW_DDS
  std::unique_ptr<dds::DdsSink> dds_sink;
#endif
  std::unique_ptr<parallax::telemetry::TelemetryDrain> drain;
  if (!o.telemetry.empty()) {
    if (!sink.open(o.telemetry.c_str())) {
      std::fprintf(stderr, "parallax-fw: cannot write telemetry %s\n", o.telemetry.c_str());
      return kExitUsage;
    }
    sinks.add(sink);
  }
#if PARALLAX_FW_DDS
  if (o.dds) {
    dds_sink = make_dds_sink(o, board.clock(), lockstep, *m);
    // Telemetry is not worth refusing the mission for: say so, run, and report dds.ok.
    if (!dds_sink->ok()) {
      std::fprintf(stderr, "parallax-fw: --dds: DDS could not start (config %s, domain %d)\n",
                   o.dds_config.c_str(), o.dds_domain);
    }
    sinks.add(*dds_sink);
  }
#endif
  if (telemetry_on) {
    drain = std::make_unique<parallax::telemetry::TelemetryDrain>(m->telemetry, sinks);
    drain->start();
  }

  // ---- run -----------------------------------------------------------------------------
  g_exec = &m->executive;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  fw::RunFacts facts = base_facts(o);
  facts.band_helper = m->band_helper.running();
  facts.memory = pc.use_memory;
  facts.feedback_timeout_ms =
      static_cast<double>(m->supervisor.config().feedback_timeout_ns) * 1e-6;
  hal::Clock& clock = board.clock();
  const hal::TimeNs t_start = clock.now_ns();
  TaskThreadHook hook;
  hook.realtime_ = o.realtime;
  hook.cpu_ = static_cast<int>(std::max(1L, cpus)) - 1;
  hook.control_cpu_ = m->band_helper.running() ? m->helper_start.cpu : hook.cpu_;
  exec::RunResult rr;
  bool loss_counted = false;  // the last clock loss is in facts.clock_losses already
  if (lockstep) {
    facts.executive = "cyclic";
    if (o.realtime) {
      const hal::RealtimeResult res = hal::apply_realtime({80, -1, true});
      facts.realtime = res.all_granted() ? "granted" : res.text();
      std::printf("parallax-fw: realtime (one thread): %s\n", facts.realtime.c_str());
    }
  } else {
    facts.executive = "threaded";
  }
  if (!o.quiet) {
    std::printf(
        "parallax-fw: %s executive on %s, camera %s, CAN %s; start (%.3f, %.3f, %.3f) "
        "goal (%.3f, %.3f)\n",
        facts.executive.c_str(), o.board.clock.c_str(), o.board.camera.c_str(), o.board.can.c_str(),
        o.start_x_m, o.start_y_m, o.start_yaw_rad, o.goal_x_m, o.goal_y_m);
    std::fflush(stdout);
  }
  control->set_end_time(t_start + static_cast<hal::TimeNs>(o.duration_s * 1e9));
  if (lockstep) {
    parallax::core::mark_this_thread_hot();  // the tasks run on this thread
    rr = m->executive.run_cyclic(clock, t_start);
    // The simulator died or hung: SAFE_STOP at once (clock_lost), then, if asked, wait for a
    // restarted one and go on with it, latched in SAFE_STOP (it commands zero with enable
    // off; only an operator reset would leave it, SAFETY.md). Every pass needs a new
    // simulator process within --clock-reattach-s, else the run ends here.
    while (o.clock_reattach_s > 0.0 && rr.reason == exec::StopReason::kClockStopped &&
           board.clock_loss() != hal::ClockLoss::kShutdown) {
      ++facts.clock_losses;
      loss_counted = true;
      control->clock_lost_cycle();
      if (!board.reattach_clock(static_cast<hal::TimeNs>(o.clock_reattach_s * 1e9))) break;
      loss_counted = false;
      if (!o.quiet) {
        std::printf("parallax-fw: clock re-attached to a restarted simulator at %.3f s\n",
                    static_cast<double>(clock.now_ns() - t_start) * 1e-9);
        std::fflush(stdout);
      }
      const std::uint64_t wakeups = rr.wakeups;
      rr = m->executive.continue_cyclic(clock);
      rr.wakeups += wakeups;
    }
  } else {
    // Start a little later so every task thread exists before the first release (the heap
    // baseline is taken at the first control job).
    rr = m->executive.run_threaded(clock, t_start + 50 * hal::kNsPerMs, &hook);
    if (o.realtime) facts.realtime = hook.all_granted_ ? "granted" : "partly granted (see log)";
  }
  const std::uint64_t heap_end = parallax::core::heap_allocations();
  const std::uint64_t hot_end = parallax::core::hot_thread_heap_allocations();
  const std::uint64_t heap_bytes_end = parallax::core::heap_bytes_allocated();

  // ---- end: one last cycle commands zero (enable off unless still driving) -------------
  const hal::ClockLoss loss = board.clock_loss();
  const bool clock_lost =
      rr.reason == exec::StopReason::kClockStopped && loss != hal::ClockLoss::kShutdown;
  const bool sim_ended = rr.reason == exec::StopReason::kClockStopped && !clock_lost;
  control->final_cycle(!clock_lost);
  if (drain) drain->stop();

  facts.clock_loss = hal::to_string(loss);
  if (clock_lost && !loss_counted) ++facts.clock_losses;
  facts.clock_reattachments = board.clock_reattachments();
  facts.heap_allocations_after_init = heap_end - host.heap_allocs_;
  facts.hot_thread_allocations_after_init = hot_end - host.hot_allocs_;
  facts.heap_bytes_after_init = heap_bytes_end - host.heap_bytes_;
  facts.t_start_s = static_cast<double>(t_start) * 1e-9;
  facts.firmware_time_s = static_cast<double>(clock.now_ns() - t_start) * 1e-9;
  facts.wall_time_s = wall_s() - wall0;
  facts.telemetry_written = drain ? drain->written() : 0;
  facts.telemetry_dropped = m->telemetry.dropped();
#if PARALLAX_FW_DDS
  if (dds_sink) dds_facts(o, *dds_sink, facts.dds);
#endif
  const exec::SafetyState final_state = m->supervisor.state();
  const bool stopped =
      final_state == exec::SafetyState::kSafeStop || final_state == exec::SafetyState::kFault;
  if (clock_lost) {
    facts.outcome = "clock_lost";
    facts.message = std::string("the clock was lost (") + hal::to_string(loss) +
                    "): wheels commanded to zero, enable off";
  } else if (control->mission_end() == app::MissionEnd::kGoalReached) {
    facts.outcome = "goal_reached";
    facts.message = "goal reached by odometry; robot stopped";
  } else if (stopped) {
    facts.outcome = final_state == exec::SafetyState::kFault ? "fault" : "safe_stop";
    facts.message = std::string("supervisor ") + exec::to_string(final_state) + " (" +
                    exec::to_string(m->supervisor.last_cause()) + ")";
  } else if (sim_ended) {
    facts.outcome = control->goal_reached() ? "goal_reached" : "sim_ended";
    facts.message = "the simulator ended the run";
  } else if (control->mission_end() == app::MissionEnd::kTimeLimit) {
    facts.outcome = "time_limit";
    facts.message = "--duration-s reached";
  } else {
    facts.outcome = "interrupted";
    facts.message = "stopped by a signal";
  }
  facts.exit_code =
      (clock_lost || stopped || facts.outcome == "interrupted") ? kExitStopped : kExitOk;
  fw::RunParts parts;
  parts.control = control.get();
  parts.perception = perception.get();
  parts.supervisor = &m->supervisor;
  parts.control_stats = &m->executive.stats(kControlTask);
  parts.perception_stats = &m->executive.stats(kPerceptionTask);
  parts.control_exec_real = &control->exec_real();
  parts.can = &board.can().counters();
  parts.utilisation = m->executive.utilisation();
  g_exec = nullptr;
  finish(o, facts, parts);
  if (!o.quiet) {
    const auto& st = perception->stages();
    std::printf(
        "parallax-fw: %.1f s firmware time, %.1f s wall; control %llu cycles, %llu deadline "
        "misses; perception %llu decisions, %llu late frames dropped; detect p50 %.1f ms; "
        "end-to-end p50 %.1f ms; heap allocations after init %llu\n",
        facts.firmware_time_s, facts.wall_time_s,
        static_cast<unsigned long long>(control->counters().cycles),
        static_cast<unsigned long long>(m->executive.stats(kControlTask).deadline_misses),
        static_cast<unsigned long long>(perception->counters().decisions),
        static_cast<unsigned long long>(perception->counters().dropped_late),
        static_cast<double>(st.detect.percentile_ns(0.5)) * 1e-6,
        static_cast<double>(control->end_to_end().percentile_ns(0.5)) * 1e-6,
        static_cast<unsigned long long>(facts.heap_allocations_after_init));
  }
  return facts.exit_code;
}
