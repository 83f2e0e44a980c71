// The threaded executive, functional behaviour only (no timing assertions: this runs on a
// shared VM): one thread per task, the hook runs in each task's own thread before its
// first release, both ways to stop, and the counters agree with each other.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "firmware/exec/executive.hpp"

namespace parallax::exec {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

// Real time (steady_clock) that can be shut down, like the simulator's clocks.
class SteadyClock final : public hal::Clock {
 public:
  [[nodiscard]] hal::TimeNs now_ns() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  bool sleep_until_ns(hal::TimeNs deadline_ns) override {
    std::unique_lock lock(mutex_);
    const auto until = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(deadline_ns));
    cv_.wait_until(lock, until, [&] { return shut_down_; });
    return !shut_down_;
  }
  void shut_down() {
    {
      std::lock_guard lock(mutex_);
      shut_down_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool shut_down_ = false;
};

class CountingTask final : public Runnable {
 public:
  explicit CountingTask(hal::TimeNs period_ns) : period_ns_(period_ns) {}
  void run(hal::TimeNs release_ns) override {
    if (jobs_ > 0 && (release_ns - last_release_ns_) % period_ns_ != 0) ++off_grid_;
    if (jobs_ > 0 && release_ns <= last_release_ns_) ++not_increasing_;
    last_release_ns_ = release_ns;
    thread_ = std::this_thread::get_id();
    ++jobs_;
    if (on_job_ != nullptr && jobs_ == trigger_at_) on_job_();
  }
  void on_job(std::uint64_t n, void (*f)()) {
    trigger_at_ = n;
    on_job_ = f;
  }
  std::uint64_t jobs_ = 0;
  std::uint64_t off_grid_ = 0;
  std::uint64_t not_increasing_ = 0;
  std::thread::id thread_{};

 private:
  hal::TimeNs period_ns_;
  hal::TimeNs last_release_ns_ = 0;
  std::uint64_t trigger_at_ = 0;
  void (*on_job_)() = nullptr;
};

class RecordingHook final : public ThreadHook {
 public:
  void on_thread_start(std::size_t task_index, const TaskSpec& spec) override {
    if (task_index < calls.size()) {
      calls[task_index].fetch_add(1);
      names[task_index] = spec.name;
      threads[task_index] = std::this_thread::get_id();
    }
  }
  std::array<std::atomic<int>, 2> calls{};
  std::array<const char*, 2> names{};
  std::array<std::thread::id, 2> threads{};
};

using Exec2 = Executive<2>;
Exec2* g_exec = nullptr;
SteadyClock* g_clock = nullptr;

TEST(ExecutiveThreaded, RunsEachTaskInItsOwnThreadUntilStopRequested) {
  SteadyClock clock;
  auto exec = std::make_unique<Exec2>();
  CountingTask fast(2 * kMs);
  CountingTask slow(5 * kMs);
  ASSERT_TRUE(exec->add(TaskSpec{"slow", 5 * kMs, 5 * kMs, 1 * kMs}, slow));
  ASSERT_TRUE(exec->add(TaskSpec{"fast", 2 * kMs, 2 * kMs, 0}, fast));
  g_exec = exec.get();
  fast.on_job(20, [] { g_exec->request_stop(); });
  RecordingHook hook;
  const RunResult r = exec->run_threaded(clock, clock.now_ns() + 5 * kMs, &hook);

  EXPECT_EQ(r.reason, StopReason::kStopRequested);
  EXPECT_EQ(fast.jobs_, 20U);  // its own thread sees the stop right after the 20th job
  EXPECT_EQ(hook.calls[0].load(), 1);
  EXPECT_EQ(hook.calls[1].load(), 1);
  EXPECT_STREQ(hook.names[0], "slow");
  EXPECT_STREQ(hook.names[1], "fast");
  EXPECT_NE(hook.threads[0], hook.threads[1]);
  EXPECT_NE(hook.threads[1], std::this_thread::get_id());
  EXPECT_EQ(fast.thread_, hook.threads[1]);
  if (slow.jobs_ > 0) {
    EXPECT_EQ(slow.thread_, hook.threads[0]);
  }
  EXPECT_EQ(fast.off_grid_ + slow.off_grid_, 0U);
  EXPECT_EQ(fast.not_increasing_ + slow.not_increasing_, 0U);
  EXPECT_EQ(exec->stats(1).releases, fast.jobs_);
  EXPECT_EQ(exec->stats(0).releases, slow.jobs_);
  EXPECT_EQ(exec->stats(1).exec.count(), fast.jobs_);
  EXPECT_GE(r.wakeups, fast.jobs_ + slow.jobs_);
}

TEST(ExecutiveThreaded, ClockShutdownStopsEveryThread) {
  SteadyClock clock;
  auto exec = std::make_unique<Exec2>();
  CountingTask fast(1 * kMs);
  CountingTask slow(50 * kMs);
  ASSERT_TRUE(exec->add(TaskSpec{"fast", 1 * kMs, 1 * kMs, 0}, fast));
  ASSERT_TRUE(exec->add(TaskSpec{"slow", 50 * kMs, 50 * kMs, 0}, slow));
  g_clock = &clock;
  fast.on_job(10, [] { g_clock->shut_down(); });  // slow is asleep: it must wake and leave
  const RunResult r = exec->run_threaded(clock, clock.now_ns(), nullptr);
  EXPECT_EQ(r.reason, StopReason::kClockStopped);
  EXPECT_EQ(fast.jobs_, 10U);
  EXPECT_EQ(exec->stats(1).releases, slow.jobs_);  // it left, whether it ran or not
}

TEST(ExecutiveThreaded, RefusesToRunWithoutTasks) {
  SteadyClock clock;
  Executive<1> exec;
  EXPECT_EQ(exec.run_threaded(clock, 0, nullptr).reason, StopReason::kNotRunnable);
}

}  // namespace
}  // namespace parallax::exec
