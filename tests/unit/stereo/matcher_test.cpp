// The census matcher on synthetic pairs: known integer and sub-pixel shifts are recovered,
// untextured input gives no measurement, bad requests give a status, not garbage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "firmware/perception/stereo/census_matcher.hpp"
#include "tests/unit/stereo/synthetic_pair.hpp"

namespace parallax::perception {
namespace {

constexpr int kW = 160;
constexpr int kH = 60;

GreyView view(const std::vector<std::uint8_t>& v) {
  return GreyView{v.data(), kW, kH, kW};
}

struct ShiftResult {
  double median_px = 0.0;
  double valid_fraction = 0.0;
};

ShiftResult match_shift(double d, std::uint32_t seed) {
  test::Texture tex(seed);
  std::vector<std::uint8_t> l;
  std::vector<std::uint8_t> r;
  test::make_pair(
      tex, kW, kH, [d](int, int) { return d; }, l, r);
  CensusMatcher m;
  EXPECT_EQ(m.init(kW, MatcherConfig{}), StereoStatus::kOk);
  std::vector<float> out(static_cast<std::size_t>(kW * kH), 0.0F);
  MatchStats st;
  EXPECT_EQ(m.match(view(l), view(r), PixelRect{0, 0, kW - 1, kH - 1},
                    DisparityView{out.data(), kW, kH, kW}, &st),
            StereoStatus::kOk);
  std::vector<float> valid;
  // Interior pixels that have a match in the right image (x ≥ d + window).
  for (int y = 4; y < kH - 4; ++y) {
    for (int x = static_cast<int>(d) + 8; x < kW - 4; ++x) {
      const float v = out[static_cast<std::size_t>(y * kW + x)];
      if (v >= 0.0F) valid.push_back(v);
    }
  }
  ShiftResult res;
  if (valid.empty()) return res;
  std::nth_element(valid.begin(), valid.begin() + static_cast<long>(valid.size() / 2), valid.end());
  res.median_px = valid[valid.size() / 2];
  res.valid_fraction = static_cast<double>(valid.size()) /
                       static_cast<double>((kH - 8) * (kW - 12 - static_cast<int>(d)));
  return res;
}

TEST(CensusMatcher, RecoversIntegerShifts) {
  for (double d : {0.0, 1.0, 7.0, 20.0, 45.0, 62.0}) {
    const ShiftResult r = match_shift(d, 11);
    EXPECT_NEAR(r.median_px, d, 0.1) << "d = " << d;
    EXPECT_GT(r.valid_fraction, 0.9) << "d = " << d;
  }
}

TEST(CensusMatcher, RecoversSubPixelShifts) {
  for (double d : {3.25, 10.5, 17.75, 30.4, 41.1}) {
    const ShiftResult r = match_shift(d, 5);
    EXPECT_NEAR(r.median_px, d, 0.1) << "d = " << d;
    EXPECT_GT(r.valid_fraction, 0.8) << "d = " << d;
  }
}

TEST(CensusMatcher, ScanlineModeRecoversShifts) {
  test::Texture tex(3);
  std::vector<std::uint8_t> l;
  std::vector<std::uint8_t> r;
  test::make_pair(
      tex, kW, kH, [](int, int) { return 12.5; }, l, r);
  MatcherConfig c;
  c.scanline = true;
  CensusMatcher m;
  ASSERT_EQ(m.init(kW, c), StereoStatus::kOk);
  std::vector<float> out(static_cast<std::size_t>(kW * kH));
  ASSERT_EQ(m.match(view(l), view(r), PixelRect{0, 0, kW - 1, kH - 1},
                    DisparityView{out.data(), kW, kH, kW}),
            StereoStatus::kOk);
  EXPECT_NEAR(out[static_cast<std::size_t>(30 * kW + 80)], 12.5, 0.25);
}

TEST(CensusMatcher, UntexturedGivesNoDisparity) {
  std::vector<std::uint8_t> flat(static_cast<std::size_t>(kW * kH), 128);
  CensusMatcher m;
  ASSERT_EQ(m.init(kW, MatcherConfig{}), StereoStatus::kOk);
  std::vector<float> out(static_cast<std::size_t>(kW * kH), 5.0F);
  MatchStats st;
  ASSERT_EQ(m.match(view(flat), view(flat), PixelRect{0, 0, kW - 1, kH - 1},
                    DisparityView{out.data(), kW, kH, kW}, &st),
            StereoStatus::kOk);
  EXPECT_EQ(st.valid, 0);
  EXPECT_EQ(st.textured, 0);
  for (float v : out)
    ASSERT_EQ(v, kNoDisparity);
}

TEST(CensusMatcher, BadRequestsGiveStatus) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(kW * kH), 1);
  std::vector<float> out(16, 0.0F);
  CensusMatcher m;
  const DisparityView small{out.data(), 4, 4, 4};
  EXPECT_EQ(m.match(view(img), view(img), PixelRect{0, 0, 3, 3}, small),
            StereoStatus::kNotInitialised);
  ASSERT_EQ(m.init(kW, MatcherConfig{}), StereoStatus::kOk);
  EXPECT_EQ(m.match(view(img), view(img), PixelRect{5, 5, 4, 4}, small), StereoStatus::kEmptyBox);
  EXPECT_EQ(m.match(view(img), view(img), PixelRect{kW + 3, 0, kW + 6, 3}, small),
            StereoStatus::kOutsideImage);
  EXPECT_EQ(m.match(view(img), view(img), PixelRect{0, 0, 10, 10}, small),
            StereoStatus::kCapacityExceeded);
  EXPECT_EQ(m.match(GreyView{}, view(img), PixelRect{0, 0, 3, 3}, small), StereoStatus::kBadInput);
  MatcherConfig bad;
  bad.max_disparity_px = 1000;
  EXPECT_EQ(m.init(kW, bad), StereoStatus::kBadInput);
}

