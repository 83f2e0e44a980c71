// The deadline accounting rules on their own: which release a late job serves, which
// releases a long job drops, and when a job counts as a miss.
#include "firmware/exec/deadline_monitor.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace parallax::exec {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

TEST(DeadlineMonitor, CatchUpKeepsAReleaseLessThanAPeriodOld) {
  std::uint64_t skipped = 0;
  EXPECT_EQ(catch_up_release(100 * kMs, 100 * kMs, 10 * kMs, skipped), 100 * kMs);
  EXPECT_EQ(catch_up_release(100 * kMs, 109 * kMs, 10 * kMs, skipped), 100 * kMs);
  EXPECT_EQ(skipped, 0U);
}

TEST(DeadlineMonitor, CatchUpServesTheNewestReleaseAndCountsTheRest) {
  std::uint64_t skipped = 0;
  EXPECT_EQ(catch_up_release(100 * kMs, 110 * kMs, 10 * kMs, skipped), 110 * kMs);
  EXPECT_EQ(skipped, 1U);
  EXPECT_EQ(catch_up_release(0, 35 * kMs, 10 * kMs, skipped), 30 * kMs);
  EXPECT_EQ(skipped, 4U);
}

TEST(DeadlineMonitor, NextReleaseSkipsReleasesInsideTheJob) {
  std::uint64_t skipped = 0;
  EXPECT_EQ(next_release_after(0, 3 * kMs, 10 * kMs, skipped), 10 * kMs);
  EXPECT_EQ(next_release_after(0, 10 * kMs, 10 * kMs, skipped), 10 * kMs);  // ends on it
  EXPECT_EQ(skipped, 0U);
  EXPECT_EQ(next_release_after(0, 10 * kMs + 1, 10 * kMs, skipped), 20 * kMs);
  EXPECT_EQ(skipped, 1U);
  EXPECT_EQ(next_release_after(0, 25 * kMs, 10 * kMs, skipped), 30 * kMs);  // 10, 20 dropped
  EXPECT_EQ(skipped, 3U);
}

TEST(DeadlineMonitor, MissIsFinishingAfterReleasePlusDeadline) {
  const TaskSpec spec{"t", 10 * kMs, 5 * kMs, 0};
  TaskStats st;
  EXPECT_FALSE(account_job(spec, st, 0, 1 * kMs, 5 * kMs));  // exactly on the deadline
  EXPECT_TRUE(account_job(spec, st, 10 * kMs, 10 * kMs, 15 * kMs + 1));
  EXPECT_TRUE(account_job(spec, st, 20 * kMs, 24 * kMs, 26 * kMs));  // late start, short run
  EXPECT_EQ(st.consecutive_misses, 2U);
  EXPECT_FALSE(account_job(spec, st, 30 * kMs, 30 * kMs, 31 * kMs));
  EXPECT_EQ(st.consecutive_misses, 0U);
  EXPECT_EQ(st.max_consecutive_misses, 2U);
  EXPECT_EQ(st.deadline_misses, 2U);
  EXPECT_EQ(st.releases, 4U);
  EXPECT_EQ(st.exec.max_ns(), 5 * kMs + 1);
  EXPECT_EQ(st.response.max_ns(), 6 * kMs);
  EXPECT_EQ(st.release_jitter.max_ns(), 4 * kMs);
}

TEST(DeadlineMonitor, ValidateNamesTheBrokenRule) {
  EXPECT_EQ(validate(TaskSpec{"ok", 10, 10, 0}), nullptr);
  EXPECT_NE(validate(TaskSpec{nullptr, 10, 10, 0}), nullptr);
  EXPECT_NE(validate(TaskSpec{"p", 0, 0, 0}), nullptr);
  EXPECT_NE(validate(TaskSpec{"d", 10, 11, 0}), nullptr);
  EXPECT_NE(validate(TaskSpec{"d0", 10, 0, 0}), nullptr);
  EXPECT_NE(validate(TaskSpec{"o", 10, 10, 10}), nullptr);
  EXPECT_NE(validate(TaskSpec{"o-", 10, 10, -1}), nullptr);
}

}  // namespace
}  // namespace parallax::exec
