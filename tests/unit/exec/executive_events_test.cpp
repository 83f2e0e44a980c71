// The threaded executive's releases that do not come from the clock (TaskSpec::wake_event,
// TaskSpec::input_driven) and the POSIX clock's event sleep they use. Functional only, on
// real time: every bound below is an upper bound on a count (a spinning thread breaks it),
// or a wait with seconds of slack; nothing depends on how fast this machine is.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "firmware/exec/executive.hpp"
#include "hal/linux/posix_clock.hpp"

namespace parallax::exec {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;
using hal::linux_backend::PosixClock;

template <class F>
bool eventually(F&& done, hal::TimeNs timeout_ns = 5 * hal::kNsPerS) {
  PosixClock c;
  const hal::TimeNs end = c.now_ns() + timeout_ns;
  while (!done()) {
    if (c.now_ns() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

class CountingJob final : public Runnable {
 public:
  void run(hal::TimeNs /*release_ns*/) override { jobs.fetch_add(1); }
  std::atomic<std::uint64_t> jobs{0};
};

TEST(PosixClockEvent, ASignalEndsTheSleepBeforeTheDeadline) {
  PosixClock clock;
  hal::Event ev;
  const std::uint32_t seen = ev.sequence();
  const hal::TimeNs deadline = clock.now_ns() + 60 * hal::kNsPerS;
  std::atomic<bool> returned{false};
  std::thread sleeper([&] {
    EXPECT_TRUE(clock.sleep_until_ns_or_event(deadline, ev, seen));
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ev.signal();
  EXPECT_TRUE(eventually([&] { return returned.load(); }));
  sleeper.join();
  EXPECT_LT(clock.now_ns(), deadline);
}

TEST(PosixClockEvent, WithoutASignalItSleepsToTheDeadline) {
  PosixClock clock;
  hal::Event ev;
  const hal::TimeNs deadline = clock.now_ns() + 20 * kMs;
  EXPECT_TRUE(clock.sleep_until_ns_or_event(deadline, ev, ev.sequence()));
  EXPECT_GE(clock.now_ns(), deadline);
  // A signal before the sleep (sequence moved past `seen`) returns at once.
  const std::uint32_t seen = ev.sequence();
  ev.signal();
  const hal::TimeNs far = clock.now_ns() + 60 * hal::kNsPerS;
  EXPECT_TRUE(clock.sleep_until_ns_or_event(far, ev, seen));
  EXPECT_LT(clock.now_ns(), far);
}

TEST(ExecutiveEvents, AWakeEventRunsTheTaskBeforeItsNextRelease) {
  PosixClock clock;
  hal::Event ev;
  CountingJob task;
  auto exec = std::make_unique<Executive<1>>();
  TaskSpec spec{"control", 60 * hal::kNsPerS, 60 * hal::kNsPerS, 0};  // no second release
  spec.wake_event = &ev;
  ASSERT_TRUE(exec->add(spec, task));
  std::thread runner([&] { exec->run_threaded(clock, clock.now_ns(), nullptr); });
  ASSERT_TRUE(eventually([&] { return task.jobs.load() == 1; }));  // the release at start
  for (std::uint64_t n = 2; n <= 4; ++n) {
    ev.signal();
    ASSERT_TRUE(eventually([&] { return task.jobs.load() == n; })) << "signal " << n - 1;
  }
  exec->request_stop();
  ev.signal();  // the stop is seen at the next wake-up
  runner.join();
  EXPECT_EQ(exec->stats(0).event_releases, 3U);
  EXPECT_EQ(exec->stats(0).releases, 4U);
  EXPECT_EQ(exec->stats(0).deadline_misses, 0U);
}

// wait_input as a scripted input source.
class InputTask final : public Runnable {
 public:
  enum class Source { kQueue, kAlwaysThere, kFailsAtOnce };
  explicit InputTask(Source s) : source_(s) {}
  bool wait_input(hal::TimeNs timeout_ns) override {
    ++waits;
    if (source_ == Source::kAlwaysThere) return true;  // never consumed: would spin
    if (source_ == Source::kFailsAtOnce) return false;
    PosixClock c;
    const hal::TimeNs end = c.now_ns() + timeout_ns;
    while (c.now_ns() < end) {
      if (pending.load() > 0) return true;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
  }
  void run(hal::TimeNs /*release_ns*/) override {
    ++jobs;
    if (pending.load() > 0) {
      pending.fetch_sub(1);
      consumed.fetch_add(1);
    }
  }
  std::atomic<int> pending{0};
  std::atomic<std::uint64_t> consumed{0};
  std::atomic<std::uint64_t> jobs{0};
  std::atomic<std::uint64_t> waits{0};

 private:
  Source source_;
};

TEST(ExecutiveEvents, AnInputDrivenTaskRunsOnEachInput) {
  PosixClock clock;
  InputTask task(InputTask::Source::kQueue);
  auto exec = std::make_unique<Executive<1>>();
  TaskSpec spec{"perception", 200 * kMs, 200 * kMs, 0};
  spec.input_driven = true;
  ASSERT_TRUE(exec->add(spec, task));
  std::thread runner([&] { exec->run_threaded(clock, clock.now_ns(), nullptr); });
  for (std::uint64_t n = 1; n <= 3; ++n) {
    task.pending = 1;
    ASSERT_TRUE(eventually([&] { return task.consumed.load() == n; })) << "input " << n;
  }
  exec->request_stop();
  runner.join();
  EXPECT_EQ(task.consumed.load(), 3U);
  EXPECT_GE(exec->stats(0).event_releases, 3U);
  EXPECT_EQ(exec->stats(0).releases, exec->stats(0).event_releases);
}

// Runs one input-driven task of `period_ns` on `source` for half a second; returns its jobs
// and, in *elapsed_s, how long it ran.
std::uint64_t jobs_in_half_a_second(InputTask& task, hal::TimeNs period_ns, double* elapsed_s) {
  PosixClock clock;
  auto exec = std::make_unique<Executive<1>>();
  TaskSpec spec{"perception", period_ns, period_ns, 0};
  spec.input_driven = true;
  EXPECT_TRUE(exec->add(spec, task));
  const hal::TimeNs t0 = clock.now_ns();
  std::thread runner([&] { exec->run_threaded(clock, t0, nullptr); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  exec->request_stop();
  runner.join();
  *elapsed_s = static_cast<double>(clock.now_ns() - t0) * 1e-9;
  return task.jobs.load();
}

// Upper bounds: one job per half period (input that is never consumed) or per period (an
// input source that fails at once), plus the first job and the one in flight at the stop.
TEST(ExecutiveEvents, InputThatIsNeverConsumedCannotMakeTheThreadSpin) {
  InputTask task(InputTask::Source::kAlwaysThere);
  double elapsed_s = 0.0;
  const auto jobs = jobs_in_half_a_second(task, 100 * kMs, &elapsed_s);
  EXPECT_GE(jobs, 1U);
  EXPECT_LE(static_cast<double>(jobs), elapsed_s / 0.050 + 2.0);
}

TEST(ExecutiveEvents, AnInputSourceThatFailsAtOnceGivesOneJobPerPeriod) {
  InputTask task(InputTask::Source::kFailsAtOnce);
  double elapsed_s = 0.0;
  const auto jobs = jobs_in_half_a_second(task, 50 * kMs, &elapsed_s);
  EXPECT_GE(jobs, 1U);
  EXPECT_LE(static_cast<double>(jobs), elapsed_s / 0.050 + 2.0);
  EXPECT_LE(task.waits.load(), jobs + 1);
}

TEST(ExecutiveEvents, TheCyclicExecutiveIgnoresEventsAndInputs) {
  // Lockstep stays on the grid: the same spec run cyclically never calls wait_input.
  PosixClock clock;
  InputTask task(InputTask::Source::kAlwaysThere);
  hal::Event ev;
  auto exec = std::make_unique<Executive<1>>();
  TaskSpec spec{"perception", 10 * kMs, 10 * kMs, 0};
  spec.input_driven = true;
  spec.wake_event = &ev;
  ASSERT_TRUE(exec->add(spec, task));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    exec->request_stop();
  });
  exec->run_cyclic(clock, clock.now_ns());
  stopper.join();
  EXPECT_EQ(task.waits.load(), 0U);
  EXPECT_EQ(exec->stats(0).event_releases, 0U);
  EXPECT_GE(task.jobs.load(), 1U);
}

}  // namespace
}  // namespace parallax::exec
