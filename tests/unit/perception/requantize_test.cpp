// The requantisation rule (quant.hpp): one 64-bit product, one rounding half away from
// zero, then zero point and saturation. Checked on hand-worked corner cases and against an
// independent 128-bit implementation; plus the exporter's multiplier helper.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/perception/model_writer.hpp"
#include "firmware/perception/quant.hpp"
#include "tests/unit/perception/test_rng.hpp"

namespace parallax::perception {
namespace {

constexpr std::int32_t kHalf = std::int32_t{1} << 30;  // 0.5 with shift 31, 1.0 with shift 30

TEST(RoundingShiftRight, TiesGoAwayFromZero) {
  EXPECT_EQ(rounding_shift_right(5, 1), 3);    // 2.5
  EXPECT_EQ(rounding_shift_right(-5, 1), -3);  // -2.5
  EXPECT_EQ(rounding_shift_right(3, 1), 2);    // 1.5
  EXPECT_EQ(rounding_shift_right(-3, 1), -2);  // -1.5
  EXPECT_EQ(rounding_shift_right(1, 1), 1);    // 0.5
  EXPECT_EQ(rounding_shift_right(-1, 1), -1);  // -0.5
  EXPECT_EQ(rounding_shift_right(-2, 2), -1);  // -0.5
  EXPECT_EQ(rounding_shift_right(2, 2), 1);    // 0.5
}

TEST(RoundingShiftRight, NonTiesRoundToNearest) {
  EXPECT_EQ(rounding_shift_right(1, 2), 0);    // 0.25
  EXPECT_EQ(rounding_shift_right(-1, 2), 0);   // -0.25
  EXPECT_EQ(rounding_shift_right(3, 2), 1);    // 0.75
  EXPECT_EQ(rounding_shift_right(-3, 2), -1);  // -0.75
  EXPECT_EQ(rounding_shift_right(-7, 2), -2);  // -1.75
  EXPECT_EQ(rounding_shift_right(-6, 2), -2);  // -1.5: tie, away from zero
  EXPECT_EQ(rounding_shift_right(-5, 2), -1);  // -1.25
}

TEST(RoundingShiftRight, ExtremeMagnitudes) {
  const std::int64_t big = std::int64_t{0x7FFFFFFF} * 0x7FFFFFFF;  // largest conv product
  EXPECT_EQ(rounding_shift_right(big, 62), 1);                     // 0.99999... -> 1
  EXPECT_EQ(rounding_shift_right(-big, 62), -1);
  EXPECT_EQ(rounding_shift_right(big, 31), 0x7FFFFFFE);  // 2^31 - 2 + 2^-31
}

TEST(Requantize, NegativeRoundingWithMultiplier) {
  // M / 2^31 = 0.5: acc * 0.5 rounded half away from zero.
  EXPECT_EQ(requantize(-3, kHalf, 31, 0), -2);
  EXPECT_EQ(requantize(-1, kHalf, 31, 0), -1);
  EXPECT_EQ(requantize(-2, kHalf, 31, 0), -1);
  EXPECT_EQ(requantize(1, kHalf, 31, 0), 1);
  EXPECT_EQ(requantize(3, kHalf, 31, 0), 2);
  EXPECT_EQ(requantize(0, kHalf, 31, 0), 0);
}

TEST(Requantize, SaturatesAfterAddingTheZeroPoint) {
  EXPECT_EQ(requantize(1000000, kHalf, 31, 0), 127);
  EXPECT_EQ(requantize(-1000000, kHalf, 31, 0), -128);
  EXPECT_EQ(requantize(0, kHalf, 31, 127), 127);
  EXPECT_EQ(requantize(2, kHalf, 31, 127), 127);     // 127 + 1 saturates
  EXPECT_EQ(requantize(-2, kHalf, 31, -128), -128);  // -128 - 1 saturates
  EXPECT_EQ(requantize(-2, kHalf, 31, 127), 126);
  EXPECT_EQ(requantize(std::numeric_limits<std::int32_t>::max(), 0x7FFFFFFF, 1, -128), 127);
  EXPECT_EQ(requantize(std::numeric_limits<std::int32_t>::min() + 1, 0x7FFFFFFF, 1, 127), -128);
}

TEST(Requantize, IdentityMultiplierIsExactInRange) {
  for (int q = -300; q <= 300; ++q) {
    const int expect = q < -128 ? -128 : (q > 127 ? 127 : q);
    EXPECT_EQ(requantize(q, kHalf, 30, 0), expect) << q;
  }
}

TEST(Requantize, ZeroMultiplierGivesTheZeroPoint) {
  EXPECT_EQ(requantize(123456, 0, 7, -5), -5);
  EXPECT_EQ(requantize(-123456, 0, 62, 9), 9);
}

// Independent definition: the exact product's magnitude (< 2^62, fits uint64) rounded
// half up, then the sign restored.
std::int64_t reference_round(std::int64_t acc, std::int64_t m, int shift) {
  const std::uint64_t mag =
      static_cast<std::uint64_t>(acc < 0 ? -acc : acc) * static_cast<std::uint64_t>(m);
  const auto r = static_cast<std::int64_t>((mag + (std::uint64_t{1} << (shift - 1))) >> shift);
  return acc < 0 ? -r : r;
}

TEST(Requantize, MatchesIndependentImplementationOnRandomValues) {
  testing::Rng rng(7);
  for (int i = 0; i < 200000; ++i) {
    const auto acc = static_cast<std::int32_t>(rng.next());
    const auto m = static_cast<std::int32_t>(rng.next() & 0x7FFFFFFFU);
    const int shift = rng.uniform(kMinShift, kMaxShift);
    const std::int32_t zp = rng.uniform(-128, 127);
    const std::int64_t v = zp + reference_round(acc, m, shift);
    const int expect = v < -128 ? -128 : (v > 127 ? 127 : static_cast<int>(v));
    ASSERT_EQ(requantize(acc, m, shift, zp), expect)
        << acc << " " << m << " " << shift << " " << zp;
  }
}

TEST(RequantizeAdd, RoundsTheSumOnce) {
  // 0.5 * 1 + 0.5 * 1 = 1, where rounding each term first would give 1 + 1 = 2.
  EXPECT_EQ(requantize_add(1, kHalf, 1, kHalf, 31, 0), 1);
  EXPECT_EQ(requantize_add(1, kHalf, 2, kHalf, 31, 0), 2);
  EXPECT_EQ(requantize_add(-1, kHalf, -2, kHalf, 31, 0), -2);
  EXPECT_EQ(requantize_add(-1, kHalf, 0, kHalf, 31, 0), -1);
  EXPECT_EQ(requantize_add(255, 0x7FFFFFFF, 255, 0x7FFFFFFF, 1, 0), 127);
  EXPECT_EQ(requantize_add(-255, 0x7FFFFFFF, -255, 0x7FFFFFFF, 1, 0), -128);
  EXPECT_EQ(requantize_add(10, kHalf, -10, kHalf, 31, 7), 7);
}

TEST(QuantizeMultiplier, NormalisedAndAccurate) {
  for (double real = 1e-6; real < 1000.0; real *= 1.37) {
    const FixedMultiplier m = quantize_multiplier(real);
    ASSERT_GE(m.shift, kMinShift);
    ASSERT_LE(m.shift, kMaxShift);
    EXPECT_GE(m.multiplier, std::int32_t{1} << 30) << real;
    EXPECT_NEAR(std::ldexp(m.multiplier, -m.shift) / real, 1.0, 1e-9) << real;
  }
  const FixedMultiplier one = quantize_multiplier(1.0);
  EXPECT_EQ(one.multiplier, kHalf);
  EXPECT_EQ(one.shift, 30);
  EXPECT_EQ(quantize_multiplier(0.0).multiplier, 0);
}

TEST(QuantizeMultiplier, TinyValuesKeepTheShiftInRange) {
  const FixedMultiplier m = quantize_multiplier(1e-12);
  EXPECT_EQ(m.shift, kMaxShift);
  EXPECT_NEAR(std::ldexp(m.multiplier, -m.shift), 1e-12, 1e-18);
}

}  // namespace
}  // namespace parallax::perception
