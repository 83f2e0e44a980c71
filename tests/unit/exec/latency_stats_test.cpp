// LatencyStats against data whose percentiles are known exactly: the bins must bound every
// value, and the reported percentiles must never be below the true sample nor more than
// one bin (1/64 relative) above it.
#include "firmware/exec/latency_stats.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace parallax::exec {
namespace {

constexpr double kMaxRelativeError = 1.0 / 64.0;

void expect_close_above(hal::TimeNs reported, hal::TimeNs truth) {
  EXPECT_GE(reported, truth);
  EXPECT_LE(static_cast<double>(reported),
            static_cast<double>(truth) * (1.0 + kMaxRelativeError) + 1.0)
      << "truth " << truth;
}

TEST(LatencyStats, EmptyReportsZeros) {
  const LatencyStats s;
  EXPECT_EQ(s.count(), 0U);
  EXPECT_EQ(s.min_ns(), 0);
  EXPECT_EQ(s.max_ns(), 0);
  EXPECT_EQ(s.mean_ns(), 0.0);
  EXPECT_EQ(s.percentile_ns(0.5), 0);
}

TEST(LatencyStats, SmallValuesAreExact) {
  LatencyStats s;
  for (hal::TimeNs v = 0; v < 64; ++v)
    s.record(v);
  EXPECT_EQ(s.count(), 64U);
  EXPECT_EQ(s.min_ns(), 0);
  EXPECT_EQ(s.max_ns(), 63);
  EXPECT_EQ(s.percentile_ns(0.5), 31);  // nearest rank 32 of 0..63
  EXPECT_EQ(s.percentile_ns(0.25), 15);
  EXPECT_DOUBLE_EQ(s.mean_ns(), 31.5);
}

TEST(LatencyStats, MicrosecondRampPercentiles) {
  LatencyStats s;
  for (int i = 1; i <= 1000; ++i)
    s.record(static_cast<hal::TimeNs>(i) * hal::kNsPerUs);
  EXPECT_EQ(s.count(), 1000U);
  EXPECT_EQ(s.min_ns(), 1'000);
  EXPECT_EQ(s.max_ns(), 1'000'000);
  EXPECT_DOUBLE_EQ(s.mean_ns(), 500'500.0);
  expect_close_above(s.percentile_ns(0.50), 500'000);
  expect_close_above(s.percentile_ns(0.90), 900'000);
  expect_close_above(s.percentile_ns(0.99), 990'000);
  expect_close_above(s.percentile_ns(0.999), 999'000);
  EXPECT_EQ(s.percentile_ns(1.0), 1'000'000);  // exact worst case
  EXPECT_EQ(s.percentile_ns(0.0), 1'000);
}

TEST(LatencyStats, RareWorstCaseIsExactAndTailSeesIt) {
  LatencyStats s;
  for (int i = 0; i < 999; ++i)
    s.record(200 * hal::kNsPerUs);
  s.record(7'654'321);  // one 7.65 ms outlier
  EXPECT_EQ(s.max_ns(), 7'654'321);
  expect_close_above(s.percentile_ns(0.5), 200'000);
  expect_close_above(s.percentile_ns(0.999), 200'000);
  EXPECT_EQ(s.percentile_ns(0.9995), 7'654'321);  // rank 1000: clamped to the exact max
}

TEST(LatencyStats, BinsBoundEveryValueWithinTwoPercent) {
  for (hal::TimeNs v = 1; v < (hal::TimeNs{1} << LatencyStats::kMaxExponent); v = v * 3 / 2 + 1) {
    const std::size_t i = LatencyStats::bin_index(v);
    ASSERT_LT(i, LatencyStats::kBins);
    EXPECT_LE(LatencyStats::bin_lower_ns(i), v);
    EXPECT_GT(LatencyStats::bin_upper_ns(i), v);
    const auto width = LatencyStats::bin_upper_ns(i) - LatencyStats::bin_lower_ns(i);
    EXPECT_LE(static_cast<double>(width), 0.02 * static_cast<double>(v) + 1.0) << v;
  }
  for (std::size_t i = 0; i + 1 < LatencyStats::kBins; ++i) {
    ASSERT_EQ(LatencyStats::bin_upper_ns(i), LatencyStats::bin_lower_ns(i + 1));
    ASSERT_EQ(LatencyStats::bin_index(LatencyStats::bin_lower_ns(i)), i);
  }
}

TEST(LatencyStats, BinsCountSamples) {
  LatencyStats s;
  s.record(5);
  s.record(5);
  s.record(1'000'000);
  const auto bins = s.bins();
  EXPECT_EQ(bins[5], 2U);
  EXPECT_EQ(bins[LatencyStats::bin_index(1'000'000)], 1U);
  std::uint64_t total = 0;
  for (const std::uint32_t b : bins)
    total += b;
  EXPECT_EQ(total, 3U);
}

TEST(LatencyStats, OverflowAndNegativeAreCountedNotLost) {
  LatencyStats s;
  s.record(10 * hal::kNsPerS);  // beyond the binned range
  s.record(-5);                 // a clock glitch: recorded as 0
  EXPECT_EQ(s.count(), 2U);
  EXPECT_EQ(s.overflow(), 1U);
  EXPECT_EQ(s.negative(), 1U);
  EXPECT_EQ(s.max_ns(), 10 * hal::kNsPerS);
  EXPECT_EQ(s.min_ns(), 0);
  EXPECT_EQ(s.bins()[LatencyStats::kBins - 1], 1U);
  EXPECT_EQ(s.percentile_ns(1.0), 10 * hal::kNsPerS);
}

TEST(LatencyStats, ResetClearsEverything) {
  LatencyStats s;
  s.record(123);
  s.record(10 * hal::kNsPerS);
  s.reset();
  EXPECT_EQ(s.count(), 0U);
  EXPECT_EQ(s.max_ns(), 0);
  EXPECT_EQ(s.overflow(), 0U);
  EXPECT_EQ(s.bins()[LatencyStats::bin_index(123)], 0U);
  s.record(77);
  EXPECT_EQ(s.min_ns(), 77);
  EXPECT_EQ(s.max_ns(), 77);
}

}  // namespace
}  // namespace parallax::exec
