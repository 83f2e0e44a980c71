// Fixed capacities of the engine. They size the tables the loader validates a model into
// (no allocation) and bound every loop; a model that exceeds one is refused at load.
#pragma once

#include <cstddef>
#include <cstdint>

namespace parallax::perception {

inline constexpr std::size_t kMaxTensors = 160;
inline constexpr std::size_t kMaxLayers = 128;
inline constexpr std::size_t kMaxHeadLevels = 4;
inline constexpr std::size_t kMaxClasses = 16;
inline constexpr std::size_t kMaxRegMax = 32;       // DFL bins per box side
inline constexpr std::size_t kMaxLayerInputs = 6;   // concat of a C2f with n = 4
inline constexpr std::size_t kMaxLayerOutputs = 4;  // split
inline constexpr int kMaxKernel = 7;                // conv / max-pool side
inline constexpr int kMaxStride = 4;
inline constexpr int kMaxUpsampleFactor = 4;
// kernel*kernel*in_channels. With |x - z| <= 255, |w| <= 128 and |bias| <= 2^30 this keeps
// every int32 accumulator (and every partial sum, in any order) below 2^31.
inline constexpr int kMaxConvReduction = 32768;
inline constexpr std::int32_t kMaxAbsBias = std::int32_t{1} << 30;
inline constexpr std::size_t kMaxTensorElements = std::size_t{1} << 24;
inline constexpr int kMaxDimension = 4096;
inline constexpr std::size_t kTensorAlignment = 32;  // arena offsets of tensors and scratch
inline constexpr std::size_t kArenaBaseAlignment = 64;

}  // namespace parallax::perception
