// The firmware executive: runs a fixed set of periodic tasks (capacity N in the type) with
// rate-monotonic priorities, paced only by hal::Clock, and accounts every job's timing
// (deadline_monitor.hpp).
//
// Two ways to run the same task set:
//  - run_cyclic(): one thread, non-preemptive fixed priority. Deterministic: with the
//    lockstep clock (one sleeper) a run does not depend on host speed. After each wake-up
//    it runs every due task, always the highest-priority due one next, then sleeps until
//    the earliest next release.
//  - run_threaded(): one std::thread per task, created here before any task runs and
//    joined before returning; each sleeps until its own absolute release instants, and
//    the OS scheduler (SCHED_FIFO set through ThreadHook) provides preemption. Here a
//    task may also be released by an event (TaskSpec::wake_event) or by its input
//    (TaskSpec::input_driven), which the cyclic executive ignores.
// In both, a release that passes while the task is still busy is skipped and counted,
// never queued (deadline_monitor.hpp).
//
// Priorities: shorter period = higher priority (rate-monotonic); equal periods keep the
// order of add(). No heap: everything is in the object (about 21 KB per task for the
// three LatencyStats, so make the Executive static or a member, not a stack local on a
// small stack). run_threaded allocates only inside std::thread creation, before the loop.
// An Executive runs once; add() is refused after a run started.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>

#include "firmware/exec/deadline_monitor.hpp"
#include "firmware/exec/task.hpp"
#include "hal/clock.hpp"

namespace parallax::exec {

enum class StopReason : std::uint8_t {
  kStopRequested,  // request_stop() was called
  kClockStopped,   // clock.sleep_until_ns() returned false (the clock was shut down)
  kNotRunnable,    // no tasks, or the executive already ran
};
const char* to_string(StopReason r);

struct RunResult {
  StopReason reason = StopReason::kNotRunnable;
  std::uint64_t wakeups = 0;  // sleep_until_ns() calls that returned true (all threads)
};

// Called once in each task thread of run_threaded(), before its first release, e.g. to set
// SCHED_FIFO priority and CPU affinity through the HAL. task_index is the add() order.
class ThreadHook {
 public:
  virtual ~ThreadHook() = default;
  virtual void on_thread_start(std::size_t task_index, const TaskSpec& spec) = 0;
};

// n * (2^(1/n) - 1): rate-monotonic scheduling of n independent tasks with deadline =
// period is guaranteed when utilisation <= this bound (Liu & Layland 1973). 0 for n = 0.
double liu_layland_bound_for(std::size_t n);

template <std::size_t N>
class Executive {
  static_assert(N > 0, "an executive needs room for at least one task");

 public:
  Executive() = default;
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  // Init only. False (and last_error() says why) when the executive is full, already ran,
  // or the spec is invalid (see TaskSpec).
  bool add(const TaskSpec& spec, Runnable& task) {
    if (started_) return fail("add() after the executive started");
    if (size_ >= N) return fail("executive full (capacity N)");
    if (const char* why = validate(spec); why != nullptr) return fail(why);
    Slot& s = slots_[size_];
    s.spec = spec;
    s.task = &task;
    // Insert into the priority order: after every task with period <= this one's.
    std::size_t pos = size_;
    while (pos > 0 && slots_[order_[pos - 1]].spec.period_ns > spec.period_ns) {
      order_[pos] = order_[pos - 1];
      --pos;
    }
    order_[pos] = size_;
    ++size_;
    return true;
  }

  RunResult run_cyclic(hal::Clock& clock, hal::TimeNs start_ns) {
    if (!begin(start_ns)) return RunResult{};
    return cyclic_loop(clock);
  }

  // Goes on with a cyclic run that ended with kClockStopped, after the clock came back
  // (Board::reattach_clock): the tasks keep their state, statistics and release times (the
  // clock's time went on monotonically). Refused (wakeups 0, last_error) before a run.
  RunResult continue_cyclic(hal::Clock& clock) {
    if (!started_) {
      error_ = "continue_cyclic() before run_cyclic()";
      return RunResult{};
    }
    return cyclic_loop(clock);
  }

  RunResult run_threaded(hal::Clock& clock, hal::TimeNs start_ns, ThreadHook* hook) {
    RunResult result;
    if (!begin(start_ns)) return result;
    std::atomic<std::uint64_t> wakeups{0};
    std::array<std::thread, N> threads;
    for (std::size_t i = 0; i < size_; ++i) {
      threads[i] =
          std::thread([this, i, &clock, hook, &wakeups] { thread_loop(i, clock, hook, wakeups); });
    }
    for (std::size_t i = 0; i < size_; ++i)
      threads[i].join();
    result.wakeups = wakeups.load();
    return finish(result,
                  clock_stopped_.load() ? StopReason::kClockStopped : StopReason::kStopRequested);
  }

