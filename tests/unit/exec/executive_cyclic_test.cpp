// The cyclic (single-thread) executive against a manual clock: exact release instants,
// rate-monotonic order at a shared instant, non-preemptive blocking, deadline misses when
// a job "takes" too long (the clock moves inside run()), dropped releases that are never
// queued, and both ways a run ends.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "firmware/exec/executive.hpp"
#include "tests/unit/exec/manual_clock.hpp"
#include "tests/unit/exec/scripted_task.hpp"

namespace parallax::exec {
namespace {

using testing::JobLog;
using testing::JobRecord;
using testing::ManualClock;
using testing::ScriptedTask;
using testing::TestExecutive;

constexpr hal::TimeNs kMs = hal::kNsPerMs;
constexpr hal::TimeNs kStart = 1'000 * kMs;  // not zero, so a missing start offset shows

const TaskSpec kControl{"control", 10 * kMs, 10 * kMs, 0};
const TaskSpec kPerception{"perception", 100 * kMs, 100 * kMs, 0};
const TaskSpec kPerceptionAt5{"perception", 100 * kMs, 100 * kMs, 5 * kMs};

// About 83 KB of statistics: on the heap, not the test's stack.
std::unique_ptr<TestExecutive> make_exec() {
  return std::make_unique<TestExecutive>();
}

// Releases (relative to kStart) of one task's jobs, in order.
std::size_t releases_of(const JobLog& log, int task, hal::TimeNs* out, std::size_t max) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < log.size && n < max; ++i) {
    if (log.jobs[i].task == task) out[n++] = log.jobs[i].release_ns - kStart;
  }
  return n;
}

TEST(ExecutiveCyclic, ReleasesOnTheGridFromStartPlusOffset) {
  ManualClock clock(kStart - 3 * kMs);
  JobLog log;
  ScriptedTask control(0, clock, log, 1 * kMs);
  ScriptedTask perception(1, clock, log, 2 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, control));
  ASSERT_TRUE(exec->add(kPerceptionAt5, perception));
  clock.shut_down_after(200);
  const RunResult r = exec->run_cyclic(clock, kStart);
  EXPECT_EQ(r.reason, StopReason::kClockStopped);
  EXPECT_EQ(r.wakeups, 200U);

  // It sleeps to the earliest next release each time: 0, 5, 10, 20, ..., 100, 105, 110.
  EXPECT_EQ(clock.deadline(0), kStart);
  EXPECT_EQ(clock.deadline(1), kStart + 5 * kMs);
  EXPECT_EQ(clock.deadline(2), kStart + 10 * kMs);
  EXPECT_EQ(clock.deadline(3), kStart + 20 * kMs);
  EXPECT_EQ(clock.deadline(11), kStart + 100 * kMs);
  EXPECT_EQ(clock.deadline(12), kStart + 105 * kMs);

  std::uint64_t c = 0;
  std::uint64_t p = 0;
  for (std::size_t i = 0; i < log.size; ++i) {
    const JobRecord& j = log.jobs[i];
    const std::uint64_t k = j.task == 0 ? c++ : p++;
    const TaskSpec& spec = j.task == 0 ? kControl : kPerceptionAt5;
    EXPECT_EQ(j.release_ns, kStart + spec.offset_ns + static_cast<hal::TimeNs>(k) * spec.period_ns)
        << "job " << i;
    EXPECT_EQ(j.start_ns, j.release_ns) << "job " << i;  // the two never overlap here
  }
  // 11 wake-ups per 100 ms (10 control, 1 perception): 18 cycles, then 1800 and 1805 ms.
  EXPECT_EQ(c, 181U);
  EXPECT_EQ(p, 19U);
  EXPECT_EQ(exec->stats(0).releases, c);
  EXPECT_EQ(exec->stats(1).releases, p);
  EXPECT_EQ(exec->stats(0).skipped_releases + exec->stats(1).skipped_releases, 0U);
  EXPECT_EQ(exec->stats(0).deadline_misses + exec->stats(1).deadline_misses, 0U);
  EXPECT_EQ(exec->stats(0).exec.max_ns(), 1 * kMs);
  EXPECT_EQ(exec->stats(1).response.max_ns(), 2 * kMs);
}

