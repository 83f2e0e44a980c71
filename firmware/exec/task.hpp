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
  // Threaded runs only; the cyclic executive ignores both, so lockstep runs stay exactly
  // periodic and deterministic.
  //  wake_event: the task also runs as soon as this event is signalled, an extra job
  //    between its periodic releases (which stay on the grid): the control task acting on
  //    a new decision at once.
  //  input_driven: released by its input, not by the clock: the thread waits in
  //    Runnable::wait_input and runs a job when an input is there, released at that
  //    instant; a period after the last job without input (or with an input source that
  //    fails at once) still runs one job, which then finds none and says so. At least one job
  //    per period, and at least half a period between two job starts (the minimum
  //    inter-arrival time). The perception task on a camera frame.
  const hal::Event* wake_event = nullptr;
  bool input_driven = false;
};

// One job per release. release_ns is the nominal release instant (not the actual start),
// so a task can compute its own lateness and use it as its logical time.
class Runnable {
 public:
  virtual ~Runnable() = default;
  virtual void run(hal::TimeNs release_ns) = 0;
  // Input-driven tasks (TaskSpec::input_driven): waits at most timeout_ns for the next
  // input and keeps it for the following run(); true when there is one. Bounded.
  virtual bool wait_input(hal::TimeNs timeout_ns) {
    (void)timeout_ns;
    return false;
  }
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
  std::uint64_t event_releases = 0;    // jobs released by wake_event or input, not the clock
  std::uint32_t consecutive_misses = 0;  // deadline misses in a row; 0 after an on-time job
  std::uint32_t max_consecutive_misses = 0;
};

}  // namespace parallax::exec
