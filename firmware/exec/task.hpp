// What the executive schedules: a periodic task's timing (TaskSpec), the work it does
// (Runnable) and what the executive measured about it (TaskStats).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/exec/latency_stats.hpp"
#include "hal/clock.hpp"

namespace parallax::exec {

// Release instants are start_ns + offset_ns + k * period_ns (k = 0, 1, ...). A job
// released at r must finish by r + deadline_ns. Checked by Executive::add():
// name != nullptr, period_ns > 0, 0 < deadline_ns <= period_ns, 0 <= offset_ns < period_ns.
struct TaskSpec {
  const char* name = nullptr;
  hal::TimeNs period_ns = 0;
  hal::TimeNs deadline_ns = 0;
  hal::TimeNs offset_ns = 0;
};

// One job per release. release_ns is the nominal release instant (not the actual start),
// so a task can compute its own lateness and use it as its logical time.
class Runnable {
 public:
  virtual ~Runnable() = default;
  virtual void run(hal::TimeNs release_ns) = 0;
};

// Filled by the executive for each task. Written only by the thread that runs the task;
// read it from that thread (e.g. inside run()) or after run_cyclic/run_threaded returned.
// Executive::live_*() give thread-safe copies of the counters while running.
struct TaskStats {
  LatencyStats exec;                   // end - start of run()
  LatencyStats response;               // end - release (what the deadline is checked against)
  LatencyStats release_jitter;         // start - release (blocking by other tasks, wake-up latency)
  std::uint64_t releases = 0;          // jobs run (one per release that was not skipped)
  std::uint64_t deadline_misses = 0;   // jobs that finished after release + deadline
  std::uint64_t skipped_releases = 0;  // release instants dropped because the task was
                                       // still busy (or already a full period late)
  std::uint32_t consecutive_misses = 0;  // deadline misses in a row; 0 after an on-time job
  std::uint32_t max_consecutive_misses = 0;
};

}  // namespace parallax::exec
