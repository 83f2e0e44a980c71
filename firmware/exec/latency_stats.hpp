// A fixed-size latency histogram (HDR-style, log-linear bins) for durations in ns: the
// executive keeps one per task for execution, response and release-jitter times, and the
// reports plot its bins. Nothing allocates; record() is O(1) and branch-light, so it is
// cheap enough for every job of a 100 Hz task.
//
// Bins: durations below 64 ns each get their own 1 ns bin; above that every power-of-two
// range [2^e, 2^(e+1)) is split into 64 equal bins, so a bin is at most 1/64 = 1.56 % of
// its lower edge wide. Durations of 2^32 ns (about 4.3 s) or more land in the last bin
// (counted by overflow()); negative durations are recorded as 0 (counted by negative()).
// min_ns() / max_ns() are exact; percentile_ns() returns the largest value of the bin holding
// the q-quantile sample (nearest rank), clamped to [min_ns, max_ns]: it never under-reports
// and is at most 1.56 % above the true sample.
//
// Not thread-safe: one writer; read it from the writer's thread or after the writer
// stopped (the executive's stats are complete once run_cyclic / run_threaded returned).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/clock.hpp"

namespace parallax::exec {

class LatencyStats {
 public:
  static constexpr int kSubBits = 6;  // 64 bins per octave
  static constexpr std::size_t kSubBins = std::size_t{1} << kSubBits;
  static constexpr int kMaxExponent = 32;  // binned range: < 2^32 ns
  static constexpr std::size_t kBins = kSubBins + (kMaxExponent - kSubBits) * kSubBins;

  void record(hal::TimeNs duration_ns);
  void reset();

  [[nodiscard]] std::uint64_t count() const { return count_; }
  // 0 when count() == 0.
  [[nodiscard]] hal::TimeNs min_ns() const { return count_ == 0 ? 0 : min_ns_; }
  [[nodiscard]] hal::TimeNs max_ns() const { return max_ns_; }
  [[nodiscard]] double mean_ns() const;
  // q in [0, 1] (clamped); 0 when empty. q = 1 returns max_ns() exactly.
  [[nodiscard]] hal::TimeNs percentile_ns(double q) const;

  [[nodiscard]] std::uint64_t overflow() const { return overflow_; }
  [[nodiscard]] std::uint64_t negative() const { return negative_; }

  // The raw bins, for histogram plots: bins()[i] counts samples in
  // [bin_lower_ns(i), bin_upper_ns(i)).
  [[nodiscard]] std::span<const std::uint32_t, kBins> bins() const { return bins_; }
  [[nodiscard]] static std::size_t bin_index(hal::TimeNs duration_ns);
  [[nodiscard]] static hal::TimeNs bin_lower_ns(std::size_t i);
  [[nodiscard]] static hal::TimeNs bin_upper_ns(std::size_t i);

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t negative_ = 0;
  double sum_ns_ = 0.0;
  hal::TimeNs min_ns_ = 0;
  hal::TimeNs max_ns_ = 0;
};

}  // namespace parallax::exec
