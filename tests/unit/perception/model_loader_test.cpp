// The loader refuses every kind of broken file with the right status and a message that
// names the problem, and never crashes: truncation, wrong magic/version, bad CRC, header
// inconsistencies, capacity overruns, bad tensors (zero/NaN scales, zero points), bad
// layers (indices, execution order, shapes, fields), bad parameter arrays, bad head.
// Structural corruptions are re-sealed with a fresh CRC so the later checks are reached.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/model_writer.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"

namespace parallax::perception {
namespace {

namespace f = format;

void put16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  put32(p, bits);
}

// Field access into a serialised model, by the format's own offsets.
struct Bytes {
  std::vector<std::uint8_t> b;
  std::size_t count(std::size_t field) const { return f::read_u16(b.data() + field); }
  std::uint8_t* tensor(std::size_t i) {
    return b.data() + f::tensor_table_offset() + i * f::kTensorRecordBytes;
  }
  std::uint8_t* layer(std::size_t i) {
    return b.data() + f::layer_table_offset(count(f::header::kTensorCount)) +
           i * f::kLayerRecordBytes;
  }
  std::uint8_t* level(std::size_t i) {
    return b.data() +
           f::level_table_offset(count(f::header::kTensorCount), count(f::header::kLayerCount)) +
           i * f::kLevelRecordBytes;
  }
  std::uint8_t* blob() {
    return b.data() + f::blob_offset(count(f::header::kTensorCount), count(f::header::kLayerCount),
                                     count(f::header::kLevelCount));
  }
  std::uint8_t* param(std::size_t layer_index, std::size_t offset_field) {
    return blob() + f::read_u32(layer(layer_index) + offset_field);
  }
};

class ModelLoader : public ::testing::Test {
 protected:
  void SetUp() override {
    good_.b = testing::build_synthetic_detector(
        {.input_width = 32, .input_height = 32, .widths = {8, 8, 8, 8, 8}});
    ASSERT_TRUE(model_.load(good_.b).ok()) << model_.load(good_.b).what();
  }
  // First layer with this op in the valid model.
  std::size_t first(Op op) const {
    for (std::size_t i = 0; i < model_.layer_count(); ++i) {
      if (model_.layer(i).op == op) return i;
    }
    ADD_FAILURE() << "no " << op_name(op);
    return 0;
  }
  void expect_refused(const std::function<void(Bytes&)>& mutate, bool reseal, StatusCode code,
                      const std::string& substring) {
    Bytes bad = good_;
    mutate(bad);
    if (reseal) refresh_crc(bad.b);
    Model m;
    const Status s = m.load(bad.b);
    EXPECT_EQ(s.code, code) << to_string(s.code) << ": " << s.what();
    EXPECT_NE(std::string(s.what()).find(substring), std::string::npos) << "message: " << s.what();
    EXPECT_FALSE(m.loaded());
  }

  Bytes good_;
  Model model_;
};

TEST_F(ModelLoader, AcceptsTheValidFile) {
  EXPECT_TRUE(model_.loaded());
  EXPECT_EQ(model_.level_count(), 3U);
  EXPECT_EQ(model_.reg_max(), 16);
  EXPECT_EQ(model_.class_count(), 3);
  EXPECT_GT(model_.arena_bytes_required(), 0U);
}

TEST_F(ModelLoader, RefusesTruncatedFiles) {
  Model m;
  EXPECT_EQ(m.load({}).code, StatusCode::kTruncated);
  EXPECT_EQ(m.load(std::span(good_.b).first(20)).code, StatusCode::kTruncated);
  const Status s = m.load(std::span(good_.b).first(good_.b.size() - 1));
  EXPECT_EQ(s.code, StatusCode::kTruncated);
  EXPECT_NE(std::string(s.what()).find("truncated"), std::string::npos);
  for (std::size_t n = 0; n < good_.b.size(); n += 97)
    EXPECT_FALSE(m.load(std::span(good_.b).first(n)).ok()) << n;
}

TEST_F(ModelLoader, RefusesTrailingBytes) {
  expect_refused([](Bytes& x) { x.b.push_back(0); }, false, StatusCode::kBadHeader, "trailing");
}

TEST_F(ModelLoader, RefusesWrongMagicVersionAndHeaderSize) {
  expect_refused([](Bytes& x) { x.b[3] = '9'; }, false, StatusCode::kBadMagic,
                 "not a Parallax int8 model");
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kVersion, 2); }, true,
                 StatusCode::kUnsupportedVersion, "version 2");
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kHeaderBytes, 40); }, true,
                 StatusCode::kBadHeader, "header size 40");
  expect_refused([](Bytes& x) { put32(x.b.data() + f::header::kReserved, 1); }, true,
                 StatusCode::kBadHeader, "reserved");
}

