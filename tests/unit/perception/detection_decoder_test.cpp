// DFL decode + per-class NMS on hand-made head outputs (expected boxes worked out below),
// then on a real engine output: identical detections from both kernel paths and a CRC of
// the detections recorded here, so both platforms agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include "firmware/core/crc32.hpp"
#include "firmware/perception/detection_decoder.hpp"
#include "firmware/perception/engine.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"

namespace parallax::perception {
namespace {

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// One head level whose logits the test writes directly.
struct Head {
  int h, w, reg_max, classes, stride;
  std::vector<std::int8_t> box;
  std::vector<std::int8_t> cls;
  QuantParams box_q{1.0F, 0};  // one bin at 127, the rest at -128: softmax is one-hot
  QuantParams cls_q{0.1F, 0};
  Head(int h_, int w_, int r, int c, int s)
      : h(h_),
        w(w_),
        reg_max(r),
        classes(c),
        stride(s),
        box(sz(h_ * w_ * 4 * r), -128),
        cls(sz(h_ * w_ * c), -128) {}
  [[nodiscard]] HeadLevel level() const {
    return {{box.data(), {h, w, 4 * reg_max}, box_q}, {cls.data(), {h, w, classes}, cls_q}, stride};
  }
  std::int8_t* bins(int y, int x, int side) {
    return box.data() + sz(((y * w + x) * 4 + side) * reg_max);
  }
  // Distance `bin` (in strides) on every side listed, one-hot.
  void distances(int y, int x, std::array<int, 4> d) {
    for (int side = 0; side < 4; ++side)
      bins(y, x, side)[d[sz(side)]] = 127;
  }
  void score(int y, int x, int c, int q) {
    cls[sz((y * w + x) * classes + c)] = static_cast<std::int8_t>(q);
  }
};

float sigmoid(double z) {
  return static_cast<float>(1.0 / (1.0 + std::exp(-z)));
}

Detections run(std::vector<Head*> heads, int input_w, int input_h, DecodeOptions opt = {}) {
  std::vector<HeadLevel> levels;
  for (Head* h : heads)
    levels.push_back(h->level());
  DetectionDecoder d;
  EXPECT_TRUE(d.configure(levels, heads[0]->reg_max, input_w, input_h).ok());
  Detections out;
  d.decode(levels, opt, out);
  return out;
}

TEST(DetectionDecoder, OneHotDflGivesIntegerDistancesTimesStride) {
  Head h(4, 4, 16, 3, 8);
  h.distances(2, 1, {1, 2, 0, 1});  // cell centre (12, 20): x0 12-8, y0 20-16, x1 12, y1 20+8
  h.score(2, 1, 1, 50);
  const Detections d = run({&h}, 32, 32);
  ASSERT_EQ(d.count, 1U);
  EXPECT_FLOAT_EQ(d.items[0].x0, 4.0F);
  EXPECT_FLOAT_EQ(d.items[0].y0, 4.0F);
  EXPECT_FLOAT_EQ(d.items[0].x1, 12.0F);
  EXPECT_FLOAT_EQ(d.items[0].y1, 28.0F);
  EXPECT_EQ(d.items[0].class_id, 1);
  EXPECT_NEAR(d.items[0].score, sigmoid(5.0), 1e-6);
}

TEST(DetectionDecoder, DflIsTheExpectedBinUnderTheSoftmax) {
  Head h(8, 8, 16, 1, 8);
  // Two equal maxima at bins 2 and 4: expectation 3 strides = 24 px from centre (36, 36).
  for (int side = 0; side < 4; ++side) {
    h.bins(4, 4, side)[2] = 127;
    h.bins(4, 4, side)[4] = 127;
  }
  h.score(4, 4, 0, 40);
  // With scale ln 3, logits 127 (bin 1) and 126 (bin 0) weigh 3 : 1 -> 0.75 strides.
  h.box_q.scale = static_cast<float>(std::log(3.0));
  h.bins(1, 1, 0)[0] = 126;
  h.bins(1, 1, 0)[1] = 127;
  for (int side = 1; side < 4; ++side)
    h.bins(1, 1, side)[0] = 127;
  h.score(1, 1, 0, 30);
  const Detections d = run({&h}, 64, 64);
  ASSERT_EQ(d.count, 2U);
  EXPECT_NEAR(d.items[0].x0, 12.0F, 1e-4);
  EXPECT_NEAR(d.items[0].y1, 60.0F, 1e-4);
  EXPECT_NEAR(d.items[1].x0, 12.0F - 0.75F * 8.0F, 1e-4);  // centre 12
  EXPECT_NEAR(d.items[1].y0, 12.0F, 1e-4);
}

TEST(DetectionDecoder, ScoreThresholdAndBestClass) {
  Head h(4, 4, 16, 3, 8);
  h.distances(0, 0, {0, 0, 1, 1});
  h.score(0, 0, 2, -5);  // sigmoid(-0.5) = 0.38
  h.distances(3, 3, {1, 1, 0, 0});
  h.score(3, 3, 0, 3);
  h.score(3, 3, 2, 5);  // best class 2: sigmoid(0.5) = 0.62
  DecodeOptions opt;
  opt.score_threshold = 0.5F;
  const Detections d = run({&h}, 32, 32, opt);
  ASSERT_EQ(d.count, 1U);
  EXPECT_EQ(d.candidates, 1U);
  EXPECT_EQ(d.items[0].class_id, 2);
  EXPECT_NEAR(d.items[0].score, sigmoid(0.5), 1e-6);
}

TEST(DetectionDecoder, NmsIsPerClass) {
  Head h(8, 8, 16, 2, 8);
  // Cells (4,4) and (4,5): 48x48 boxes 8 px apart, IoU 40/56 = 0.71.
  h.distances(4, 4, {3, 3, 3, 3});
  h.distances(4, 5, {3, 3, 3, 3});
  h.score(4, 4, 0, 60);
  h.score(4, 5, 0, 50);
  Detections d = run({&h}, 64, 64);
  ASSERT_EQ(d.count, 1U);
  EXPECT_NEAR(d.items[0].score, sigmoid(6.0), 1e-6);
  h.score(4, 5, 0, -128);
  h.score(4, 5, 1, 50);  // the same box as another class survives
  d = run({&h}, 64, 64);
  ASSERT_EQ(d.count, 2U);
  EXPECT_EQ(d.items[0].class_id, 0);
  EXPECT_EQ(d.items[1].class_id, 1);
  DecodeOptions loose;
  loose.iou_threshold = 0.8F;  // 0.71 is below: both kept even in one class
  h.score(4, 5, 0, 50);
  h.score(4, 5, 1, -128);
  EXPECT_EQ(run({&h}, 64, 64, loose).count, 2U);
}

TEST(DetectionDecoder, AtMostMaxDetectionsBestFirst) {
  Head h(8, 8, 16, 1, 8);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      for (int side = 0; side < 4; ++side) {  // 0.5 strides each way: cells just touch
        h.bins(y, x, side)[0] = 127;
        h.bins(y, x, side)[1] = 127;
      }
      h.score(y, x, 0, -60 + y * 8 + x);
    }
  }
  DecodeOptions opt;
  opt.score_threshold = 0.001F;
  const Detections d = run({&h}, 64, 64, opt);
  EXPECT_EQ(d.candidates, 64U);
  ASSERT_EQ(d.count, kMaxDetections);
  for (std::size_t k = 0; k < d.count; ++k) {
    EXPECT_NEAR(d.items[k].score, sigmoid(0.1 * (3 - static_cast<int>(k))), 1e-6) << k;
  }
  opt.max_detections = 5;
  EXPECT_EQ(run({&h}, 64, 64, opt).count, 5U);
}

