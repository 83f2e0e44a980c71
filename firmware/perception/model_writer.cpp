#include "firmware/perception/model_writer.hpp"

#include <cmath>
#include <cstring>

#include "firmware/core/crc32.hpp"
#include "firmware/perception/portable_exp.hpp"

namespace parallax::perception {
namespace {

namespace f = format;

void put_u16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFFU);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
}
void put_i16(std::uint8_t* p, std::int32_t v) {
  put_u16(p, static_cast<std::uint32_t>(v) & 0xFFFFU);
}

std::vector<std::uint8_t> shift_bytes(std::span<const FixedMultiplier> requant) {
  std::vector<std::uint8_t> s;
  for (const auto& r : requant)
    s.push_back(static_cast<std::uint8_t>(r.shift));
  return s;
}
std::vector<std::int32_t> multipliers(std::span<const FixedMultiplier> requant) {
  std::vector<std::int32_t> m;
  for (const auto& r : requant)
    m.push_back(r.multiplier);
  return m;
}

}  // namespace

FixedMultiplier quantize_multiplier(double real) {
  if (!(real > 0.0)) return {0, 1};
  int exponent = 0;
  const double mantissa = std::frexp(real, &exponent);  // real = mantissa * 2^exponent
  auto m = static_cast<std::int64_t>(std::llround(mantissa * 2147483648.0));
  if (m == (std::int64_t{1} << 31)) {
    m /= 2;
    ++exponent;
  }
  int shift = 31 - exponent;
  if (shift < 1) return {0x7FFFFFFF, 1};  // >= 2^30: beyond the format; saturate
  if (shift > 62) {                       // tiny: keep shift 62, fewer mantissa bits
    return {static_cast<std::int32_t>(std::llround(std::ldexp(real, 62))), 62};
  }
  return {static_cast<std::int32_t>(m), shift};
}

std::array<std::int32_t, 2> quantize_multiplier_pair(double real_a, double real_b, int& shift) {
  const FixedMultiplier big = quantize_multiplier(real_a > real_b ? real_a : real_b);
  shift = big.shift;
  auto q = [&](double r) { return static_cast<std::int32_t>(std::llround(std::ldexp(r, shift))); };
  return {q(real_a), q(real_b)};
}

// portable_exp: the same table bytes on every platform (tests compare files across them).
double silu(double x) {
  return x / (1.0 + portable_exp(-x));
}

std::array<std::int8_t, 256> make_activation_table(const std::function<double(double)>& fn,
                                                   QuantParams in, QuantParams out) {
  std::array<std::int8_t, 256> t{};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int q = static_cast<int>(i) - 128;
    const double y = fn(static_cast<double>(in.scale) * (q - in.zero_point));
    const double v = std::round(y / static_cast<double>(out.scale)) + out.zero_point;
    t[i] = static_cast<std::int8_t>(v < -128 ? -128 : (v > 127 ? 127 : v));
  }
  return t;
}

void refresh_crc(std::vector<std::uint8_t>& file) {
  if (file.size() < f::kCrcBytes) return;
  const std::size_t n = file.size() - f::kCrcBytes;
  put_u32(file.data() + n, core::crc32_ieee(std::span(file.data(), n)));
}

std::uint16_t ModelWriter::add_tensor(Shape shape, QuantParams quant) {
  tensors_.push_back({shape, quant});
  return static_cast<std::uint16_t>(tensors_.size() - 1);
}

void ModelWriter::set_head(int reg_max, int class_count) {
  reg_max_ = reg_max;
  class_count_ = class_count;
}

void ModelWriter::add_level(std::uint16_t box_tensor, std::uint16_t class_tensor, int stride_px) {
  levels_.push_back({box_tensor, class_tensor, static_cast<std::uint16_t>(stride_px)});
}

std::uint32_t ModelWriter::add_bytes(std::span<const std::uint8_t> bytes, std::size_t align) {
  while (blob_.size() % align != 0)
    blob_.push_back(0);
  const auto offset = static_cast<std::uint32_t>(blob_.size());
  blob_.insert(blob_.end(), bytes.begin(), bytes.end());
  return offset;
}

std::uint32_t ModelWriter::add_i8(std::span<const std::int8_t> values) {
  return add_bytes(std::span(reinterpret_cast<const std::uint8_t*>(values.data()), values.size()),
                   1);
}

