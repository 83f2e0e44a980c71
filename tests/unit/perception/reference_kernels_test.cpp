// Each reference kernel on small cases worked out by hand (the comments show the sums).
// The reference kernels define the engine's output bytes, so these pin the definition.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/perception/kernels/reference_kernels.hpp"
#include "tests/unit/perception/kernel_test_util.hpp"

namespace parallax::perception {
namespace {

using testing::i32_le;
using testing::OwnedTensor;
using V = std::vector<std::int8_t>;

constexpr std::int32_t kTimesHalf = std::int32_t{1} << 30;  // with shift 31
constexpr std::int32_t kTimesOne = std::int32_t{1} << 30;   // with shift 30

TEST(ReferenceConv, PointwiseWithZeroPointsBiasAndRounding) {
  // Pixel 0: x - z_in = (2, -2); oc0: 10 + 2*2 - 1*(-2) = 16 -> *0.5 = 8 -> -1 = 7.
  //                               oc1: -4 + 2 - 2 = -4 -> -2 -> -3.
  // Pixel 1: x - z_in = (0, 4);  oc0: 10 - 4 = 6 -> 3 -> 2;  oc1: -4 + 4 = 0 -> 0 -> -1.
  const OwnedTensor in(1, 2, 2, V{5, 1, 3, 7});
  OwnedTensor out(1, 2, 2);
  const V w{2, -1, 1, 1};
  const auto bias = i32_le({10, -4});
  const auto mult = i32_le({kTimesHalf, kTimesHalf});
  const std::array<std::uint8_t, 2> shift{31, 31};
  const ConvParams p{1, 1, 0, 3, -1, w.data(), bias.data(), mult.data(), shift.data(), nullptr};
  reference::conv2d(p, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{7, -3, 2, -1}));
}

TEST(ReferenceConv, PaddingContributesRealZero) {
  // Every pixel is z_in + 1 (real 1), weights 1: each output counts its in-image taps.
  // Treating padding as the int8 value 0 would add 5 per padded tap instead of 0.
  const OwnedTensor in(3, 3, 1, V(9, -4));
  OwnedTensor out(3, 3, 1);
  const V w(9, 1);
  const auto bias = i32_le({0});
  const auto mult = i32_le({kTimesOne});
  const std::array<std::uint8_t, 1> shift{30};
  const ConvParams p{3, 1, 1, -5, 0, w.data(), bias.data(), mult.data(), shift.data(), nullptr};
  reference::conv2d(p, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{4, 6, 4, 6, 9, 6, 4, 6, 4}));
}

TEST(ReferenceConv, StrideTwoWithPadding) {
  // 4x4 input x = 0..15 row-major; 3x3, stride 2, pad 1 -> 2x2. oc0 takes the centre tap,
  // oc1 sums the window: (0,0) 0+1+4+5 = 10; (0,1) 1+2+3+5+6+7 = 24;
  // (1,0) 4+5+8+9+12+13 = 51; (1,1) 5+6+7+9+10+11+13+14+15 = 90.
  V x(16);
  for (int i = 0; i < 16; ++i)
    x[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(i);
  const OwnedTensor in(4, 4, 1, x);
  OwnedTensor out(2, 2, 2);
  V w(18, 0);
  w[4] = 1;
  for (int i = 9; i < 18; ++i)
    w[static_cast<std::size_t>(i)] = 1;
  const auto bias = i32_le({0, 0});
  const auto mult = i32_le({kTimesOne, kTimesOne});
  const std::array<std::uint8_t, 2> shift{30, 30};
  const ConvParams p{3, 2, 1, 0, 0, w.data(), bias.data(), mult.data(), shift.data(), nullptr};
  reference::conv2d(p, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{0, 10, 2, 24, 8, 51, 10, 90}));
}

TEST(ReferenceConv, TableAppliedAfterRequantisation) {
  std::array<std::int8_t, 256> table{};
  for (int i = 0; i < 256; ++i)
    table[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(127 - i);
  const OwnedTensor in(1, 4, 1, V{-128, 0, 5, 127});
  OwnedTensor out(1, 4, 1);
  const V w{1};
  const auto bias = i32_le({0});
  const auto mult = i32_le({kTimesOne});
  const std::array<std::uint8_t, 1> shift{30};
  const ConvParams p{1, 1, 0, 0, 0, w.data(), bias.data(), mult.data(), shift.data(), table.data()};
  reference::conv2d(p, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{127, -1, -6, -128}));
}

