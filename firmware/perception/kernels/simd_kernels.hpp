// Internal: the ISA-specific kernels behind optimised_kernels.hpp. Each set lives in its
// own translation unit (optimised_avx2.cpp, optimised_vnni.cpp, optimised_neon.cpp); only the
// dispatcher (optimised_kernels.cpp) calls them, after checking the CPU.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/perception/kernels/kernel_params.hpp"

namespace parallax::perception::simd {

#if defined(__x86_64__)
#define PARALLAX_PERCEPTION_HAVE_AVX2_TU 1
namespace avx2 {
void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch, OutputRows rows);
void max_pool_s1(const PoolParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch);
void add(const AddParams& p, ConstTensor8 a, ConstTensor8 b, Tensor8 out);
}  // namespace avx2
// AVX-512 VNNI convolution (optimised_vnni.cpp); pooling and add stay with the AVX2 set.
namespace vnni {
void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch, OutputRows rows);
// The layer's prepared weights and constants into dst (any alignment, vnni_packed_bytes),
// for conv2d to read through ConvParams::packed.
void pack(const ConvParams& p, int in_c, int out_c, std::uint8_t* dst);
}  // namespace vnni
// dst[i] = table[src[i] + 128] for n bytes (table_lookup_vbmi.cpp; part of the VNNI set).
namespace vbmi {
void table_lookup(const std::int8_t* table, const std::int8_t* src, std::size_t n,
                  std::int8_t* dst);
}  // namespace vbmi
#endif

#if defined(__aarch64__) && defined(__ARM_NEON)
#define PARALLAX_PERCEPTION_HAVE_NEON_TU 1
namespace neon {
void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch, OutputRows rows);
void max_pool_s1(const PoolParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch);
void add(const AddParams& p, ConstTensor8 a, ConstTensor8 b, Tensor8 out);
}  // namespace neon
#endif

}  // namespace parallax::perception::simd
