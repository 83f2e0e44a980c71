// Optimised kernels: same signatures and the same output bytes as reference_kernels.hpp.
// Conv, stride-1 max-pool and add use SIMD (AVX2 / NEON) when the CPU has it; the data
// movement ops use memcpy runs and 256-entry requantisation tables. Anything without a
// faster version (e.g. max-pool with stride > 1) calls the reference kernel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/kernels/kernel_params.hpp"

namespace parallax::perception::optimised {

// scratch.bytes >= conv_scratch_bytes(kernel, in.channels, out.channels).
void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch);
// Output rows [rows.begin, rows.end) only (clamped to the tensor), the bytes conv2d writes
// there; each caller at the same time needs its own scratch. The weights are repacked per
// call unless p.packed holds them (pack_conv).
void conv2d_rows(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch,
                 OutputRows rows);
// The repacking done once, at init: the bytes a layer of this shape needs for it on this CPU
// (0: its optimised convolution reads no packed part, e.g. without AVX-512 VNNI), and the
// packing into dst. pack_conv is false, and writes nothing, when there is nothing to pack or
// dst is short; else set p.packed = dst.data(). The same output bytes either way.
[[nodiscard]] std::size_t conv_packed_bytes(const ConvParams& p, int in_c, int out_c);
bool pack_conv(const ConvParams& p, int in_c, int out_c, std::span<std::uint8_t> dst);
// scratch.bytes >= max_pool_scratch_bytes(in.width, in.channels).
void max_pool(const PoolParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch);
void upsample_nearest(int factor, ConstTensor8 in, Tensor8 out);
void concat(const ConcatParams& p, Tensor8 out);
void split(ConstTensor8 in, const SplitParams& p);
void add(const AddParams& p, ConstTensor8 a, ConstTensor8 b, Tensor8 out);
void table_lookup(const std::int8_t* table, ConstTensor8 in, Tensor8 out);

}  // namespace parallax::perception::optimised