std::uint32_t ModelWriter::add_i32(std::span<const std::int32_t> values) {
  std::vector<std::uint8_t> le(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i)
    put_u32(le.data() + 4 * i, static_cast<std::uint32_t>(values[i]));
  return add_bytes(le, 4);
}

void ModelWriter::add_conv(std::uint16_t in, std::uint16_t out, int kernel, int stride, int pad,
                           std::span<const std::int8_t> weights, std::span<const std::int32_t> bias,
                           std::span<const FixedMultiplier> requant,
                           std::int32_t requant_zero_point, std::span<const std::int8_t> table) {
  Layer l;
  l.op = f::Op::kConv2d;
  l.inputs = {in};
  l.outputs = {out};
  l.kernel = static_cast<std::uint8_t>(kernel);
  l.stride = static_cast<std::uint8_t>(stride);
  l.pad = static_cast<std::uint8_t>(pad);
  l.requant_zero_point = static_cast<std::int16_t>(requant_zero_point);
  l.weights_offset = add_i8(weights);
  l.bias_offset = add_i32(bias);
  l.multiplier_offset = add_i32(multipliers(requant));
  l.shift_offset = add_bytes(shift_bytes(requant), 1);
  if (!table.empty()) {
    l.flags = f::layer::kFlagTable;
    l.table_offset = add_i8(table);
  }
  add_layer(l);
}

void ModelWriter::add_max_pool(std::uint16_t in, std::uint16_t out, int kernel, int stride,
                               int pad) {
  Layer l;
  l.op = f::Op::kMaxPool;
  l.inputs = {in};
  l.outputs = {out};
  l.kernel = static_cast<std::uint8_t>(kernel);
  l.stride = static_cast<std::uint8_t>(stride);
  l.pad = static_cast<std::uint8_t>(pad);
  add_layer(l);
}

void ModelWriter::add_upsample(std::uint16_t in, std::uint16_t out, int factor) {
  Layer l;
  l.op = f::Op::kUpsampleNearest;
  l.inputs = {in};
  l.outputs = {out};
  l.stride = static_cast<std::uint8_t>(factor);
  add_layer(l);
}

void ModelWriter::add_concat(std::span<const std::uint16_t> inputs, std::uint16_t out,
                             std::span<const FixedMultiplier> requant) {
  Layer l;
  l.op = f::Op::kConcat;
  l.inputs.assign(inputs.begin(), inputs.end());
  l.outputs = {out};
  l.requant_zero_point = static_cast<std::int16_t>(tensors_[out].quant.zero_point);
  l.multiplier_offset = add_i32(multipliers(requant));
  l.shift_offset = add_bytes(shift_bytes(requant), 1);
  add_layer(l);
}

void ModelWriter::add_split(std::uint16_t in, std::span<const std::uint16_t> outputs) {
  Layer l;
  l.op = f::Op::kSplit;
  l.inputs = {in};
  l.outputs.assign(outputs.begin(), outputs.end());
  add_layer(l);
}

void ModelWriter::add_add(std::uint16_t a, std::uint16_t b, std::uint16_t out,
                          std::int32_t a_multiplier, std::int32_t b_multiplier, int shift,
                          std::int32_t requant_zero_point, std::span<const std::int8_t> table) {
  Layer l;
  l.op = f::Op::kAdd;
  l.inputs = {a, b};
  l.outputs = {out};
  l.requant_zero_point = static_cast<std::int16_t>(requant_zero_point);
  const std::array<std::int32_t, 2> m{a_multiplier, b_multiplier};
  l.multiplier_offset = add_i32(m);
  const std::array<std::uint8_t, 1> s{static_cast<std::uint8_t>(shift)};
  l.shift_offset = add_bytes(s, 1);
  if (!table.empty()) {
    l.flags = f::layer::kFlagTable;
    l.table_offset = add_i8(table);
  }
  add_layer(l);
}

void ModelWriter::add_table(std::uint16_t in, std::uint16_t out,
                            std::span<const std::int8_t> table) {
  Layer l;
  l.op = f::Op::kTable;
  l.flags = f::layer::kFlagTable;
  l.inputs = {in};
  l.outputs = {out};
  l.table_offset = add_i8(table);
  add_layer(l);
}