  // Async-signal-safe (one lock-free atomic store). Tasks notice it at their next release.
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const { return stop_.load(std::memory_order_relaxed); }

  [[nodiscard]] std::size_t size() const { return size_; }
  static constexpr std::size_t capacity() { return N; }
  // i is the add() order.
  [[nodiscard]] const TaskStats& stats(std::size_t i) const { return slots_[i].stats; }
  [[nodiscard]] const TaskSpec& spec(std::size_t i) const { return slots_[i].spec; }
  // 0 = highest priority.
  [[nodiscard]] std::size_t priority_rank(std::size_t i) const {
    for (std::size_t k = 0; k < size_; ++k) {
      if (order_[k] == i) return k;
    }
    return size_;
  }
  [[nodiscard]] const char* last_error() const { return error_; }

  // Thread-safe copies of task i's counters, readable from any thread while running (e.g.
  // the control task feeding the safety supervisor).
  [[nodiscard]] std::uint32_t live_consecutive_misses(std::size_t i) const {
    return slots_[i].live_consecutive_misses.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t live_deadline_misses(std::size_t i) const {
    return slots_[i].live_deadline_misses.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t live_releases(std::size_t i) const {
    return slots_[i].live_releases.load(std::memory_order_relaxed);
  }

  // Sum over tasks of worst measured execution time / period (after a run).
  [[nodiscard]] double utilisation() const {
    double u = 0.0;
    for (std::size_t i = 0; i < size_; ++i) {
      u += static_cast<double>(slots_[i].stats.exec.max_ns()) /
           static_cast<double>(slots_[i].spec.period_ns);
    }
    return u;
  }
  static double liu_layland_bound(std::size_t n) { return liu_layland_bound_for(n); }

 private:
  static constexpr std::size_t kMaxJobsPerWakeup = 4 * N;

  struct Slot {
    TaskSpec spec;
    Runnable* task = nullptr;
    TaskStats stats;
    hal::TimeNs next_release_ns = 0;
    std::uint32_t event_seen = 0;  // wake_event's sequence when the last job started
    bool had_input = false;        // input-driven: the last job was released by its input
    hal::TimeNs last_start_ns = 0;
    std::atomic<std::uint32_t> live_consecutive_misses{0};
    std::atomic<std::uint64_t> live_deadline_misses{0};
    std::atomic<std::uint64_t> live_releases{0};
  };

  bool fail(const char* why) {
    error_ = why;
    return false;
  }

  RunResult cyclic_loop(hal::Clock& clock) {
    RunResult result;
    for (;;) {
      if (stop_requested()) return finish(result, StopReason::kStopRequested);
      if (!clock.sleep_until_ns(earliest_release())) {
        return finish(result, StopReason::kClockStopped);
      }
      ++result.wakeups;
      // Highest-priority due task first, re-evaluated after every job. Bounded: at most
      // kMaxJobsPerWakeup jobs, then back to sleep_until_ns (which returns at once if
      // something is still due) so a stop request or clock shutdown is seen.
      for (std::size_t j = 0; j < kMaxJobsPerWakeup && !stop_requested(); ++j) {
        const hal::TimeNs now_ns = clock.now_ns();
        Slot* due = nullptr;
        for (std::size_t k = 0; k < size_; ++k) {
          Slot& s = slots_[order_[k]];
          if (s.next_release_ns <= now_ns) {
            due = &s;
            break;
          }
        }
        if (due == nullptr) break;
        run_job(*due, clock, now_ns);
      }
    }
  }

  bool begin(hal::TimeNs start_ns) {
    if (started_ || size_ == 0) {
      error_ = started_ ? "the executive already ran" : "no tasks";
      return false;
    }
    started_ = true;
    for (std::size_t i = 0; i < size_; ++i) {
      slots_[i].next_release_ns = start_ns + slots_[i].spec.offset_ns;
    }
    return true;
  }

  static RunResult finish(RunResult r, StopReason reason) {
    r.reason = reason;
    return r;
  }

  [[nodiscard]] hal::TimeNs earliest_release() const {
    hal::TimeNs t = slots_[0].next_release_ns;
    for (std::size_t i = 1; i < size_; ++i) {
      if (slots_[i].next_release_ns < t) t = slots_[i].next_release_ns;
    }
    return t;
  }

  // One job of s, which is due (next_release_ns <= now_ns).
  void run_job(Slot& s, hal::Clock& clock, hal::TimeNs now_ns) {
    const hal::TimeNs period = s.spec.period_ns;
    const hal::TimeNs release =
        catch_up_release(s.next_release_ns, now_ns, period, s.stats.skipped_releases);
    note_event_seen(s);
    s.task->run(release);
    const hal::TimeNs end_ns = clock.now_ns();
    account_job(s.spec, s.stats, release, now_ns, end_ns);
    s.next_release_ns = next_release_after(release, end_ns, period, s.stats.skipped_releases);
    s.live_consecutive_misses.store(s.stats.consecutive_misses, std::memory_order_relaxed);
    s.live_deadline_misses.store(s.stats.deadline_misses, std::memory_order_relaxed);
    s.live_releases.store(s.stats.releases, std::memory_order_relaxed);
  }

  void thread_loop(std::size_t i, hal::Clock& clock, ThreadHook* hook,
                   std::atomic<std::uint64_t>& wakeups) {
    Slot& s = slots_[i];
    if (hook != nullptr) hook->on_thread_start(i, s.spec);
    note_event_seen(s);
    while (!stop_requested()) {
      if (s.spec.input_driven) {
        if (!wait_for_input(s, clock)) {
          clock_stopped_.store(true);
          request_stop();
          break;
        }
        wakeups.fetch_add(1, std::memory_order_relaxed);
        if (stop_requested()) break;
        const hal::TimeNs start_ns = clock.now_ns();
        run_event_job(s, clock, start_ns);
        s.last_start_ns = start_ns;
        s.next_release_ns = start_ns + s.spec.period_ns;
        continue;
      }
      const bool awake =
          s.spec.wake_event != nullptr
              ? clock.sleep_until_ns_or_event(s.next_release_ns, *s.spec.wake_event, s.event_seen)
              : clock.sleep_until_ns(s.next_release_ns);
      if (!awake) {
        clock_stopped_.store(true);
        request_stop();  // the other threads stop at their next release
        break;
      }
      wakeups.fetch_add(1, std::memory_order_relaxed);
      if (stop_requested()) break;
      const hal::TimeNs now_ns = clock.now_ns();
      if (now_ns < s.next_release_ns) {
        run_event_job(s, clock, now_ns);  // woken by the event before the grid release
      } else {
        run_job(s, clock, now_ns);
      }
    }
  }

  // An input-driven task's wait (TaskSpec::input_driven). next_release_ns is one period
  // after the last job's start: input before it releases a job at once; none by then (or
  // an input source that fails at once, e.g. a camera that is gone) releases one job at
  // that instant. After a job that had input, the next starts half a period later at the
  // earliest (the minimum inter-arrival time), so an input that is reported again at once
  // (not consumed) cannot make the thread spin. False: the clock stopped.
  bool wait_for_input(Slot& s, hal::Clock& clock) {
    if (s.had_input && !clock.sleep_until_ns(s.last_start_ns + s.spec.period_ns / 2)) return false;
    const hal::TimeNs wait_ns = s.next_release_ns - clock.now_ns();
    s.had_input = wait_ns > 0 && s.task->wait_input(wait_ns);
    return s.had_input || clock.sleep_until_ns(s.next_release_ns);
  }

  // Read before the job looks at its input, so a signal during the job wakes the next
  // sleep at once (at worst one extra job that finds nothing new).
  static void note_event_seen(Slot& s) {
    if (s.spec.wake_event != nullptr) s.event_seen = s.spec.wake_event->sequence();
  }

  // A job released by an event or an input at release_ns (= its start), off the grid; the
  // periodic releases (next_release_ns) are not moved.
  void run_event_job(Slot& s, hal::Clock& clock, hal::TimeNs release_ns) {
    note_event_seen(s);
    s.task->run(release_ns);
    const hal::TimeNs end_ns = clock.now_ns();
    account_job(s.spec, s.stats, release_ns, release_ns, end_ns);
    ++s.stats.event_releases;
    s.live_consecutive_misses.store(s.stats.consecutive_misses, std::memory_order_relaxed);
    s.live_deadline_misses.store(s.stats.deadline_misses, std::memory_order_relaxed);
    s.live_releases.store(s.stats.releases, std::memory_order_relaxed);
  }

  std::array<Slot, N> slots_{};
  std::array<std::size_t, N> order_{};  // slot indices, highest priority first
  std::size_t size_ = 0;
  bool started_ = false;
  static_assert(std::atomic<bool>::is_always_lock_free, "request_stop() must be signal-safe");
  std::atomic<bool> stop_{false};
  std::atomic<bool> clock_stopped_{false};
  const char* error_ = nullptr;
};

}  // namespace parallax::exec
