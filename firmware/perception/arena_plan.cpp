#include "firmware/perception/arena_plan.hpp"

#include <algorithm>
#include <cstdint>

namespace parallax::perception {
namespace {

std::size_t aligned(std::size_t bytes) {
  return (bytes + kTensorAlignment - 1) / kTensorAlignment * kTensorAlignment;
}

bool lifetimes_overlap(const BufferRequest& a, const BufferRequest& b) {
  return a.first_use <= b.last_use && b.first_use <= a.last_use;
}

}  // namespace

std::size_t plan_first_fit(std::span<const BufferRequest> requests,
                           std::span<std::size_t> offsets) {
  const std::size_t n = std::min({requests.size(), offsets.size(), kMaxTensors});
  std::array<std::uint16_t, kMaxTensors> order{};
  for (std::size_t i = 0; i < n; ++i)
    order[i] = static_cast<std::uint16_t>(i);
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n),
            [&](std::uint16_t a, std::uint16_t b) {
              if (requests[a].bytes != requests[b].bytes)
                return requests[a].bytes > requests[b].bytes;
              return a < b;
            });

  std::array<std::uint16_t, kMaxTensors> placed{};
  std::size_t placed_count = 0;
  std::size_t high_water = 0;
  for (std::size_t o = 0; o < n; ++o) {
    const std::uint16_t idx = order[o];
    const std::size_t size = aligned(requests[idx].bytes);
    // Placed buffers alive at the same time, by offset: find the first gap that fits.
    std::array<std::uint16_t, kMaxTensors> conflicts{};
    std::size_t conflict_count = 0;
    for (std::size_t j = 0; j < placed_count; ++j) {
      if (lifetimes_overlap(requests[idx], requests[placed[j]]))
        conflicts[conflict_count++] = placed[j];
    }
    std::sort(conflicts.begin(), conflicts.begin() + static_cast<std::ptrdiff_t>(conflict_count),
              [&](std::uint16_t a, std::uint16_t b) {
                return offsets[a] != offsets[b] ? offsets[a] < offsets[b] : a < b;
              });
    std::size_t candidate = 0;
    for (std::size_t j = 0; j < conflict_count; ++j) {
      const std::uint16_t other = conflicts[j];
      if (candidate + size <= offsets[other]) break;
      candidate = std::max(candidate, offsets[other] + aligned(requests[other].bytes));
    }
    offsets[idx] = candidate;
    placed[placed_count++] = idx;
    high_water = std::max(high_water, candidate + size);
  }
  return high_water;
}

}  // namespace parallax::perception
