// parallax-fw's wiring and run: the objects of one mission, allocated once at init, wired
// to a hal::Board from the options (fw_config.hpp), run on the executive and summed up in
// RunFacts for the report. The board comes from the caller (hal::open_board in fw_main, a
// fake one in tests), so nothing here names a backend.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "firmware/app/app_channels.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/app/detect_workers.hpp"
#include "firmware/app/mission_host.hpp"
#include "firmware/app/model_store.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/can/secoc.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/exec/double_buffer.hpp"
#include "firmware/exec/executive.hpp"
#include "firmware/exec/helper_thread.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/exec/worker_pool.hpp"
#include "firmware/main/fw_options.hpp"
#include "firmware/main/fw_outcome.hpp"
#include "firmware/main/fw_report.hpp"
#include "firmware/telemetry/jsonl_sink.hpp"
#include "firmware/telemetry/tee_sink.hpp"
#include "firmware/telemetry/telemetry_drain.hpp"
#include "hal/board.hpp"
#include "hal/realtime.hpp"

namespace parallax::fw {

inline constexpr std::size_t kControlTask = 0;  // Executive::add() order
inline constexpr std::size_t kPerceptionTask = 1;
using Exec = exec::Executive<2>;

// The executive as the control task's host; takes the heap baseline at the first job.
class Host final : public app::MissionHost {
 public:
  explicit Host(Exec& e) : exec_(e) {}
  [[nodiscard]] std::uint32_t control_consecutive_misses() const override {
    return exec_.live_consecutive_misses(kControlTask);
  }
  void request_stop() override { exec_.request_stop(); }
  void on_first_cycle() override;
  [[nodiscard]] app::DeadlineMisses deadline_misses() const override {
    return {exec_.live_deadline_misses(kControlTask), exec_.live_deadline_misses(kPerceptionTask)};
  }
  std::uint64_t heap_allocs_ = 0;
  std::uint64_t hot_allocs_ = 0;
  std::uint64_t heap_bytes_ = 0;

 private:
  Exec& exec_;
};

// The band helper's thread (PerceptionConfig::band_helper): hot for the heap monitor like
// the task threads; with --realtime, SCHED_FIFO at perception's priority, pinned to the CPU
// before perception's, so that the detector and the bands run at the same time.
struct HelperStart {
  bool realtime = false;
  int cpu = 0;
  static void on_start(void* context);
};

// The detector's helper threads (PerceptionConfig::detect_parallel, --detect-workers): hot
// for the heap monitor; with --realtime, SCHED_FIFO at perception's priority, worker i
// pinned to cpu[i].
struct DetectWorkerStart {
  bool realtime = false;
  std::array<int, exec::WorkerPool::kMaxHelpers> cpu{};
  static void on_start(void* context, unsigned worker);
};

// Everything the run needs, allocated once at init (several MiB: model bytes, arenas).
struct Mission {
  explicit Mission(const exec::SafetyConfig& safety) : supervisor(safety) {}
  telemetry::TelemetryQueue telemetry;
  app::ModelStore models;
  exec::DoubleBuffer<app::CameraHealth> camera_health;
  exec::DoubleBuffer<app::PoseSample> pose;
  exec::SafetySupervisor supervisor;
  exec::DoubleBuffer<app::Decision> decisions;
  hal::Event decision_ready;  // perception → control, realtime mode (see the task specs)
  exec::DoubleBuffer<app::OperatorCommand> operator_commands;  // drain thread → control
  Exec executive;
  Host host{executive};
  std::unique_ptr<app::ControlTask> control;
  std::unique_ptr<app::PerceptionTask> perception;
  // Telemetry: the JSON-lines file and an optional second sink (DDS) behind one tee.
  telemetry::JsonlSink jsonl;
  std::unique_ptr<telemetry::TelemetrySink> extra_sink;
  telemetry::TeeSink<2> sinks;
  std::unique_ptr<telemetry::TelemetryDrain> drain;
  // The robot the tasks and the DDS sink are wired for (robot_params.hpp): every size,
  // limit and camera value the firmware uses comes from here.
  config::RobotParams robot = config::kDefaultRobot;
  double wall_start_s = 0.0;  // when the program started (the report's wall time)
  bool use_memory = true;     // the state's sector memory, as wired
  HelperStart helper_start;
  DetectWorkerStart detect_start;
  int control_cpu = -1;          // with --realtime and detect workers; -1: the band helper rule
  exec::WorkerPool detect_pool;  // declared after the tasks: stopped before they go
  app::DetectWorkers detect_workers{detect_pool};
  exec::HelperThread band_helper;        // declared last: stopped first, before the tasks go
  hal::CpuWakeupLatency wakeup_latency;  // --realtime's PM QoS request, held for the run
};

// What a refused start-up says: the exit status and the message (the report is written).
struct Refusal {
  int exit_code = kExitOk;  // kExitOk: not refused
  std::string message;
  // The option to look at, for a key refusal's message (the trip file's is refused the same
  // way: kExitKey, outcome can_key_refused; DDS Security's: kExitSecurity,
  // dds_security_refused, see --dds-security).
  const char* see = "--can-key";
};

// CLOCK_MONOTONIC in seconds.
double wall_s();

// The report's facts known before the run.
RunFacts base_facts(const Options& o);

// Loads and checks the model files and the CAN key (before anything touches the
// hardware).
Refusal load_models(const Options& o, Mission& m, can::SecOcKey& key);

// Builds the two tasks on `board` and adds them to the executive; starts the band helper
// when asked for and `cpus` > 1. The key is handed to the control task and wiped.
Refusal wire_tasks(const Options& o, hal::Board& board, long cpus, Mission& m, can::SecOcKey& key);

// Opens the JSON-lines file (if asked for); false: it cannot be written.
bool open_telemetry(const Options& o, Mission& m);
// Starts the drain thread when there is any sink (the file, or `m.extra_sink`).
void start_telemetry(const Options& o, Mission& m);

// Runs the mission to its end (goal, time limit, lost clock, signal) and commands the
// last zero. Fills the run's part of `facts`; returns what classify() needs.
RunEnd run(const Options& o, hal::Board& board, long cpus, Mission& m, RunFacts& facts);

// The report's facts after the run, the outcome included.
void finish_facts(const RunEnd& end, const Mission& m, RunFacts& facts);
RunParts run_parts(const Mission& m, hal::Board& board);

// With an occupancy-grid policy: the grid as the perception task held it at the end and its
// snapshots, as files (mapping::write_grid_files: grid_end, grid_tNNN with NNN the whole
// seconds since the start) in --grid-dir, else in --report's directory; nothing without
// either. Fills the facts' grid fields. After the run (it allocates).
void write_grid_outputs(const Options& o, const Mission& m, RunFacts& facts);

// Writes the report (if asked for) and the last line.
void write_outcome(const Options& o, const RunFacts& facts, const RunParts& parts);
// A refusal's report and message; returns its exit status. A model refusal latches the
// supervisor in FAULT first (the report shows it).
int refuse(const Options& o, Mission* m, const Refusal& r);

void print_summary(const RunFacts& facts, const Mission& m);

}  // namespace parallax::fw
