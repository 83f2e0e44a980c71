// Which kernels run a layer. Both are always compiled in, so one binary (and one test) can
// run the reference definition and the optimised kernels side by side.
#pragma once

#include <cstdint>

namespace parallax::perception {

enum class KernelPath : std::uint8_t {
  kReference,  // portable scalar kernels: the definition of the output bytes
  kOptimised,  // SIMD kernels for this CPU (AVX2 or NEON), else portable fallbacks
};

// "avx512vnni", "avx2", "neon" or "none": what KernelPath::kOptimised uses on this CPU.
// x86-64 checks the CPU at run time (each SIMD set is in its own translation unit; with
// "avx512vnni" only the convolutions use VNNI, the other kernels AVX2); NEON is baseline on
// aarch64.
const char* optimised_isa();
bool optimised_simd_available();

// Caps kOptimised at a narrower set than the CPU offers, so that tests and benchmarks cover
// every path on one machine: "avx2" or "neon" (the baseline set), "avx512vnni", "none" (the
// portable kernels), or "best" (no cap, the default). Call between invocations, not during
// one. False, and nothing changes, for a set this CPU or build cannot run.
bool cap_optimised_isa(const char* isa);

}  // namespace parallax::perception