TEST_F(ModelLoader, RefusesACorruptByteByCrc) {
  expect_refused([](Bytes& x) { x.blob()[5] ^= 0x10; }, false, StatusCode::kBadCrc,
                 "CRC-32 mismatch");
  expect_refused([](Bytes& x) { x.b[x.b.size() - 1] ^= 0x01; }, false, StatusCode::kBadCrc,
                 "CRC-32");
}

TEST_F(ModelLoader, EveryCorruptedByteIsRefused) {
  for (std::size_t pos = 0; pos < good_.b.size(); pos += 41) {
    Bytes bad = good_;
    bad.b[pos] ^= 0x5A;
    Model m;
    EXPECT_FALSE(m.load(bad.b).ok()) << "byte " << pos;
  }
}

TEST_F(ModelLoader, ResealedRandomCorruptionNeverCrashes) {
  // With a valid CRC a flipped byte may still be a valid model (e.g. a weight); then it
  // must also run. Under ASan this is also a memory-safety check of loader and kernels.
  std::vector<std::uint8_t> arena;
  int accepted = 0;
  for (std::size_t pos = 0; pos + f::kCrcBytes < good_.b.size(); pos += 211) {
    Bytes bad = good_;
    bad.b[pos] ^= 0xA5;
    refresh_crc(bad.b);
    Model m;
    if (!m.load(bad.b).ok()) continue;
    ++accepted;
    arena.resize(m.arena_bytes_required());
    Engine e;
    ASSERT_TRUE(e.init(m, arena).ok());
    const Shape in = m.tensor(m.input_tensor()).shape;
    const std::vector<std::uint8_t> image(in.elements(), 99);
    for (const KernelPath path : {KernelPath::kReference, KernelPath::kOptimised}) {
      ASSERT_TRUE(e.set_input(image, in.width, in.height, static_cast<std::size_t>(in.width)).ok());
      EXPECT_TRUE(e.invoke(path));
    }
  }
  EXPECT_GT(accepted, 0);
}

TEST_F(ModelLoader, RefusesCountsBeyondCapacities) {
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kLayerCount, 0); }, true,
                 StatusCode::kBadHeader, "must be >= 1");
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kRegMax, 0); }, true,
                 StatusCode::kCapacityExceeded, "reg_max 0");
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kClassCount, 17); }, true,
                 StatusCode::kCapacityExceeded, "class_count 17");
  ModelWriter w;
  for (std::size_t i = 0; i <= kMaxTensors; ++i)
    w.add_tensor({1, 1, 1}, {1.0F, -128});
  w.add_layer({});
  w.add_level(0, 1, 1);
  Model m;
  const Status s = m.load(w.serialize());
  EXPECT_EQ(s.code, StatusCode::kCapacityExceeded);
  EXPECT_NE(std::string(s.what()).find("161 tensors"), std::string::npos) << s.what();
}

TEST_F(ModelLoader, RefusesInconsistentSectionSizes) {
  expect_refused([](Bytes& x) { put32(x.b.data() + f::header::kBlobBytes, 8); }, true,
                 StatusCode::kBadHeader, "sections end");
  expect_refused([](Bytes& x) { put16(x.b.data() + f::header::kInputTensor, 999); }, true,
                 StatusCode::kBadHeader, "input tensor 999");
}

TEST_F(ModelLoader, RefusesBadTensors) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const float bad_scale : {0.0F, -1.0F, nan, inf}) {
    expect_refused([&](Bytes& x) { put_f32(x.tensor(3) + f::tensor::kScale, bad_scale); }, true,
                   StatusCode::kBadTensor, "tensor 3: scale");
  }
  expect_refused([](Bytes& x) { put16(x.tensor(2) + f::tensor::kZeroPoint, 200); }, true,
                 StatusCode::kBadTensor, "zero point 200");
  expect_refused([](Bytes& x) { put16(x.tensor(2) + f::tensor::kHeight, 0); }, true,
                 StatusCode::kBadTensor, "each dimension");
  expect_refused([](Bytes& x) { put32(x.tensor(2) + f::tensor::kReserved, 7); }, true,
                 StatusCode::kBadTensor, "reserved");
  const std::size_t in = model_.input_tensor();
  expect_refused([&](Bytes& x) { put16(x.tensor(in) + f::tensor::kChannels, 3); }, true,
                 StatusCode::kBadTensor, "1 channel");
  expect_refused([&](Bytes& x) { put16(x.tensor(in) + f::tensor::kZeroPoint, 0); }, true,
                 StatusCode::kBadTensor, "zero point -128");
}

