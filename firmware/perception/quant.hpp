// The integer arithmetic that defines the int8 engine: requantisation of an int32/int64
// accumulator to int8 with a 31-bit multiplier and a right shift, rounding half away from
// zero, then saturation. Every kernel (reference and optimised) and the training tool's
// fake-quantised model must produce exactly these integers; MODEL_FORMAT.md ("Arithmetic")
// states the same rule for exporters.
//
// Why one 64-bit product and one rounding (not gemmlowp's doubling-high-mul followed by a
// second rounding shift): a single rounding is simpler to reproduce in libtorch with int64
// tensors, and both SIMD targets have a 32x32->64 multiply, so it costs little.
//
// The helpers are always_inline so that no out-of-line copy compiled with -mavx2 (in the
// AVX2 translation unit) can be picked by the linker for the portable code.
#pragma once

#include <cstdint>

namespace parallax::perception {

inline constexpr int kMinShift = 1;
inline constexpr int kMaxShift = 62;
inline constexpr std::int32_t kMaxMultiplier = 0x7FFFFFFF;

// round(p / 2^shift) with ties away from zero; shift in [kMinShift, kMaxShift] and
// |p| < 2^62 (guaranteed by the loader's bounds on accumulators and multipliers).
[[gnu::always_inline]] constexpr std::int64_t rounding_shift_right(std::int64_t p, int shift) {
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  return (p + half - (p < 0 ? 1 : 0)) >> shift;  // C++20: >> of a negative is arithmetic
}

[[gnu::always_inline]] constexpr std::int8_t saturate_int8(std::int64_t v) {
  return static_cast<std::int8_t>(v < -128 ? -128 : (v > 127 ? 127 : v));
}

// q = clamp(zero_point + round(acc * multiplier / 2^shift), -128, 127).
[[gnu::always_inline]] constexpr std::int8_t requantize(std::int32_t acc, std::int32_t multiplier,
                                                        int shift, std::int32_t zero_point) {
  return saturate_int8(zero_point + rounding_shift_right(std::int64_t{acc} * multiplier, shift));
}

// Elementwise add: both inputs scaled to the output by their own multipliers, summed in
// 64 bits, then rounded once (da = qa - za, db = qb - zb, |d| <= 255).
[[gnu::always_inline]] constexpr std::int8_t requantize_add(std::int32_t da,
                                                            std::int32_t a_multiplier,
                                                            std::int32_t db,
                                                            std::int32_t b_multiplier, int shift,
                                                            std::int32_t zero_point) {
  const std::int64_t p = std::int64_t{da} * a_multiplier + std::int64_t{db} * b_multiplier;
  return saturate_int8(zero_point + rounding_shift_right(p, shift));
}

// Activation tables are indexed by the int8 value + 128.
[[gnu::always_inline]] constexpr std::int8_t apply_table(const std::int8_t* table, std::int8_t q) {
  return table[static_cast<unsigned>(q + 128)];
}

}  // namespace parallax::perception
