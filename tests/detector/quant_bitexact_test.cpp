// The exported int8 file, run by the firmware engine (reference and optimised kernels), gives
// exactly the bytes of the training tool's integer (fake-quantised) torch model on every head
// tensor; BN folding preserves the float model; the file satisfies the format's rules.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "firmware/perception/detection_decoder.hpp"
#include "tools/detector/detector_tools.hpp"

namespace pd = parallax::detector;
namespace pp = parallax::perception;

namespace {

pd::DetectorConfig small_config() {
  pd::DetectorConfig c;
  c.input_width = 96;
  c.input_height = 64;
  c.widths = {8, 16, 16, 24, 32};
  c.depth = 1;
  c.head_box = 16;
  c.head_cls = 16;
  return c;
}

// Random weights plus non-trivial BN statistics so that folding matters.
pd::Detector random_detector(const pd::DetectorConfig& c, std::uint64_t seed) {
  torch::manual_seed(seed);
  pd::Detector d(c);
  torch::NoGradGuard ng;
  for (auto& u : d->convs) {
    if (!u->bn_act) continue;
    const auto n = u->bn->running_mean.size(0);
    u->bn->running_mean.copy_(torch::randn({n}) * 0.2);
    u->bn->running_var.copy_(torch::rand({n}) + 0.5);
    u->bn->weight.copy_(torch::rand({n}) + 0.5);
    u->bn->bias.copy_(torch::randn({n}) * 0.3);
  }
  d->eval();
  return d;
}

std::vector<pd::Sample> images(const pd::DetectorConfig& c, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  std::vector<pd::Sample> s(static_cast<std::size_t>(n));
  for (auto& x : s) {
    x.pixels.resize(static_cast<std::size_t>(c.input_width * c.input_height));
    const int a = u(rng), b = u(rng);
    for (int y = 0; y < c.input_height; ++y)
      for (int xx = 0; xx < c.input_width; ++xx) {
        int v = (a * xx) / c.input_width + (b * y) / c.input_height + u(rng) / 8;
        if ((xx / 16 + y / 16) % 3 == 0) v = u(rng) / 2 + 60;
        x.pixels[static_cast<std::size_t>(y * c.input_width + xx)] =
            static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
  }
  return s;
}

struct Built {
  pd::FoldedModel folded;
  pd::QuantModel q;
  std::vector<std::uint8_t> file;
};

Built build(pd::Detector& d, const std::vector<pd::Sample>& calib) {
  torch::NoGradGuard ng;
  const auto c = d->cfg;
  Built b;
  b.folded = pd::fold(d);
  pd::Calibration cal;
  std::vector<std::size_t> idx(calib.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<torch::Tensor> v, pre;
  pd::run_folded(
      b.folded,
      pd::pixels_batch(calib, idx, c.input_width, c.input_height).to(torch::kFloat64) / 255.0, v,
      &pre, torch::kFloat64);
  cal.observe(v, pre);
  b.q = pd::quantise(b.folded, cal);
  b.file = pd::export_model(b.q);
  return b;
}

TEST(DetectorExport, FoldingPreservesTheFloatModel) {
  const auto c = small_config();
  auto d = random_detector(c, 3);
  auto s = images(c, 2, 5);
  torch::NoGradGuard ng;
  const auto x =
      pd::pixels_batch(s, {0, 1}, c.input_width, c.input_height).to(torch::kFloat) / 255.0;
  const auto ref = d->forward(x);
  const auto f = pd::fold(d);
  std::vector<torch::Tensor> v;
  pd::run_folded(f, x, v, nullptr);
  const auto got = pd::folded_heads(f, v);
  for (std::size_t l = 0; l < ref.size(); ++l)
    for (int k = 0; k < 2; ++k)
      EXPECT_LT((ref[l][static_cast<std::size_t>(k)] - got[l][static_cast<std::size_t>(k)])
                    .abs()
                    .max()
                    .item<float>(),
                1e-3F);
}

TEST(DetectorExport, EngineIsBitExactWithTheIntegerTorchModel) {
  const auto c = small_config();
  for (std::uint64_t seed : {1ULL, 2ULL}) {
    auto d = random_detector(c, seed);
    const auto calib = images(c, 6, 100 + seed);
    const Built b = build(d, calib);
    pd::EngineRunner e;
    ASSERT_TRUE(e.init(b.file)) << e.error;
    ASSERT_EQ(e.model.level_count(), 3U);
    EXPECT_EQ(e.model.reg_max(), pd::kRegMax);
    EXPECT_EQ(e.model.class_count(), pd::kClasses);
    const auto test = images(c, 4, 900 + seed);  // unseen by calibration
    std::vector<std::size_t> idx{0, 1, 2, 3};
    const auto vals = pd::run_int(b.q, pd::pixels_batch(test, idx, c.input_width, c.input_height));
    for (std::size_t i = 0; i < test.size(); ++i) {
      for (auto path : {pp::KernelPath::kReference, pp::KernelPath::kOptimised}) {
        ASSERT_TRUE(e.run(test[i].pixels.data(), c.input_width, c.input_height, path)) << e.error;
        EXPECT_EQ(pd::head_mismatches(e, b.q, vals, static_cast<int>(i)), 0U) << "image " << i;
        // every intermediate tensor too (the engine's arena reuses memory, so only the heads
        // are guaranteed alive at the end; the heads depend on everything else)
      }
    }
    // the head outputs are not degenerate (calibrated ranges are used)
    const auto& box = vals[static_cast<std::size_t>(b.q.f.head[0].box_node)];
    EXPECT_GT(box.max().item<int64_t>() - box.min().item<int64_t>(), 40);
  }
}

TEST(DetectorExport, BoxAndClassTensorsHaveTheirOwnScales) {
  const auto c = small_config();
  auto d = random_detector(c, 4);
  const Built b = build(d, images(c, 4, 7));
  pp::Model m;
  ASSERT_TRUE(m.load(b.file).ok());
  for (std::size_t l = 0; l < m.level_count(); ++l) {
    const auto& lv = m.level(l);
    EXPECT_EQ(lv.stride_px, 8 << l);
    const auto& bq = m.tensor(lv.box_tensor).quant;
    const auto& cq = m.tensor(lv.class_tensor).quant;
    EXPECT_TRUE(bq.scale != cq.scale || bq.zero_point != cq.zero_point);
    EXPECT_EQ(m.tensor(lv.box_tensor).shape.channels, 4 * pd::kRegMax);
    EXPECT_EQ(m.tensor(lv.class_tensor).shape.channels, pd::kClasses);
  }
  // magic, version, CRC are the writer's; a flipped byte is refused
  std::vector<std::uint8_t> bad = b.file;
  bad[bad.size() / 2] ^= 0x40;
  pp::Model m2;
  EXPECT_FALSE(m2.load(bad).ok());
}

TEST(DetectorLoss, AssignsAndDecreasesTowardsTheTarget) {
  const auto c = small_config();
  torch::manual_seed(1);
  pd::Detector d(c);
  std::vector<pd::Sample> s = images(c, 2, 3);
  s[0].boxes = {{0, 10, 8, 40, 50}, {2, 60, 5, 80, 60}};
  s[1].boxes = {{1, 20, 20, 70, 44}};
  const auto x =
      pd::pixels_batch(s, {0, 1}, c.input_width, c.input_height).to(torch::kFloat) / 255.0;
  const auto t = pd::targets_batch(s, {0, 1});
  torch::optim::Adam opt(d->parameters(), 3e-3);
  double first = 0, last = 0;
  for (int i = 0; i < 30; ++i) {
    auto l = pd::detection_loss(d->forward(x), t, c, {});
    if (i == 0) first = l.total.item<double>();
    last = l.total.item<double>();
    EXPECT_TRUE(std::isfinite(last));
    opt.zero_grad();
    l.total.backward();
    opt.step();
  }
  EXPECT_GT(first, 0.0);
  EXPECT_LT(last, 0.7 * first);
}

}  // namespace