TEST_F(ModelLoader, RefusesBadLayerIndicesAndOrder) {
  const std::size_t t = model_.tensor_count();
  expect_refused([](Bytes& x) { x.layer(4)[f::layer::kOp] = 99; }, true, StatusCode::kBadLayer,
                 "unknown op 99");
  expect_refused(
      [&](Bytes& x) { put16(x.layer(4) + f::layer::kInputs, static_cast<std::uint32_t>(t + 5)); },
      true, StatusCode::kBadLayer, "out of range");
  expect_refused(
      [&](Bytes& x) { put16(x.layer(4) + f::layer::kOutputs, static_cast<std::uint32_t>(t)); },
      true, StatusCode::kBadLayer, "out of range");
  // Layer 1 reads the output of the last layer: not produced yet.
  const std::uint16_t late = model_.layer(model_.layer_count() - 1).outputs[0];
  expect_refused([&](Bytes& x) { put16(x.layer(1) + f::layer::kInputs, late); }, true,
                 StatusCode::kBadLayer, "used before any layer produces it");
  // Layer 2 writes the input tensor (already "produced").
  expect_refused([&](Bytes& x) { put16(x.layer(2) + f::layer::kOutputs, model_.input_tensor()); },
                 true, StatusCode::kBadLayer, "already");
  expect_refused([](Bytes& x) { put16(x.layer(0) + f::layer::kInputs + 2, 0); }, true,
                 StatusCode::kBadLayer, "unused input slot 1");
  expect_refused([](Bytes& x) { x.layer(0)[f::layer::kInputCount] = 2; }, true,
                 StatusCode::kBadLayer, "2 inputs");
  expect_refused([](Bytes& x) { x.layer(0)[f::layer::kReserved52 + 3] = 1; }, true,
                 StatusCode::kBadLayer, "reserved");
}

TEST_F(ModelLoader, RefusesInconsistentShapesAndFields) {
  const std::size_t conv = first(Op::kConv2d);
  const std::size_t concat = first(Op::kConcat);
  const std::size_t pool = first(Op::kMaxPool);
  const std::size_t split = first(Op::kSplit);
  const std::uint16_t conv_out = model_.layer(conv).outputs[0];
  expect_refused([&](Bytes& x) { put16(x.tensor(conv_out) + f::tensor::kHeight, 7); }, true,
                 StatusCode::kBadLayer, "output size");
  expect_refused([&](Bytes& x) { x.layer(conv)[f::layer::kKernel] = 9; }, true,
                 StatusCode::kBadLayer, "kernel 9");
  expect_refused([&](Bytes& x) { x.layer(conv)[f::layer::kPad] = 3; }, true, StatusCode::kBadLayer,
                 "pad 3");
  const std::uint16_t cat_out = model_.layer(concat).outputs[0];
  expect_refused([&](Bytes& x) { put16(x.tensor(cat_out) + f::tensor::kChannels, 5); }, true,
                 StatusCode::kBadLayer, "sum of the inputs");
  const std::uint16_t pool_out = model_.layer(pool).outputs[0];
  expect_refused([&](Bytes& x) { put_f32(x.tensor(pool_out) + f::tensor::kScale, 0.5F); }, true,
                 StatusCode::kBadLayer, "share the input's scale");
  const std::uint16_t split_out = model_.layer(split).outputs[1];
  expect_refused([&](Bytes& x) { put16(x.tensor(split_out) + f::tensor::kZeroPoint, 3); }, true,
                 StatusCode::kBadLayer, "split outputs must share");
  expect_refused([&](Bytes& x) { x.layer(pool)[f::layer::kFlags] = f::layer::kFlagTable; }, true,
                 StatusCode::kBadLayer, "flags 0x01");
  expect_refused([&](Bytes& x) { x.layer(conv)[f::layer::kFlags] = 0x03; }, true,
                 StatusCode::kBadLayer, "flags 0x03");
}

