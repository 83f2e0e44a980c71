#include "firmware/exec/latency_stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace parallax::exec {

std::size_t LatencyStats::bin_index(hal::TimeNs duration_ns) {
  if (duration_ns <= 0) return 0;
  const auto v = static_cast<std::uint64_t>(duration_ns);
  if (v < kSubBins) return static_cast<std::size_t>(v);
  const int e = static_cast<int>(std::bit_width(v)) - 1;  // floor(log2 v) >= kSubBits
  if (e >= kMaxExponent) return kBins - 1;
  const std::uint64_t sub = (v >> (e - kSubBits)) - kSubBins;  // 0 .. kSubBins - 1
  return kSubBins + static_cast<std::size_t>(e - kSubBits) * kSubBins +
         static_cast<std::size_t>(sub);
}

hal::TimeNs LatencyStats::bin_lower_ns(std::size_t i) {
  if (i < kSubBins) return static_cast<hal::TimeNs>(i);
  const std::size_t octave = (i - kSubBins) / kSubBins;  // e - kSubBits
  const std::size_t sub = (i - kSubBins) % kSubBins;
  return static_cast<hal::TimeNs>((kSubBins + sub) << octave);
}

hal::TimeNs LatencyStats::bin_upper_ns(std::size_t i) {
  if (i + 1 >= kBins) return hal::TimeNs{1} << kMaxExponent;
  return bin_lower_ns(i + 1);
}

void LatencyStats::record(hal::TimeNs duration_ns) {
  if (duration_ns < 0) {
    ++negative_;
    duration_ns = 0;
  }
  if (duration_ns >= (hal::TimeNs{1} << kMaxExponent)) ++overflow_;
  std::uint32_t& bin = bins_[bin_index(duration_ns)];
  if (bin != UINT32_MAX) ++bin;  // saturate rather than wrap (4e9 samples = 497 days at 100 Hz)
  if (count_ == 0 || duration_ns < min_ns_) min_ns_ = duration_ns;
  if (count_ == 0 || duration_ns > max_ns_) max_ns_ = duration_ns;
  ++count_;
  sum_ns_ += static_cast<double>(duration_ns);
}

void LatencyStats::reset() {
  bins_.fill(0);
  count_ = overflow_ = negative_ = 0;
  sum_ns_ = 0.0;
  min_ns_ = max_ns_ = 0;
}

double LatencyStats::mean_ns() const {
  return count_ == 0 ? 0.0 : sum_ns_ / static_cast<double>(count_);
}

hal::TimeNs LatencyStats::percentile_ns(double q) const {
  if (count_ == 0) return 0;
  if (!(q > 0.0)) return min_ns();  // also NaN
  if (q >= 1.0) return max_ns_;
  // Rank of the q-quantile sample (1-based, nearest-rank definition).
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      // The upper edge is exclusive; the largest value in the bin is upper - 1.
      return std::clamp(bin_upper_ns(i) - 1, min_ns(), max_ns_);
    }
  }
  return max_ns_;
}

}  // namespace parallax::exec
