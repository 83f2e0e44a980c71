// Which kernels run a layer. Both are always compiled in, so one binary (and one test) can
// run the reference definition and the optimised kernels side by side.
#pragma once

#include <cstdint>

namespace parallax::perception {

enum class KernelPath : std::uint8_t {
  kReference,  // portable scalar kernels: the definition of the output bytes
  kOptimised,  // SIMD kernels for this CPU (AVX2 or NEON), else portable fallbacks
};

// "avx2", "neon" or "none": what KernelPath::kOptimised uses on this CPU. x86-64 checks
// the CPU at run time (the AVX2 code is in its own translation unit); NEON is baseline on
// aarch64.
const char* optimised_isa();
bool optimised_simd_available();

}  // namespace parallax::perception
