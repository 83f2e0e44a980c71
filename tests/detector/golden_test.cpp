// Torch-free detector tests: the committed int8 model in the firmware engine reproduces the
// golden head bytes written by the training tool's integer reference (both kernel paths);
// the tool's float decode agrees with the firmware decoder on that model; mAP@0.5 basics.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <vector>

#include "firmware/perception/detection_decoder.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "tools/detector/detector_eval.hpp"

namespace pd = parallax::detector;
namespace pp = parallax::perception;

namespace {

std::vector<std::uint8_t> read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(DetectorGolden, CommittedModelReproducesTheTrainingToolsBytes) {
  const auto file = read_file(PARALLAX_DETECTOR_MODEL);
  const auto input = read_file(std::string(PARALLAX_DETECTOR_GOLDEN) + "/input_320x256.gray");
  const auto heads = read_file(std::string(PARALLAX_DETECTOR_GOLDEN) + "/heads.i8");
  if (file.empty() || input.empty() || heads.empty())
    GTEST_SKIP() << "no committed model / golden pair";
  pp::Model m;
  const pp::Status s = m.load(file);
  ASSERT_TRUE(s.ok()) << s.what();
  const auto& in = m.tensor(m.input_tensor()).shape;
  ASSERT_EQ(input.size(), in.elements());
  std::vector<std::uint8_t> arena(m.arena_bytes_required());
  pp::Engine e;
  ASSERT_TRUE(e.init(m, arena).ok());
  for (auto path : {pp::KernelPath::kReference, pp::KernelPath::kOptimised}) {
    ASSERT_TRUE(e.set_input(input, in.width, in.height, static_cast<std::size_t>(in.width)).ok());
    ASSERT_TRUE(e.invoke(path));
    std::size_t off = 0, bad = 0;
    for (std::size_t l = 0; l < e.level_count(); ++l) {
      const pp::HeadLevel h = e.head_level(l);
      for (const pp::TensorView* v : {&h.box, &h.cls}) {
        ASSERT_LE(off + v->shape.elements(), heads.size());
        for (std::size_t i = 0; i < v->shape.elements(); ++i)
          bad += v->data[i] != static_cast<std::int8_t>(heads[off + i]) ? 1 : 0;
        off += v->shape.elements();
      }
    }
    EXPECT_EQ(off, heads.size());
    EXPECT_EQ(bad, 0U) << (path == pp::KernelPath::kReference ? "reference" : "optimised");
    // the tool's float decode on dequantised logits agrees with the firmware decoder
    pp::DetectionDecoder dec;
    ASSERT_TRUE(dec.configure(e).ok());
    pp::Detections fw, fl;
    pp::DecodeOptions opt;
    opt.score_threshold = 0.1F;
    dec.decode(e, opt, fw);
    std::vector<std::vector<float>> store;
    std::vector<pd::FloatLevel> lv;
    for (std::size_t l = 0; l < e.level_count(); ++l) {
      const pp::HeadLevel h = e.head_level(l);
      for (const pp::TensorView* v : {&h.box, &h.cls}) {
        std::vector<float> f(v->shape.elements());
        for (std::size_t i = 0; i < f.size(); ++i)
          f[i] = v->quant.scale * static_cast<float>(v->data[i] - v->quant.zero_point);
        store.push_back(std::move(f));
      }
      lv.push_back({store[store.size() - 2].data(), store.back().data(), h.box.shape.height,
                    h.box.shape.width, h.stride_px});
    }
    pd::decode_float(lv, m.reg_max(), m.class_count(), in.width, in.height, opt, fl);
    ASSERT_EQ(fw.count, fl.count);
    ASSERT_GT(fw.count, 0U);
    for (std::size_t i = 0; i < fw.count; ++i) {
      EXPECT_EQ(fw.items[i].class_id, fl.items[i].class_id);
      EXPECT_NEAR(fw.items[i].score, fl.items[i].score, 1e-4);
      EXPECT_NEAR(fw.items[i].x0, fl.items[i].x0, 0.05);
      EXPECT_NEAR(fw.items[i].y1, fl.items[i].y1, 0.05);
    }
  }
}

pp::Detections dets(std::initializer_list<pp::Detection> d) {
  pp::Detections out;
  for (const auto& x : d)
    out.items[out.count++] = x;
  return out;
}

TEST(DetectorMap, PerfectAndImperfectDetections) {
  pd::MapAccumulator a(2);
  a.add_image(dets({{0, 0, 10, 10, 0.9F, 0}, {20, 20, 30, 30, 0.8F, 1}}),
              {{0, 0, 0, 10, 10}, {1, 20, 20, 30, 30}});
  EXPECT_DOUBLE_EQ(a.map(), 1.0);
  pd::MapAccumulator b(1);
  // a higher-scored false positive, then the true positive: AP = 0.5; a missed box halves recall
  b.add_image(dets({{50, 50, 60, 60, 0.9F, 0}, {0, 0, 10, 10, 0.8F, 0}}), {{0, 0, 0, 10, 10}});
  EXPECT_NEAR(b.map(), 0.5, 1e-12);
  pd::MapAccumulator c(1);
  c.add_image(dets({{0, 0, 10, 10, 0.8F, 0}}), {{0, 0, 0, 10, 10}, {0, 40, 40, 50, 50}});
  EXPECT_NEAR(c.map(), 0.5, 1e-12);
  // duplicates count as false positives; IoU < 0.5 does not match
  pd::MapAccumulator e(1);
  e.add_image(dets({{0, 0, 10, 10, 0.8F, 0}, {0, 0, 10, 10, 0.7F, 0}, {5, 0, 15, 10, 0.6F, 0}}),
              {{0, 0, 0, 10, 10}});
  EXPECT_NEAR(e.map(), 1.0, 1e-12);  // precision envelope at recall 1 is 1
}

TEST(DetectorMap, PrecisionAndRecallAtAnOperatingThreshold) {
  pd::MapAccumulator a(2);
  // class 0: a true positive at 0.9, a false positive at 0.5, a true positive at 0.2 (below
  // 0.25) and one box never found; class 1: a false positive at 0.3 on a class-0 box.
  a.add_image(dets({{0, 0, 10, 10, 0.9F, 0},
                    {50, 50, 60, 60, 0.5F, 0},
                    {40, 40, 50, 50, 0.3F, 1},
                    {20, 20, 30, 30, 0.2F, 0}}),
              {{0, 0, 0, 10, 10}, {0, 20, 20, 30, 30}, {0, 40, 40, 50, 50}});
  const auto p0 = a.at_threshold(0, 0.25F);
  EXPECT_EQ(p0.tp, 1);
  EXPECT_EQ(p0.fp, 1);
  EXPECT_EQ(p0.gt, 3);
  EXPECT_DOUBLE_EQ(p0.precision(), 0.5);
  EXPECT_DOUBLE_EQ(p0.recall(), 1.0 / 3.0);
  const auto all0 = a.at_threshold(0, 0.0F);
  EXPECT_EQ(all0.tp, 2);
  EXPECT_EQ(all0.fp, 1);
  const auto p1 = a.at_threshold(1, 0.25F);
  EXPECT_EQ(p1.tp, 0);
  EXPECT_EQ(p1.fp, 1);
  EXPECT_EQ(p1.gt, 0);
  EXPECT_DOUBLE_EQ(p1.precision(), 0.0);
  EXPECT_DOUBLE_EQ(a.at_threshold(1, 0.5F).precision(), 1.0);  // nothing detected
}

}  // namespace