TEST(ReferenceMaxPool, ThreeByThreeStrideOnePadOne) {
  const OwnedTensor in(3, 3, 1, V{1, 2, 3, 4, -9, 6, 7, 8, 0});
  OwnedTensor out(3, 3, 1);
  reference::max_pool({3, 1, 1}, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{4, 6, 6, 8, 8, 8, 8, 8, 8}));
}

TEST(ReferenceMaxPool, PaddingNeverWins) {
  const OwnedTensor in(2, 3, 1, V(6, -100));
  OwnedTensor out(2, 3, 1);
  reference::max_pool({5, 1, 2}, in.view(), out.mut());
  EXPECT_EQ(out.data, V(6, -100));
}

TEST(ReferenceMaxPool, TwoByTwoStrideTwoPerChannel) {
  // 2x2 input, 2 channels: channel 0 = 1, 5, -3, 2; channel 1 = -1, -5, 3, -2.
  const OwnedTensor in(2, 2, 2, V{1, -1, 5, -5, -3, 3, 2, -2});
  OwnedTensor out(1, 1, 2);
  reference::max_pool({2, 2, 0}, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{5, 3}));
}

TEST(ReferenceUpsample, NearestTimesTwo) {
  const OwnedTensor in(1, 2, 2, V{1, 2, 3, 4});
  OwnedTensor out(2, 4, 2);
  reference::upsample_nearest(2, in.view(), out.mut());
  EXPECT_EQ(out.data, (V{1, 2, 1, 2, 3, 4, 3, 4, 1, 2, 1, 2, 3, 4, 3, 4}));
}

TEST(ReferenceConcat, RequantisesEachInputToTheOutput) {
  // A: identity (x1), zp 0. B: x0.5, zp 10: 13 -> (3 * 0.5 = 1.5 -> 2) + 1 = 3.
  const OwnedTensor a(1, 1, 2, V{5, -7});
  const OwnedTensor b(1, 1, 1, V{13});
  OwnedTensor out(1, 1, 3);
  ConcatParams p{};
  p.input_count = 2;
  p.inputs[0] = a.view();
  p.inputs[1] = b.view();
  p.zero_point[0] = 0;
  p.zero_point[1] = 10;
  p.multiplier[0] = kTimesOne;
  p.shift[0] = 30;
  p.multiplier[1] = kTimesHalf;
  p.shift[1] = 31;
  p.output_zero_point = 1;
  reference::concat(p, out.mut());
  EXPECT_EQ(out.data, (V{6, -6, 3}));
}

TEST(ReferenceSplit, ConsecutiveChannelRanges) {
  const OwnedTensor in(1, 2, 3, V{1, 2, 3, 4, 5, 6});
  OwnedTensor o0(1, 2, 2);
  OwnedTensor o1(1, 2, 1);
  SplitParams p{};
  p.output_count = 2;
  p.outputs[0] = o0.mut();
  p.outputs[1] = o1.mut();
  reference::split(in.view(), p);
  EXPECT_EQ(o0.data, (V{1, 2, 4, 5}));
  EXPECT_EQ(o1.data, (V{3, 6}));
}

TEST(ReferenceAdd, ScalesSumsRoundsOnceAndSaturates) {
  const OwnedTensor a(1, 1, 4, V{10, -10, 100, -3});
  const OwnedTensor b(1, 1, 4, V{1, 1, 100, 0});  // zb = 1: b - zb = 0, 0, 99, -1
  OwnedTensor out(1, 1, 4);
  reference::add({0, 1, kTimesOne, kTimesOne, 30, 0, nullptr}, a.view(), b.view(), out.mut());
  EXPECT_EQ(out.data, (V{10, -10, 127, -4}));
  // Halves: 5, -5, 199 / 2 = 99.5 -> 100, -4 / 2 = -2.
  reference::add({0, 1, kTimesHalf, kTimesHalf, 31, 0, nullptr}, a.view(), b.view(), out.mut());
  EXPECT_EQ(out.data, (V{5, -5, 100, -2}));
}

TEST(ReferenceTable, LooksUpValuePlus128) {
  std::array<std::int8_t, 256> table{};
  for (int i = 0; i < 256; ++i)
    table[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(i / 2 - 64);
  const OwnedTensor in(1, 1, 3, V{-128, 0, 127});
  OwnedTensor out(1, 1, 3);
  reference::table_lookup(table.data(), in.view(), out.mut());
  EXPECT_EQ(out.data, (V{-64, 0, 63}));
}

}  // namespace
}  // namespace parallax::perception
