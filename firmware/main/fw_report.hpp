// parallax-fw's run report (--report FILE.json), written once at exit (allocation is fine
// there). Durations in microseconds; "sim" times on the firmware clock in seconds.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "firmware/app/control_task.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/exec/task.hpp"
#include "hal/can_bus.hpp"
#include "hal/stereo_camera.hpp"

namespace parallax::fw {

// The DDS sink's counters at the end of the run (plain values: the report does not link DDS).
struct DdsFacts {
  bool enabled = false;
  bool ok = false;  // participant and every endpoint created
  std::string config;
  std::string security;  // the --dds-security enclave; empty: none
  unsigned domain = 0;
  std::uint64_t records = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t goals_accepted = 0;
  std::uint64_t estops_accepted = 0;
  std::uint64_t goals_forwarded = 0;
  std::uint64_t estops_forwarded = 0;
  std::uint64_t rejected_total = 0;
  std::vector<std::pair<std::string, std::uint64_t>> rejected;  // per reason
};

struct RunFacts {
  std::string outcome;  // goal_reached | time_limit | sim_ended | clock_lost | ...
  int exit_code = 0;
  std::string message;  // one line for humans
  std::string clock_spec;
  std::string can_spec;
  std::string camera_spec;
  std::string executive;                   // cyclic | threaded
  bool band_helper = false;                // the dense bands ran on a helper thread (band-helper)
  unsigned detect_workers = 0;             // the detector's helper threads (detect-workers)
  std::string kernel_isa;                  // what the detector's optimised kernels use on this CPU
  std::string cpu_wakeup_latency = "off";  // "<N> us held", "off", or why it was refused
  std::string clock_loss;                  // hal::to_string(ClockLoss)
  // Lost clocks (not counting an orderly shutdown) and how often a restarted simulator
  // was re-attached (--clock-reattach-s).
  std::uint64_t clock_losses = 0;
  std::uint64_t clock_reattachments = 0;
  std::string detector, policy, calibration;
  bool memory = true;
  bool fused_depth = true;
  double start[3] = {0, 0, 0};
  double goal[2] = {0, 0};
  double t_start_s = 0.0;        // firmware clock at the start (supervisor times are absolute)
  double firmware_time_s = 0.0;  // firmware clock, start → end
  double wall_time_s = 0.0;
  bool heap_monitor_active = false;
  std::uint64_t heap_allocations_after_init = 0;        // process-wide (with --dds: Cyclone's too)
  std::uint64_t hot_thread_allocations_after_init = 0;  // the control and perception threads
  std::uint64_t heap_bytes_after_init = 0;
  std::string realtime;  // "off", "granted", or what was not granted
  double feedback_timeout_ms = 100.0;
  std::uint64_t telemetry_written = 0;
  std::uint64_t telemetry_dropped = 0;
  std::string telemetry_file;
  DdsFacts dds{};
  // The occupancy grid's files (write_grid_outputs), when the policy uses the grid and they
  // have a directory: the directory, the files' stems (STEM.pgm + STEM.json) and what went
  // wrong.
  std::string grid_dir;
  std::vector<std::string> grid_files;
  std::uint64_t grid_snapshots = 0;
  std::uint64_t grid_snapshots_missed = 0;
  bool grid_files_ok = true;
  // Every parameter's effective value (fw_options.hpp parameters_json): the report's
  // "parameters" object, generated from the parameter table.
  std::string parameters_json;
};

struct RunParts {
  const app::ControlTask* control = nullptr;
  const app::PerceptionTask* perception = nullptr;
  const exec::SafetySupervisor* supervisor = nullptr;
  const exec::TaskStats* control_stats = nullptr;
  const exec::TaskStats* perception_stats = nullptr;
  const exec::LatencyStats* control_exec_real = nullptr;  // control job time, real clock
  const hal::CanCounters* can = nullptr;
  const hal::StereoCamera* camera = nullptr;  // its integrity counters
  double utilisation = 0.0;
};

// The report as JSON text (parts may be null when the run never started).
std::string report_json(const RunFacts& facts, const RunParts& parts);
bool write_report(const std::string& path, const std::string& json);

}  // namespace parallax::fw