TEST(ExecutiveCyclic, ShorterPeriodRunsFirstAtASharedInstant) {
  ManualClock clock(kStart);
  JobLog log;
  ScriptedTask perception(1, clock, log, 3 * kMs);
  ScriptedTask control(0, clock, log, 1 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kPerception, perception));  // added first, lower priority
  ASSERT_TRUE(exec->add(kControl, control));
  EXPECT_EQ(exec->priority_rank(1), 0U);
  EXPECT_EQ(exec->priority_rank(0), 1U);
  clock.shut_down_after(25);
  exec->run_cyclic(clock, kStart);

  ASSERT_GE(log.size, 13U);
  // t = 0: both due; control first, perception after it (1 ms later).
  EXPECT_EQ(log.jobs[0].task, 0);
  EXPECT_EQ(log.jobs[1].task, 1);
  EXPECT_EQ(log.jobs[1].release_ns, kStart);
  EXPECT_EQ(log.jobs[1].start_ns, kStart + 1 * kMs);
  // t = 100 ms: the same again.
  EXPECT_EQ(log.jobs[11].task, 0);
  EXPECT_EQ(log.jobs[11].release_ns, kStart + 100 * kMs);
  EXPECT_EQ(log.jobs[12].task, 1);
  // stats() is indexed in add() order: 0 = perception, 1 = control.
  EXPECT_EQ(exec->stats(1).release_jitter.max_ns(), 0);
  EXPECT_EQ(exec->stats(0).release_jitter.max_ns(), 1 * kMs);
}

TEST(ExecutiveCyclic, EqualPeriodsKeepAddOrder) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask a(0, clock, log);
  ScriptedTask b(1, clock, log);
  ScriptedTask c(2, clock, log);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(TaskSpec{"a", 20 * kMs, 20 * kMs, 0}, a));
  ASSERT_TRUE(exec->add(TaskSpec{"b", 20 * kMs, 20 * kMs, 0}, b));
  ASSERT_TRUE(exec->add(TaskSpec{"c", 10 * kMs, 10 * kMs, 0}, c));
  clock.shut_down_after(1);
  exec->run_cyclic(clock, 0);
  ASSERT_EQ(log.size, 3U);
  EXPECT_EQ(log.jobs[0].task, 2);
  EXPECT_EQ(log.jobs[1].task, 0);
  EXPECT_EQ(log.jobs[2].task, 1);
}

TEST(ExecutiveCyclic, BlockedPastAFullPeriodServesTheNewestRelease) {
  // Perception (20 ms at +5) is not preempted: control's release at +10 passes while it
  // runs, and by +25 the release at +20 is due too. Control runs once, for +20.
  ManualClock clock(kStart);
  JobLog log;
  ScriptedTask control(0, clock, log, 1 * kMs);
  ScriptedTask perception(1, clock, log, 20 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, control));
  ASSERT_TRUE(exec->add(kPerceptionAt5, perception));
  clock.shut_down_after(40);
  exec->run_cyclic(clock, kStart);

  hal::TimeNs rel[8] = {};
  ASSERT_EQ(releases_of(log, 0, rel, 4), 4U);
  EXPECT_EQ(rel[0], 0);
  EXPECT_EQ(rel[1], 20 * kMs);  // 10 dropped
  EXPECT_EQ(rel[2], 30 * kMs);
  EXPECT_EQ(rel[3], 40 * kMs);
  EXPECT_EQ(log.jobs[2].task, 0);
  EXPECT_EQ(log.jobs[2].start_ns, kStart + 25 * kMs);  // right after perception
  const TaskStats& cs = exec->stats(0);
  EXPECT_EQ(cs.release_jitter.max_ns(), 5 * kMs);
  EXPECT_EQ(cs.response.max_ns(), 6 * kMs);
  EXPECT_EQ(cs.deadline_misses, 0U);
  EXPECT_GE(cs.skipped_releases, 1U);
  // Once per perception job (every 100 ms): one control release dropped each time.
  EXPECT_EQ(cs.skipped_releases, exec->stats(1).releases);
}