TEST(DetectionDecoder, EqualScoresAreOrderedByAnchorAcrossLevels) {
  Head p3(4, 4, 16, 1, 8);
  Head p4(2, 2, 16, 1, 16);
  p4.distances(1, 1, {0, 0, 1, 1});  // centre (24, 24): box [24, 24, 32, 32] after clipping
  p4.score(1, 1, 0, 20);
  p3.distances(0, 3, {0, 0, 0, 0});
  p3.score(0, 3, 0, 20);
  p3.distances(0, 1, {0, 0, 0, 0});
  p3.score(0, 1, 0, 20);
  const Detections d = run({&p3, &p4}, 32, 32);
  ASSERT_EQ(d.count, 3U);
  EXPECT_FLOAT_EQ(d.items[0].x0, 12.0F);  // p3 cell (0,1), anchor 1
  EXPECT_FLOAT_EQ(d.items[1].x0, 28.0F);  // p3 cell (0,3), anchor 3
  EXPECT_FLOAT_EQ(d.items[2].x0, 24.0F);  // p4 cell (1,1), anchor 16 + 3
  EXPECT_FLOAT_EQ(d.items[2].x1, 32.0F);
}

TEST(DetectionDecoder, BoxesAreClippedToTheImage) {
  Head h(4, 4, 16, 1, 8);
  h.distances(0, 0, {3, 3, 15, 15});
  h.score(0, 0, 0, 30);
  const Detections d = run({&h}, 32, 32);
  ASSERT_EQ(d.count, 1U);
  EXPECT_EQ(d.items[0].x0, 0.0F);
  EXPECT_EQ(d.items[0].y0, 0.0F);
  EXPECT_EQ(d.items[0].x1, 32.0F);
  EXPECT_EQ(d.items[0].y1, 32.0F);
}

