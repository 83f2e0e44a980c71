// Plain-data arguments of the kernels, shared by the reference and the optimised paths.
// Deliberately free of templates and non-always_inline functions: the AVX2 translation unit
// is compiled with -mavx2 and must not emit out-of-line copies of shared inline code.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/perception/capacities.hpp"

namespace parallax::perception {

static_assert(std::endian::native == std::endian::little, "model blobs are little-endian");

// NHWC int8 tensor, batch 1.
struct ConstTensor8 {
  const std::int8_t* data;
  int height;
  int width;
  int channels;
};
struct Tensor8 {
  std::int8_t* data;
  int height;
  int width;
  int channels;
};

// Element i of a little-endian int32 array stored in the model blob (no alignment needed).
[[gnu::always_inline]] inline std::int32_t load_i32le(const std::uint8_t* p, int i) {
  std::int32_t v = 0;
  std::memcpy(&v, p + 4 * static_cast<std::ptrdiff_t>(i), sizeof v);
  return v;
}

struct ConvParams {
  int kernel = 0;
  int stride = 0;
  int pad = 0;
  std::int32_t input_zero_point = 0;
  std::int32_t output_zero_point = 0;        // of the requantised value, i.e. before the table
  const std::int8_t* weights = nullptr;      // [out_c][kernel][kernel][in_c]
  const std::uint8_t* bias = nullptr;        // int32 LE [out_c]
  const std::uint8_t* multiplier = nullptr;  // int32 LE [out_c]
  const std::uint8_t* shift = nullptr;       // uint8 [out_c]
  const std::int8_t* table = nullptr;        // 256 entries, or nullptr for none
  // The layer's weights and constants as the optimised kernel of this CPU reads them, made
  // once at init by optimised::pack_conv (Engine::set_packed_weights), or nullptr: the
  // kernel then builds them in its scratch on every call. The other paths ignore it.
  const std::uint8_t* packed = nullptr;
};

// Output rows [begin, end) of a convolution: workers that split a layer's rows each compute
// their own range with the same per-row code, so the bytes do not depend on the split.
struct OutputRows {
  int begin;
  int end;
};

struct PoolParams {
  int kernel;
  int stride;
  int pad;
};

struct AddParams {
  std::int32_t a_zero_point;
  std::int32_t b_zero_point;
  std::int32_t a_multiplier;
  std::int32_t b_multiplier;
  int shift;
  std::int32_t output_zero_point;  // before the table
  const std::int8_t* table;        // or nullptr
};

struct ConcatParams {
  int input_count;
  ConstTensor8 inputs[kMaxLayerInputs];
  std::int32_t zero_point[kMaxLayerInputs];
  std::int32_t multiplier[kMaxLayerInputs];
  int shift[kMaxLayerInputs];
  std::int32_t output_zero_point;
};

struct SplitParams {
  int output_count;
  Tensor8 outputs[kMaxLayerOutputs];
};

// Working memory the optimised kernels may use, planned into the arena.
struct Scratch {
  std::uint8_t* data;
  std::size_t bytes;
};

// Scratch sizes of the optimised kernels (the planner reserves the maximum over layers).
// conv, int16 kernels (AVX2, NEON's fallback): int16 weights repacked into zero-padded rows of
// align16(K) for align4(out_c) channels, two int16 im2col patches (two output pixels share each
// weight load), and per-channel requantisation constants (40 bytes per channel at most).
// conv, VNNI kernel: int8 weights in groups of four taps for align16(out_c) channels, eight
// unsigned-byte patches of align4(K), 28 bytes of constants per channel, one int32 offset per
// group of four taps, 64-byte alignment of each part. conv_scratch_bytes is the larger of the two,
// so one plan fits either CPU. max-pool (stride 1): one row of vertical maxima.
[[gnu::always_inline]] inline std::size_t int16_conv_scratch_bytes(int kernel, int in_c,
                                                                   int out_c) {
  const std::size_t k_padded = (static_cast<std::size_t>(kernel * kernel * in_c) + 15U) & ~15U;
  const std::size_t oc_padded = (static_cast<std::size_t>(out_c) + 3U) & ~3U;
  return 2U * k_padded * (oc_padded + 2U) + 40U * oc_padded + 64U;
}
// Bytes of one VNNI patch (optimised_vnni.cpp's layout_of): a kernel row of at most four
// bytes of fewer than four channels gets a group of its own, else the taps are padded to four.
[[gnu::always_inline]] inline std::size_t vnni_patch_bytes(int kernel, int in_c) {
  const bool rows = kernel * in_c <= 4 && in_c % 4 != 0;
  return rows ? static_cast<std::size_t>(kernel) * 4U
              : (static_cast<std::size_t>(kernel * kernel * in_c) + 3U) & ~std::size_t{3};
}
[[gnu::always_inline]] inline std::size_t vnni_conv_scratch_bytes(int kernel, int in_c, int out_c) {
  const std::size_t k4 = vnni_patch_bytes(kernel, in_c);
  const std::size_t oc16 = (static_cast<std::size_t>(out_c) + 15U) & ~15U;
  return k4 * oc16 + 8U * k4 + 28U * oc16 + k4 + 4U * 64U;
}
// The VNNI kernel's packed part alone (optimised::pack_conv): weights and 28 bytes of
// constants per channel, with 64-byte alignment of the start and of each part.
[[gnu::always_inline]] inline std::size_t vnni_packed_bytes(int kernel, int in_c, int out_c) {
  const std::size_t k4 = vnni_patch_bytes(kernel, in_c);
  const std::size_t oc16 = (static_cast<std::size_t>(out_c) + 15U) & ~15U;
  return k4 * oc16 + 28U * oc16 + 3U * 64U;
}
[[gnu::always_inline]] inline std::size_t conv_scratch_bytes(int kernel, int in_c, int out_c) {
  const std::size_t a = int16_conv_scratch_bytes(kernel, in_c, out_c);
  const std::size_t b = vnni_conv_scratch_bytes(kernel, in_c, out_c);
  return a > b ? a : b;
}
[[gnu::always_inline]] inline std::size_t max_pool_scratch_bytes(int width, int channels) {
  return static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) + 64U;
}

}  // namespace parallax::perception