TEST_F(ModelLoader, RefusesBadParameterArrays) {
  const std::size_t conv = first(Op::kConv2d);
  const std::size_t pool = first(Op::kMaxPool);
  expect_refused([&](Bytes& x) { put32(x.layer(conv) + f::layer::kWeightsOffset, 0xFFFFFF00U); },
                 true, StatusCode::kBadBlobReference, "weights array");
  expect_refused(
      [&](Bytes& x) {
        put32(x.layer(conv) + f::layer::kBiasOffset,
              f::read_u32(x.layer(conv) + f::layer::kBiasOffset) + 2);
      },
      true, StatusCode::kBadBlobReference, "4-byte aligned");
  expect_refused([&](Bytes& x) { put32(x.layer(pool) + f::layer::kWeightsOffset, 16); }, true,
                 StatusCode::kBadBlobReference, "unused");
  expect_refused([&](Bytes& x) { x.param(conv, f::layer::kShiftOffset)[0] = 0; }, true,
                 StatusCode::kBadQuantisation, "shift 0 is 0");
  expect_refused([&](Bytes& x) { x.param(conv, f::layer::kShiftOffset)[1] = 63; }, true,
                 StatusCode::kBadQuantisation, "shift 1 is 63");
  expect_refused(
      [&](Bytes& x) { put32(x.param(conv, f::layer::kMultiplierOffset) + 4, 0x80000000U); }, true,
      StatusCode::kBadQuantisation, "multiplier 1");
  expect_refused([&](Bytes& x) { put32(x.param(conv, f::layer::kBiasOffset), (1U << 30) + 1U); },
                 true, StatusCode::kBadQuantisation, "bias 0");
  // The last layer (class logits conv) has no table: its requant zero point must be the output's.
  const std::size_t last = model_.layer_count() - 1;
  expect_refused([&](Bytes& x) { put16(x.layer(last) + f::layer::kRequantZeroPoint, 5); }, true,
                 StatusCode::kBadQuantisation, "requant zero point 5");
}

TEST_F(ModelLoader, RefusesABadHead) {
  const std::size_t t = model_.tensor_count();
  expect_refused(
      [&](Bytes& x) { put16(x.level(0) + f::level::kBoxTensor, static_cast<std::uint32_t>(t)); },
      true, StatusCode::kBadOutputs, "head level 0");
  expect_refused([](Bytes& x) { put16(x.level(1) + f::level::kStride, 8); }, true,
                 StatusCode::kBadOutputs, "do not cover");
  expect_refused(
      [](Bytes& x) { put16(x.level(2) + f::level::kClassTensor, f::read_u16(x.level(2))); }, true,
      StatusCode::kBadOutputs, "head level 2");
  // Pointing the box output at the class tensor of the same level: channel count is wrong.
  expect_refused(
      [](Bytes& x) { put16(x.level(0) + f::level::kBoxTensor, f::read_u16(x.level(1) + 2)); }, true,
      StatusCode::kBadOutputs, "channels");
}

TEST_F(ModelLoader, RefusesATensorNoLayerProduces) {
  ModelWriter w;
  const std::uint16_t in = w.add_tensor({4, 4, 1}, {1.0F / 255, -128});
  const std::uint16_t box = w.add_tensor({1, 1, 4}, {0.1F, 0});
  const std::uint16_t cls = w.add_tensor({1, 1, 1}, {0.1F, 0});
  w.add_tensor({1, 1, 1}, {0.1F, 0});  // dangling
  w.set_input(in);
  w.set_head(1, 1);
  const std::vector<std::int8_t> wb(4 * 16, 1);
  const std::vector<std::int8_t> wc(16, 1);
  const std::vector<std::int32_t> b4(4, 0);
  const std::vector<std::int32_t> b1(1, 0);
  const std::vector<FixedMultiplier> m4(4, quantize_multiplier(0.01));
  const std::vector<FixedMultiplier> m1(1, quantize_multiplier(0.01));
  w.add_conv(in, box, 4, 4, 0, wb, b4, m4, 0, {});
  w.add_conv(in, cls, 4, 4, 0, wc, b1, m1, 0, {});
  w.add_level(box, cls, 4);
  Model m;
  const Status s = m.load(w.serialize());
  EXPECT_EQ(s.code, StatusCode::kBadLayer);
  EXPECT_NE(std::string(s.what()).find("tensor 3 is neither the input nor produced"),
            std::string::npos)
      << s.what();
}

TEST_F(ModelLoader, EngineRefusesAnArenaTooSmallAndAModelNotLoaded) {
  std::vector<std::uint8_t> arena(model_.arena_bytes_required() - 1);
  Engine e;
  const Status s = e.init(model_, arena);
  EXPECT_EQ(s.code, StatusCode::kArenaTooSmall);
  EXPECT_NE(std::string(s.what()).find("needs " + std::to_string(model_.arena_bytes_required())),
            std::string::npos)
      << s.what();
  EXPECT_FALSE(e.ready());
  EXPECT_FALSE(e.invoke(KernelPath::kReference));
  Model empty;
  EXPECT_EQ(e.init(empty, arena).code, StatusCode::kNotReady);
}

}  // namespace
}  // namespace parallax::perception
