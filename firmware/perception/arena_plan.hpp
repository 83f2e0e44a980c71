// Arena planning: every activation tensor gets an offset in the one caller-supplied arena
// such that tensors alive at the same time never overlap (greedy first-fit, largest
// first, as TFLite Micro's GreedyMemoryPlanner). The optimised kernels' scratch follows the
// tensor region. The total is known when the model is loaded, before any arena exists.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "firmware/perception/capacities.hpp"

namespace parallax::perception {

// A buffer alive from layer first_use to layer last_use, inclusive.
struct BufferRequest {
  std::size_t bytes = 0;
  int first_use = 0;
  int last_use = 0;
};

struct ArenaPlan {
  std::array<std::size_t, kMaxTensors> tensor_offset{};  // from the aligned arena base
  std::size_t tensor_bytes = 0;                          // high-water mark of the tensors
  std::size_t scratch_offset = 0;
  std::size_t scratch_bytes = 0;
  // What the caller must supply: tensors + scratch + kArenaBaseAlignment of slack, since
  // the engine aligns an arbitrary arena pointer itself.
  std::size_t total_bytes = 0;
};

// Assigns offsets (multiples of kTensorAlignment) to requests.size() <= kMaxTensors buffers
// and returns the high-water mark. Larger buffers are placed first, each at the lowest
// offset that does not overlap a placed buffer with an overlapping lifetime; ties are
// broken by index, so the plan is deterministic.
std::size_t plan_first_fit(std::span<const BufferRequest> requests, std::span<std::size_t> offsets);

}  // namespace parallax::perception
