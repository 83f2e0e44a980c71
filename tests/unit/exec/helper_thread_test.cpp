// exec::HelperThread, the perception task's second core: a posted job runs on the helper's
// own thread and everything it wrote is visible after wait(); a second post before wait()
// is refused and counted; stop() is idempotent and a restarted helper does not rerun an old
// job; post/wait allocate nothing. Run under TSan too (tests/SANITIZERS.md).
#include "firmware/exec/helper_thread.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <thread>

#include "firmware/core/heap_monitor.hpp"

namespace parallax::exec {
namespace {

// Fills a buffer and notes the thread it ran on: the caller checks both after wait().
class FillJob final : public HelperJob {
 public:
  void run_on_helper() override {
    ran_on = std::this_thread::get_id();
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] = value + static_cast<int>(i);
    ++runs;
  }
  int value = 0;
  std::array<int, 256> values{};
  std::thread::id ran_on;
  int runs = 0;
};

TEST(HelperThread, PostedJobRunsOnTheHelperAndItsWritesAreVisibleAfterWait) {
  HelperThread h;
  std::atomic<int> hook_runs{0};
  std::thread::id hook_thread;
  struct Ctx {
    std::atomic<int>* runs;
    std::thread::id* thread;
  } ctx{&hook_runs, &hook_thread};
  ASSERT_TRUE(h.start(
      [](void* c) {
        auto* x = static_cast<Ctx*>(c);
        *x->thread = std::this_thread::get_id();
        x->runs->fetch_add(1);
      },
      &ctx));
  EXPECT_TRUE(h.running());
  EXPECT_FALSE(h.start());  // already started

  FillJob job;
  for (int k = 1; k <= 200; ++k) {
    job.value = 1000 * k;
    ASSERT_TRUE(h.post(job));
    h.wait();
    ASSERT_EQ(job.runs, k);
    ASSERT_EQ(job.values[0], 1000 * k);
    ASSERT_EQ(job.values[255], 1000 * k + 255);
  }
  EXPECT_NE(job.ran_on, std::this_thread::get_id());
  EXPECT_EQ(job.ran_on, hook_thread);  // the start hook ran on the helper, once
  EXPECT_EQ(hook_runs.load(), 1);
  EXPECT_EQ(h.jobs_done(), 200U);
  EXPECT_EQ(h.refused_posts(), 0U);
}

// A job that holds the helper until released, to make "still in flight" certain.
class GateJob final : public HelperJob {
 public:
  void run_on_helper() override {
    while (!open.load(std::memory_order_acquire))
      std::this_thread::yield();
    ++runs;
  }
  std::atomic<bool> open{false};
  int runs = 0;
};

TEST(HelperThread, SecondPostWhileAJobIsInFlightIsRefusedAndCounted) {
  HelperThread h;
  ASSERT_TRUE(h.start());
  GateJob gate;
  FillJob other;
  ASSERT_TRUE(h.post(gate));
  EXPECT_FALSE(h.post(other));
  EXPECT_EQ(h.refused_posts(), 1U);
  gate.open.store(true, std::memory_order_release);
  h.wait();
  EXPECT_EQ(gate.runs, 1);
  EXPECT_EQ(other.runs, 0);  // the refused job never ran
  EXPECT_TRUE(h.post(other));
  h.wait();
  EXPECT_EQ(other.runs, 1);
}

TEST(HelperThread, NotRunningRefusesPostsAndWaitReturns) {
  HelperThread h;
  FillJob job;
  EXPECT_FALSE(h.post(job));
  EXPECT_EQ(h.refused_posts(), 1U);
  h.wait();  // nothing in flight: returns at once
  h.stop();  // never started: nothing to do
  EXPECT_EQ(job.runs, 0);
}

TEST(HelperThread, StopIsIdempotentAndARestartDoesNotRerunAnOldJob) {
  HelperThread h;
  FillJob job;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.post(job));
  h.stop();  // waits for the job in flight, then joins
  EXPECT_EQ(job.runs, 1);
  EXPECT_FALSE(h.running());
  h.stop();
  EXPECT_FALSE(h.post(job));

  ASSERT_TRUE(h.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // time to rerun, if it would
  EXPECT_EQ(job.runs, 1);
  ASSERT_TRUE(h.post(job));
  h.wait();
  EXPECT_EQ(job.runs, 2);
}

TEST(HelperThread, PostAndWaitAllocateNothing) {
  ASSERT_TRUE(core::heap_monitor_active());
  HelperThread h;
  ASSERT_TRUE(h.start());
  FillJob job;
  ASSERT_TRUE(h.post(job));  // the first round trip, before the region
  h.wait();
  const core::HeapRegion region;
  for (int k = 0; k < 1000; ++k) {
    job.value = k;
    ASSERT_TRUE(h.post(job));
    h.wait();
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(job.runs, 1001);
}

}  // namespace
}  // namespace parallax::exec