std::vector<std::uint8_t> ModelWriter::serialize() const {
  const std::size_t t = tensors_.size();
  const std::size_t l = layers_.size();
  const std::size_t v = levels_.size();
  const std::size_t blob_at = f::blob_offset(t, l, v);
  std::vector<std::uint8_t> out(blob_at + blob_.size() + f::kCrcBytes, 0);
  std::uint8_t* d = out.data();
  std::memcpy(d + f::header::kMagic, f::kMagic, 4);
  put_u16(d + f::header::kVersion, f::kVersion);
  put_u16(d + f::header::kHeaderBytes, f::kHeaderBytes);
  put_u32(d + f::header::kFileBytes, static_cast<std::uint32_t>(out.size()));
  put_u16(d + f::header::kTensorCount, static_cast<std::uint32_t>(t));
  put_u16(d + f::header::kLayerCount, static_cast<std::uint32_t>(l));
  put_u16(d + f::header::kLevelCount, static_cast<std::uint32_t>(v));
  put_u16(d + f::header::kInputTensor, input_);
  put_u16(d + f::header::kRegMax, static_cast<std::uint32_t>(reg_max_));
  put_u16(d + f::header::kClassCount, static_cast<std::uint32_t>(class_count_));
  put_u32(d + f::header::kBlobBytes, static_cast<std::uint32_t>(blob_.size()));

  for (std::size_t i = 0; i < t; ++i) {
    std::uint8_t* r = d + f::tensor_table_offset() + i * f::kTensorRecordBytes;
    put_u16(r + f::tensor::kHeight, static_cast<std::uint32_t>(tensors_[i].shape.height));
    put_u16(r + f::tensor::kWidth, static_cast<std::uint32_t>(tensors_[i].shape.width));
    put_u16(r + f::tensor::kChannels, static_cast<std::uint32_t>(tensors_[i].shape.channels));
    put_i16(r + f::tensor::kZeroPoint, tensors_[i].quant.zero_point);
    std::uint32_t bits = 0;
    std::memcpy(&bits, &tensors_[i].quant.scale, 4);
    put_u32(r + f::tensor::kScale, bits);
  }
  for (std::size_t i = 0; i < l; ++i) {
    const Layer& x = layers_[i];
    std::uint8_t* r = d + f::layer_table_offset(t) + i * f::kLayerRecordBytes;
    r[f::layer::kOp] = static_cast<std::uint8_t>(x.op);
    r[f::layer::kFlags] = x.flags;
    r[f::layer::kInputCount] = static_cast<std::uint8_t>(x.inputs.size());
    r[f::layer::kOutputCount] = static_cast<std::uint8_t>(x.outputs.size());
    for (std::size_t k = 0; k < f::kRecordInputs; ++k) {
      put_u16(r + f::layer::kInputs + 2 * k, k < x.inputs.size() ? x.inputs[k] : f::kNoTensor);
    }
    for (std::size_t k = 0; k < f::kRecordOutputs; ++k) {
      put_u16(r + f::layer::kOutputs + 2 * k, k < x.outputs.size() ? x.outputs[k] : f::kNoTensor);
    }
    r[f::layer::kKernel] = x.kernel;
    r[f::layer::kStride] = x.stride;
    r[f::layer::kPad] = x.pad;
    put_i16(r + f::layer::kRequantZeroPoint, x.requant_zero_point);
    put_u32(r + f::layer::kWeightsOffset, x.weights_offset);
    put_u32(r + f::layer::kBiasOffset, x.bias_offset);
    put_u32(r + f::layer::kMultiplierOffset, x.multiplier_offset);
    put_u32(r + f::layer::kShiftOffset, x.shift_offset);
    put_u32(r + f::layer::kTableOffset, x.table_offset);
  }
  for (std::size_t i = 0; i < v; ++i) {
    std::uint8_t* r = d + f::level_table_offset(t, l) + i * f::kLevelRecordBytes;
    put_u16(r + f::level::kBoxTensor, levels_[i][0]);
    put_u16(r + f::level::kClassTensor, levels_[i][1]);
    put_u16(r + f::level::kStride, levels_[i][2]);
  }
  if (!blob_.empty()) std::memcpy(d + blob_at, blob_.data(), blob_.size());
  refresh_crc(out);
  return out;
}

}  // namespace parallax::perception