TEST(DetectionDecoder, CandidateCapacityKeepsTheBest) {
  Head h(32, 32, 1, 1, 1);  // reg_max 1: zero-size boxes never suppress each other
  std::vector<int> qs;
  for (int i = 0; i < 32 * 32; ++i) {
    const int q = (i * 37) % 140 - 20;  // [-20, 119]
    qs.push_back(q);
    h.score(i / 32, i % 32, 0, q);
  }
  std::sort(qs.rbegin(), qs.rend());
  DecodeOptions opt;
  opt.score_threshold = 0.01F;  // every cell passes
  const Detections d = run({&h}, 32, 32, opt);
  EXPECT_EQ(d.candidates, 1024U);
  EXPECT_EQ(d.candidates_dropped, 1024U - kMaxCandidates);
  ASSERT_EQ(d.count, kMaxDetections);
  for (std::size_t k = 0; k < d.count; ++k)
    EXPECT_NEAR(d.items[k].score, sigmoid(0.1 * qs[k]), 1e-6) << k;
}

TEST(DetectionDecoder, ConfigureRefusesInconsistentLevels) {
  Head h(4, 4, 16, 3, 8);
  const HeadLevel l = h.level();
  DetectionDecoder d;
  EXPECT_EQ(d.configure(std::span(&l, 1), 8, 32, 32).code, StatusCode::kBadOutputs);
  EXPECT_EQ(d.configure({}, 16, 32, 32).code, StatusCode::kBadOutputs);
  EXPECT_TRUE(d.configure(std::span(&l, 1), 16, 32, 32).ok());
}

// Field-wise, so struct padding never enters the comparison.
std::uint32_t detections_crc(const Detections& d) {
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < d.count; ++i) {
    const Detection& x = d.items[i];
    for (const float v : {x.x0, x.y0, x.x1, x.y1, x.score}) {
      std::uint8_t b[4];
      std::memcpy(b, &v, 4);
      bytes.insert(bytes.end(), b, b + 4);
    }
    bytes.push_back(x.class_id);
  }
  return core::crc32_ieee(bytes);
}

TEST(DetectionDecoder, EngineOutputDecodesIdenticallyOnBothPathsAndPlatforms) {
  const testing::SyntheticDetectorConfig cfg{
      .input_width = 64, .input_height = 64, .widths = {6, 10, 18, 22, 30}};
  const auto file = testing::build_synthetic_detector(cfg);
  const auto image = testing::synthetic_image(64, 64, 77);
  Model m;
  ASSERT_TRUE(m.load(file).ok());
  std::vector<std::uint8_t> arena(m.arena_bytes_required());
  Engine e;
  ASSERT_TRUE(e.init(m, arena).ok());
  DetectionDecoder dec;
  ASSERT_TRUE(dec.configure(e).ok());
  std::uint32_t crc[2] = {};
  for (const KernelPath path : {KernelPath::kReference, KernelPath::kOptimised}) {
    ASSERT_TRUE(e.set_input(image, 64, 64, 64).ok());
    ASSERT_TRUE(e.invoke(path));
    Detections d;
    dec.decode(e, DecodeOptions{}, d);
    ASSERT_GT(d.count, 0U);
    for (std::size_t k = 0; k < d.count; ++k) {
      EXPECT_LE(d.items[k].x0, d.items[k].x1);
      EXPECT_LE(d.items[k].y1, 64.0F);
      if (k > 0) {
        EXPECT_GE(d.items[k - 1].score, d.items[k].score);
      }
    }
    crc[path == KernelPath::kOptimised ? 1 : 0] = detections_crc(d);
  }
  EXPECT_EQ(crc[0], crc[1]);
  EXPECT_EQ(crc[0], 0x5FAE8019U) << std::hex << crc[0];  // recorded on x86-64
}

}  // namespace
}  // namespace parallax::perception