// A narrow ROI whose pixels match right pixels left of the ROI: the left-right check needs
// the costs of columns below roi.x0 (down to x0 − (d − 1)). They used to be left stale from
// the previous call, so such ROIs came out mostly empty and depended on what ran before.
TEST(CensusMatcher, NarrowRoiAtLargeDisparityIsDenseAndIndependentOfHistory) {
  test::Texture tex(9);
  std::vector<std::uint8_t> l;
  std::vector<std::uint8_t> r;
  test::make_pair(
      tex, kW, kH, [](int, int) { return 30.0; }, l, r);
  CensusMatcher m;
  ASSERT_EQ(m.init(kW, MatcherConfig{}), StereoStatus::kOk);
  const PixelRect roi{90, 20, 101, 40};  // 12 wide: every x − 30 lies left of x0
  std::vector<float> first(12 * 21, 0.0F);
  std::vector<float> second(12 * 21, 0.0F);
  MatchStats st;
  ASSERT_EQ(m.match(view(l), view(r), roi, DisparityView{first.data(), 12, 21, 12}, &st),
            StereoStatus::kOk);
  EXPECT_GT(st.valid, st.pixels * 9 / 10);
  for (float v : first) {
    if (v >= 0.0F) {
      EXPECT_NEAR(v, 30.0, 0.25);
    }
  }
  // Another ROI (other costs in the buffers), then the first again: bit-identical.
  std::vector<float> other(40 * 40, 0.0F);
  ASSERT_EQ(m.match(view(l), view(r), PixelRect{10, 10, 49, 49},
                    DisparityView{other.data(), 40, 40, 40}, nullptr),
            StereoStatus::kOk);
  ASSERT_EQ(m.match(view(l), view(r), roi, DisparityView{second.data(), 12, 21, 12}, nullptr),
            StereoStatus::kOk);
  EXPECT_EQ(first, second);
}

}  // namespace
}  // namespace parallax::perception