TEST(ExecutiveCyclic, JobThatTakesTooLongIsADeadlineMiss) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log, 1 * kMs);
  t.set_job_exec(2, 7 * kMs);  // deadline 5 ms: miss
  t.set_job_exec(3, 6 * kMs);  // miss again
  t.set_job_exec(4, 5 * kMs);  // exactly on the deadline: met
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(TaskSpec{"t", 10 * kMs, 5 * kMs, 0}, t));
  clock.shut_down_after(6);
  exec->run_cyclic(clock, 0);

  const TaskStats& s = exec->stats(0);
  EXPECT_EQ(s.releases, 6U);
  EXPECT_EQ(s.deadline_misses, 2U);
  EXPECT_EQ(s.max_consecutive_misses, 2U);
  EXPECT_EQ(s.consecutive_misses, 0U);
  EXPECT_EQ(s.skipped_releases, 0U);  // 7 ms < 10 ms period: nothing dropped
  EXPECT_EQ(s.response.max_ns(), 7 * kMs);
  EXPECT_EQ(exec->live_deadline_misses(0), 2U);
  EXPECT_EQ(exec->live_consecutive_misses(0), 0U);
  EXPECT_EQ(exec->live_releases(0), 6U);
}

TEST(ExecutiveCyclic, ConsecutiveMissesAreVisibleLive) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log, 8 * kMs);  // every job misses its 5 ms deadline
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(TaskSpec{"t", 10 * kMs, 5 * kMs, 0}, t));
  clock.shut_down_after(4);
  exec->run_cyclic(clock, 0);
  EXPECT_EQ(exec->stats(0).consecutive_misses, 4U);
  EXPECT_EQ(exec->live_consecutive_misses(0), 4U);
}

TEST(ExecutiveCyclic, OverrunDropsReleasesInsteadOfQueueingThem) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log, 0);
  t.set_job_exec(1, 25 * kMs);  // released at 10, ends at 35: releases 20 and 30 pass
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(TaskSpec{"t", 10 * kMs, 10 * kMs, 0}, t));
  clock.shut_down_after(4);
  exec->run_cyclic(clock, 0);

  ASSERT_EQ(log.size, 4U);
  EXPECT_EQ(log.jobs[0].release_ns, 0);
  EXPECT_EQ(log.jobs[1].release_ns, 10 * kMs);
  EXPECT_EQ(log.jobs[2].release_ns, 40 * kMs);  // not 20 and 30 back to back at 35
  EXPECT_EQ(log.jobs[2].start_ns, 40 * kMs);
  EXPECT_EQ(log.jobs[3].release_ns, 50 * kMs);
  const TaskStats& s = exec->stats(0);
  EXPECT_EQ(s.skipped_releases, 2U);
  EXPECT_EQ(s.deadline_misses, 1U);
  EXPECT_EQ(s.releases, 4U);
}

TEST(ExecutiveCyclic, RequestStopFromATaskEndsTheRun) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log, 1 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, t));
  t.stop_after(*exec, 5);
  const RunResult r = exec->run_cyclic(clock, 0);
  EXPECT_EQ(r.reason, StopReason::kStopRequested);
  EXPECT_EQ(exec->stats(0).releases, 5U);
  EXPECT_EQ(clock.sleeps(), 5U);
  EXPECT_TRUE(exec->stop_requested());
}

TEST(ExecutiveCyclic, StopRequestedBeforeTheRunRunsNothing) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, t));
  exec->request_stop();  // e.g. SIGINT during init
  EXPECT_EQ(exec->run_cyclic(clock, 0).reason, StopReason::kStopRequested);
  EXPECT_EQ(t.jobs(), 0U);
}

TEST(ExecutiveCyclic, ClockShutdownEndsTheRun) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, t));
  clock.shut_down_after(3);
  const RunResult r = exec->run_cyclic(clock, 0);
  EXPECT_EQ(r.reason, StopReason::kClockStopped);
  EXPECT_EQ(r.wakeups, 3U);
  EXPECT_EQ(t.jobs(), 3U);
  EXPECT_FALSE(exec->stop_requested());
}

