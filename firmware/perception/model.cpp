#include "firmware/perception/model.hpp"

#include <cinttypes>
#include <cmath>
#include <cstring>

#include "firmware/core/crc32.hpp"
#include "firmware/perception/kernels/kernel_params.hpp"

namespace parallax::perception {
namespace {

namespace f = format;

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// The file's envelope: size, magic, version, header size, declared size and CRC.
Status check_envelope(std::span<const std::uint8_t> file) {
  const std::size_t n = file.size();
  if (n < f::kHeaderBytes + f::kCrcBytes) {
    return make_status(StatusCode::kTruncated,
                       "model file truncated: %zu bytes, less than the %zu-byte header and CRC", n,
                       f::kHeaderBytes + f::kCrcBytes);
  }
  const std::uint8_t* d = file.data();
  if (std::memcmp(d, f::kMagic, 4) != 0) {
    return make_status(StatusCode::kBadMagic,
                       "not a Parallax int8 model: magic %02x %02x %02x %02x, expected 'PXQ8'",
                       d[0], d[1], d[2], d[3]);
  }
  const unsigned version = f::read_u16(d + f::header::kVersion);
  if (version != f::kVersion) {
    return make_status(StatusCode::kUnsupportedVersion,
                       "model format version %u, this firmware reads version %u only", version,
                       static_cast<unsigned>(f::kVersion));
  }
  const unsigned header_bytes = f::read_u16(d + f::header::kHeaderBytes);
  if (header_bytes != f::kHeaderBytes) {
    return make_status(StatusCode::kBadHeader, "header size %u, format version 1 defines %zu",
                       header_bytes, f::kHeaderBytes);
  }
  const std::size_t file_bytes = f::read_u32(d + f::header::kFileBytes);
  if (file_bytes > n) {
    return make_status(StatusCode::kTruncated,
                       "model file truncated: %zu bytes, header declares %zu", n, file_bytes);
  }
  if (file_bytes < n) {
    return make_status(StatusCode::kBadHeader,
                       "model file has %zu bytes but its header declares %zu (trailing data)", n,
                       file_bytes);
  }
  if (file_bytes < f::kHeaderBytes + f::kCrcBytes) {
    return make_status(StatusCode::kBadHeader, "header declares a %zu-byte file, too small",
                       file_bytes);
  }
  const std::uint32_t stored = f::read_u32(d + file_bytes - f::kCrcBytes);
  const std::uint32_t computed = core::crc32_ieee(file.first(file_bytes - f::kCrcBytes));
  if (stored != computed) {
    return make_status(StatusCode::kBadCrc,
                       "CRC-32 mismatch: stored 0x%08" PRIx32 ", computed 0x%08" PRIx32
                       " (file corrupt)",
                       stored, computed);
  }
  if (f::read_u32(d + f::header::kReserved) != 0) {
    return make_status(StatusCode::kBadHeader, "header reserved field is not zero");
  }
  return ok_status();
}

}  // namespace

const char* op_name(Op op) {
  switch (op) {
    case Op::kConv2d:
      return "conv2d";
    case Op::kMaxPool:
      return "max_pool";
    case Op::kUpsampleNearest:
      return "upsample_nearest";
    case Op::kConcat:
      return "concat";
    case Op::kSplit:
      return "split";
    case Op::kAdd:
      return "add";
    case Op::kTable:
      return "table";
  }
  return "unknown";
}

Status Model::load(std::span<const std::uint8_t> file) {
  loaded_ = false;
  Status s = parse_header(file);
  if (!s.ok()) return s;
  const std::uint8_t* d = file.data();
  s = parse_tensors(d + f::tensor_table_offset());
  if (!s.ok()) return s;

  const std::size_t blob_at = f::blob_offset(tensor_count_, layer_count_, level_count_);
  std::array<bool, kMaxTensors> produced{};
  produced[input_tensor_] = true;
  for (std::size_t i = 0; i < layer_count_; ++i) {
    const std::uint8_t* rec = d + f::layer_table_offset(tensor_count_) + i * f::kLayerRecordBytes;
    s = parse_layer(i, rec, d + blob_at, blob_bytes_, produced);
    if (!s.ok()) return s;
  }
  for (std::size_t t = 0; t < tensor_count_; ++t) {
    if (!produced[t]) {
      return make_status(StatusCode::kBadLayer,
                         "tensor %zu is neither the input nor produced by any layer", t);
    }
  }
  s = parse_levels(d + f::level_table_offset(tensor_count_, layer_count_));
  if (!s.ok()) return s;
  plan_arena();
  loaded_ = true;
  return ok_status();
}

Status Model::parse_header(std::span<const std::uint8_t> file) {
  if (Status s = check_envelope(file); !s.ok()) return s;
  const std::uint8_t* d = file.data();
  const std::size_t file_bytes = file.size();  // check_envelope: the header declares the size
  tensor_count_ = f::read_u16(d + f::header::kTensorCount);
  layer_count_ = f::read_u16(d + f::header::kLayerCount);
  level_count_ = f::read_u16(d + f::header::kLevelCount);
  input_tensor_ = f::read_u16(d + f::header::kInputTensor);
  reg_max_ = f::read_u16(d + f::header::kRegMax);
  class_count_ = f::read_u16(d + f::header::kClassCount);
  blob_bytes_ = f::read_u32(d + f::header::kBlobBytes);
  if (tensor_count_ == 0 || layer_count_ == 0 || level_count_ == 0) {
    return make_status(StatusCode::kBadHeader,
                       "model has %zu tensors, %zu layers, %zu head levels; each must be >= 1",
                       tensor_count_, layer_count_, level_count_);
  }
  if (tensor_count_ > kMaxTensors || layer_count_ > kMaxLayers || level_count_ > kMaxHeadLevels) {
    return make_status(
        StatusCode::kCapacityExceeded,
        "model has %zu tensors, %zu layers, %zu head levels; engine capacity %zu, %zu, %zu",
        tensor_count_, layer_count_, level_count_, kMaxTensors, kMaxLayers, kMaxHeadLevels);
  }
  if (reg_max_ < 1 || sz(reg_max_) > kMaxRegMax || class_count_ < 1 ||
      sz(class_count_) > kMaxClasses) {
    return make_status(StatusCode::kCapacityExceeded,
                       "reg_max %d (1..%zu), class_count %d (1..%zu)", reg_max_, kMaxRegMax,
                       class_count_, kMaxClasses);
  }
  if (input_tensor_ >= tensor_count_) {
    return make_status(StatusCode::kBadHeader, "input tensor %u out of range (%zu tensors)",
                       static_cast<unsigned>(input_tensor_), tensor_count_);
  }
  const std::size_t blob_at = f::blob_offset(tensor_count_, layer_count_, level_count_);
  if (blob_at + blob_bytes_ + f::kCrcBytes != file_bytes) {
    return make_status(
        StatusCode::kBadHeader,
        "sections end at byte %zu (blob at %zu + %zu bytes + CRC) but the file has %zu",
        blob_at + blob_bytes_ + f::kCrcBytes, blob_at, blob_bytes_, file_bytes);
  }
  const std::size_t levels_end =
      f::level_table_offset(tensor_count_, layer_count_) + level_count_ * f::kLevelRecordBytes;
  for (std::size_t i = levels_end; i < blob_at; ++i) {
    if (d[i] != 0)
      return make_status(StatusCode::kBadHeader, "padding byte %zu before the blob is not zero", i);
  }
  return ok_status();
}

Status Model::parse_tensors(const std::uint8_t* table) {
  for (std::size_t i = 0; i < tensor_count_; ++i) {
    const std::uint8_t* r = table + i * f::kTensorRecordBytes;
    TensorInfo& t = tensors_[i];
    t.shape = {f::read_u16(r + f::tensor::kHeight), f::read_u16(r + f::tensor::kWidth),
               f::read_u16(r + f::tensor::kChannels)};
    t.quant = {f::read_f32(r + f::tensor::kScale), f::read_i16(r + f::tensor::kZeroPoint)};
    if (t.shape.height < 1 || t.shape.width < 1 || t.shape.channels < 1 ||
        t.shape.height > kMaxDimension || t.shape.width > kMaxDimension ||
        t.shape.channels > kMaxDimension) {
      return make_status(StatusCode::kBadTensor,
                         "tensor %zu: shape %dx%dx%d, each dimension must be 1..%d", i,
                         t.shape.height, t.shape.width, t.shape.channels, kMaxDimension);
    }
    if (t.shape.elements() > kMaxTensorElements) {
      return make_status(StatusCode::kBadTensor, "tensor %zu: %zu elements, more than %zu", i,
                         t.shape.elements(), kMaxTensorElements);
    }
    if (!std::isfinite(t.quant.scale) || !(t.quant.scale > 0.0F)) {
      return make_status(StatusCode::kBadTensor,
                         "tensor %zu: scale %g is not a finite positive number", i,
                         static_cast<double>(t.quant.scale));
    }
    if (t.quant.zero_point < -128 || t.quant.zero_point > 127) {
      return make_status(StatusCode::kBadTensor, "tensor %zu: zero point %d outside [-128, 127]", i,
                         t.quant.zero_point);
    }
    if (f::read_u32(r + f::tensor::kReserved) != 0) {
      return make_status(StatusCode::kBadTensor, "tensor %zu: reserved field is not zero", i);
    }
  }
  const TensorInfo& in = tensors_[input_tensor_];
  if (in.shape.channels != 1 || in.quant.zero_point != -128) {
    return make_status(StatusCode::kBadTensor,
                       "input tensor %u: %d channels, zero point %d; the grey input needs 1 "
                       "channel and zero point -128",
                       static_cast<unsigned>(input_tensor_), in.shape.channels,
                       in.quant.zero_point);
  }
  return ok_status();
}

Status Model::parse_levels(const std::uint8_t* table) {
  const Shape& in = tensors_[input_tensor_].shape;
  for (std::size_t i = 0; i < level_count_; ++i) {
    const std::uint8_t* r = table + i * f::kLevelRecordBytes;
    HeadLevelInfo& l = levels_[i];
    l.box_tensor = f::read_u16(r + f::level::kBoxTensor);
    l.class_tensor = f::read_u16(r + f::level::kClassTensor);
    l.stride_px = f::read_u16(r + f::level::kStride);
    if (l.box_tensor >= tensor_count_ || l.class_tensor >= tensor_count_ ||
        l.box_tensor == l.class_tensor) {
      return make_status(StatusCode::kBadOutputs,
                         "head level %zu: box tensor %u / class tensor %u invalid (%zu tensors)", i,
                         static_cast<unsigned>(l.box_tensor), static_cast<unsigned>(l.class_tensor),
                         tensor_count_);
    }
    if (f::read_u16(r + f::level::kReserved) != 0) {
      return make_status(StatusCode::kBadOutputs, "head level %zu: reserved field is not zero", i);
    }
    const Shape& box = tensors_[l.box_tensor].shape;
    const Shape& cls = tensors_[l.class_tensor].shape;
    if (box.channels != 4 * reg_max_ || cls.channels != class_count_) {
      return make_status(StatusCode::kBadOutputs,
                         "head level %zu: box tensor has %d channels (4 * reg_max = %d), class "
                         "tensor %d (class_count %d)",
                         i, box.channels, 4 * reg_max_, cls.channels, class_count_);
    }
    if (box.height != cls.height || box.width != cls.width || l.stride_px < 1 ||
        box.height * l.stride_px != in.height || box.width * l.stride_px != in.width) {
      return make_status(
          StatusCode::kBadOutputs,
          "head level %zu: grids %dx%d / %dx%d at stride %d do not cover the %dx%d input", i,
          box.height, box.width, cls.height, cls.width, l.stride_px, in.height, in.width);
    }
  }
  return ok_status();
}

void Model::plan_arena() {
  std::array<BufferRequest, kMaxTensors> req{};
  for (std::size_t t = 0; t < tensor_count_; ++t) {
    req[t] = {tensors_[t].shape.elements(), 0, 0};
  }
  std::size_t scratch = 0;
  for (std::size_t i = 0; i < layer_count_; ++i) {
    const LayerInfo& l = layers_[i];
    const int li = static_cast<int>(i);
    for (int k = 0; k < l.output_count; ++k)
      req[l.outputs[sz(k)]].first_use = li;
    for (int k = 0; k < l.output_count; ++k)
      req[l.outputs[sz(k)]].last_use = li;
    for (int k = 0; k < l.input_count; ++k) {
      BufferRequest& r = req[l.inputs[sz(k)]];
      r.last_use = r.last_use > li ? r.last_use : li;
    }
    const Shape& in = tensors_[l.inputs[0]].shape;
    const Shape& out = tensors_[l.outputs[0]].shape;
    std::size_t need = 0;
    if (l.op == Op::kConv2d) need = conv_scratch_bytes(l.kernel, in.channels, out.channels);
    if (l.op == Op::kMaxPool && l.stride == 1) need = max_pool_scratch_bytes(in.width, in.channels);
    scratch = need > scratch ? need : scratch;
  }
  // Head outputs are read after the last layer, by the decoder.
  const int after_last = static_cast<int>(layer_count_);
  for (std::size_t i = 0; i < level_count_; ++i) {
    req[levels_[i].box_tensor].last_use = after_last;
    req[levels_[i].class_tensor].last_use = after_last;
  }
  plan_ = ArenaPlan{};
  plan_.tensor_bytes = plan_first_fit(std::span(req.data(), tensor_count_),
                                      std::span(plan_.tensor_offset.data(), tensor_count_));
  plan_.scratch_offset = f::align_up(plan_.tensor_bytes, kTensorAlignment);
  plan_.scratch_bytes = scratch;
  plan_.total_bytes = plan_.scratch_offset + scratch + kArenaBaseAlignment;
}

}  // namespace parallax::perception