TEST(ExecutiveCyclic, AddRejectsBadSpecsAndLateOrExtraTasks) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask t(0, clock, log);
  Executive<1> one;
  EXPECT_FALSE(one.add(TaskSpec{"bad", 10 * kMs, 20 * kMs, 0}, t));  // deadline > period
  ASSERT_NE(one.last_error(), nullptr);
  EXPECT_EQ(one.size(), 0U);
  EXPECT_EQ(one.run_cyclic(clock, 0).reason, StopReason::kNotRunnable);  // no tasks
  EXPECT_TRUE(one.add(kControl, t));
  EXPECT_FALSE(one.add(kPerception, t));  // full
  clock.shut_down_after(1);
  EXPECT_EQ(one.run_cyclic(clock, 0).reason, StopReason::kClockStopped);
  EXPECT_FALSE(one.add(kControl, t));                                    // after the run
  EXPECT_EQ(one.run_cyclic(clock, 0).reason, StopReason::kNotRunnable);  // runs once
  EXPECT_EQ(one.size(), 1U);
  EXPECT_EQ(Executive<1>::capacity(), 1U);
}

TEST(ExecutiveCyclic, UtilisationFromWorstMeasuredExecution) {
  ManualClock clock(0);
  JobLog log;
  ScriptedTask control(0, clock, log, 1 * kMs);
  control.set_job_exec(3, 2 * kMs);  // the worst control job
  ScriptedTask perception(1, clock, log, 10 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, control));
  ASSERT_TRUE(exec->add(kPerceptionAt5, perception));
  clock.shut_down_after(30);
  exec->run_cyclic(clock, 0);
  EXPECT_DOUBLE_EQ(exec->utilisation(), 2.0 / 10.0 + 10.0 / 100.0);
  EXPECT_LE(exec->utilisation(), TestExecutive::liu_layland_bound(exec->size()));
}

TEST(ExecutiveCyclic, LiuLaylandBound) {
  EXPECT_DOUBLE_EQ(TestExecutive::liu_layland_bound(0), 0.0);
  EXPECT_DOUBLE_EQ(TestExecutive::liu_layland_bound(1), 1.0);
  EXPECT_NEAR(TestExecutive::liu_layland_bound(2), 2.0 * (std::sqrt(2.0) - 1.0), 1e-12);
  EXPECT_NEAR(TestExecutive::liu_layland_bound(100000), std::log(2.0), 1e-5);
}

// A restarted simulator (fw_main's --clock-reattach-s): the run goes on where it stopped,
// on the same release grid, with the statistics of both parts.
TEST(ExecutiveCyclic, ContinuesOnTheSameGridAfterTheClockCameBack) {
  ManualClock clock(kStart);
  JobLog log;
  ScriptedTask control(0, clock, log, 1 * kMs);
  auto exec = make_exec();
  ASSERT_TRUE(exec->add(kControl, control));
  EXPECT_EQ(exec->continue_cyclic(clock).wakeups, 0U);  // nothing ran yet: refused
  EXPECT_NE(std::string(exec->last_error()).find("before run_cyclic"), std::string::npos);
  clock.shut_down_after(5);
  EXPECT_EQ(exec->run_cyclic(clock, kStart).reason, StopReason::kClockStopped);
  EXPECT_EQ(exec->stats(0).releases, 5U);
  clock.revive_for(3);
  const RunResult r = exec->continue_cyclic(clock);
  EXPECT_EQ(r.reason, StopReason::kClockStopped);
  EXPECT_EQ(r.wakeups, 3U);
  EXPECT_EQ(exec->stats(0).releases, 8U);
  EXPECT_EQ(exec->stats(0).deadline_misses, 0U);
  hal::TimeNs rel[8] = {};
  ASSERT_EQ(releases_of(log, 0, rel, 8), 8U);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(rel[i], i * 10 * kMs) << "job " << i;  // no gap, no repeat at the seam
}

}  // namespace
}  // namespace parallax::exec
