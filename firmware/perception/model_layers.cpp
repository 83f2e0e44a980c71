// Model::parse_layer: validation of one layer record (counts, tensor indices and execution
// order, op fields, parameter arrays and their value ranges, shapes). Split from model.cpp
// only to keep each file readable.
#include <cstring>

#include "firmware/perception/kernels/kernel_params.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/quant.hpp"

namespace parallax::perception {
namespace {

namespace f = format;
namespace fl = format::layer;

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

bool known_op(std::uint8_t v) {
  return v >= 1 && v <= 7;
}

struct Arity {
  int in_min, in_max, out_min, out_max;
};
Arity arity(Op op) {
  switch (op) {
    case Op::kConcat:
      return {2, static_cast<int>(kMaxLayerInputs), 1, 1};
    case Op::kSplit:
      return {1, 1, 2, static_cast<int>(kMaxLayerOutputs)};
    case Op::kAdd:
      return {2, 2, 1, 1};
    default:
      return {1, 1, 1, 1};
  }
}

bool same_quant(const TensorInfo& a, const TensorInfo& b) {
  std::uint32_t x = 0;
  std::uint32_t y = 0;
  std::memcpy(&x, &a.quant.scale, 4);
  std::memcpy(&y, &b.quant.scale, 4);
  return x == y && a.quant.zero_point == b.quant.zero_point;
}

bool all_zero(const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] != 0) return false;
  }
  return true;
}

// Which parameter arrays an op reads.
struct Uses {
  bool weights, bias, multiplier, shift, table;
};
Uses uses(Op op, bool has_table) {
  switch (op) {
    case Op::kConv2d:
      return {true, true, true, true, has_table};
    case Op::kAdd:
      return {false, false, true, true, has_table};
    case Op::kConcat:
      return {false, false, true, true, false};
    case Op::kTable:
      return {false, false, false, false, true};
    default:
      return {false, false, false, false, false};
  }
}

// Output size of a kernel/stride/pad window, or -1 when the window does not fit.
int window_out(int in, int kernel, int stride, int pad) {
  const int span = in + 2 * pad - kernel;
  return span < 0 ? -1 : span / stride + 1;
}

// The parameters' values: multipliers non-negative, shifts and biases within the kernels'
// ranges.
Status check_param_values(std::size_t index, const char* name, const LayerInfo& l, const Uses& u,
                          int per_channel, int shifts, int out_c) {
  for (int i = 0; u.multiplier && i < per_channel; ++i) {
    if (load_i32le(l.multiplier, i) < 0) {
      return make_status(StatusCode::kBadQuantisation,
                         "layer %zu (%s): multiplier %d is %d, must be in [0, 2^31-1]", index, name,
                         i, load_i32le(l.multiplier, i));
    }
  }
  for (int i = 0; u.shift && i < shifts; ++i) {
    if (l.shift[i] < kMinShift || l.shift[i] > kMaxShift) {
      return make_status(StatusCode::kBadQuantisation,
                         "layer %zu (%s): shift %d is %u, must be in [%d, %d]", index, name, i,
                         static_cast<unsigned>(l.shift[i]), kMinShift, kMaxShift);
    }
  }
  for (int i = 0; u.bias && i < out_c; ++i) {
    const std::int32_t b = load_i32le(l.bias, i);
    if (b < -kMaxAbsBias || b > kMaxAbsBias) {
      return make_status(StatusCode::kBadQuantisation,
                         "layer %zu (%s): bias %d is %d, |bias| must be <= 2^30", index, name, i,
                         b);
    }
  }
  return ok_status();
}

}  // namespace

Status Model::parse_layer(std::size_t index, const std::uint8_t* r, const std::uint8_t* blob,
                          std::size_t blob_bytes, std::array<bool, kMaxTensors>& produced) {
  LayerInfo l{};
  if (!known_op(r[fl::kOp])) {
    return make_status(StatusCode::kBadLayer, "layer %zu: unknown op %u", index,
                       static_cast<unsigned>(r[fl::kOp]));
  }
  l.op = static_cast<Op>(r[fl::kOp]);
  const char* name = op_name(l.op);
  const std::uint8_t flags = r[fl::kFlags];
  const bool has_table = (flags & fl::kFlagTable) != 0;
  const bool may_table = l.op == Op::kConv2d || l.op == Op::kAdd || l.op == Op::kTable;
  if ((flags & ~fl::kFlagTable) != 0 || (has_table && !may_table) ||
      (l.op == Op::kTable && !has_table)) {
    return make_status(StatusCode::kBadLayer,
                       "layer %zu (%s): flags 0x%02x not allowed for this op", index, name,
                       static_cast<unsigned>(flags));
  }
  l.input_count = r[fl::kInputCount];
  l.output_count = r[fl::kOutputCount];
  const Arity a = arity(l.op);
  if (l.input_count < a.in_min || l.input_count > a.in_max || l.output_count < a.out_min ||
      l.output_count > a.out_max) {
    return make_status(StatusCode::kBadLayer,
                       "layer %zu (%s): %d inputs and %d outputs, op takes %d..%d and %d..%d",
                       index, name, l.input_count, l.output_count, a.in_min, a.in_max, a.out_min,
                       a.out_max);
  }
  if (Status s = read_layer_tensors(index, r, name, l, produced); !s.ok()) return s;
  if (Status s = check_layer_fields(index, r, name, has_table, l); !s.ok()) return s;
  if (Status s = check_layer_shapes(index, l); !s.ok()) return s;
  if (Status s = read_layer_params(index, r, blob, blob_bytes, name, has_table, l); !s.ok())
    return s;
  layers_[index] = l;
  return ok_status();
}

// The layer's input and output tensors: in range, slots past the count empty, inputs
// produced by an earlier layer and outputs by none (layers are in execution order).
Status Model::read_layer_tensors(std::size_t index, const std::uint8_t* r, const char* name,
                                 LayerInfo& l, std::array<bool, kMaxTensors>& produced) const {
  for (int k = 0; k < static_cast<int>(f::kRecordInputs); ++k) {
    const std::uint16_t t = f::read_u16(r + fl::kInputs + 2 * sz(k));
    if (k >= l.input_count) {
      if (t != f::kNoTensor) {
        return make_status(StatusCode::kBadLayer,
                           "layer %zu (%s): unused input slot %d is %u, must be 0xFFFF", index,
                           name, k, static_cast<unsigned>(t));
      }
      continue;
    }
    if (t >= tensor_count_) {
      return make_status(StatusCode::kBadLayer,
                         "layer %zu (%s): input %d is tensor %u, out of range (%zu tensors)", index,
                         name, k, static_cast<unsigned>(t), tensor_count_);
    }
    if (!produced[t]) {
      return make_status(
          StatusCode::kBadLayer,
          "layer %zu (%s): input tensor %u is used before any layer produces it (layers must be in "
          "execution order)",
          index, name, static_cast<unsigned>(t));
    }
    l.inputs[sz(k)] = t;
  }
  for (int k = 0; k < static_cast<int>(f::kRecordOutputs); ++k) {
    const std::uint16_t t = f::read_u16(r + fl::kOutputs + 2 * sz(k));
    if (k >= l.output_count) {
      if (t != f::kNoTensor) {
        return make_status(StatusCode::kBadLayer,
                           "layer %zu (%s): unused output slot %d is %u, must be 0xFFFF", index,
                           name, k, static_cast<unsigned>(t));
      }
      continue;
    }
    if (t >= tensor_count_) {
      return make_status(StatusCode::kBadLayer,
                         "layer %zu (%s): output %d is tensor %u, out of range (%zu tensors)",
                         index, name, k, static_cast<unsigned>(t), tensor_count_);
    }
    if (produced[t]) {
      return make_status(
          StatusCode::kBadLayer,
          "layer %zu (%s): output tensor %u is already the input or produced by an earlier layer",
          index, name, static_cast<unsigned>(t));
    }
    produced[t] = true;
    l.outputs[sz(k)] = t;
  }
  return ok_status();
}

// The op's fields: kernel, stride and pad for its kind, reserved bytes zero, and a requant
// zero point that matches the output (unless a table follows).
Status Model::check_layer_fields(std::size_t index, const std::uint8_t* r, const char* name,
                                 bool has_table, LayerInfo& l) const {
  l.kernel = r[fl::kKernel];
  l.stride = r[fl::kStride];
  l.pad = r[fl::kPad];
  l.requant_zero_point = f::read_i16(r + fl::kRequantZeroPoint);
  if (r[fl::kReserved27] != 0 || f::read_u16(r + fl::kReserved30) != 0 ||
      !all_zero(r + fl::kReserved52, 12)) {
    return make_status(StatusCode::kBadLayer, "layer %zu (%s): reserved bytes are not zero", index,
                       name);
  }
  const bool windowed = l.op == Op::kConv2d || l.op == Op::kMaxPool;
  bool fields_ok = true;
  if (windowed) {
    fields_ok = l.kernel >= 1 && l.kernel <= kMaxKernel && l.stride >= 1 &&
                l.stride <= kMaxStride && l.pad < l.kernel;
  } else if (l.op == Op::kUpsampleNearest) {
    fields_ok = l.kernel == 0 && l.pad == 0 && l.stride >= 2 && l.stride <= kMaxUpsampleFactor;
  } else {
    fields_ok = l.kernel == 0 && l.stride == 0 && l.pad == 0;
  }
  if (!fields_ok) {
    return make_status(StatusCode::kBadLayer,
                       "layer %zu (%s): kernel %d, stride %d, pad %d not allowed", index, name,
                       l.kernel, l.stride, l.pad);
  }
  const TensorInfo& out0 = tensors_[l.outputs[0]];
  const bool requantises = l.op == Op::kConv2d || l.op == Op::kAdd || l.op == Op::kConcat;
  const bool zp_ok = requantises ? (l.requant_zero_point >= -128 && l.requant_zero_point <= 127 &&
                                    (has_table || l.requant_zero_point == out0.quant.zero_point))
                                 : l.requant_zero_point == 0;
  if (!zp_ok) {
    return make_status(StatusCode::kBadQuantisation,
                       "layer %zu (%s): requant zero point %d (output tensor's is %d; must match "
                       "unless a table follows, "
                       "0 for ops that do not requantise)",
                       index, name, l.requant_zero_point, out0.quant.zero_point);
  }
  return ok_status();
}

// The parameter arrays the op reads (lengths follow from the op and shapes), inside the
// blob and aligned; the offsets of those it does not read are 0.
Status Model::read_layer_params(std::size_t index, const std::uint8_t* r, const std::uint8_t* blob,
                                std::size_t blob_bytes, const char* name, bool has_table,
                                LayerInfo& l) const {
  const TensorInfo& out0 = tensors_[l.outputs[0]];
  const int out_c = out0.shape.channels;
  const int in_c = tensors_[l.inputs[0]].shape.channels;
  const int kk = l.kernel * l.kernel * in_c;
  if (l.op == Op::kConv2d && kk > kMaxConvReduction) {
    return make_status(StatusCode::kCapacityExceeded,
                       "layer %zu (%s): reduction length %d exceeds %d", index, name, kk,
                       kMaxConvReduction);
  }
  const int per_channel = l.op == Op::kConv2d ? out_c : (l.op == Op::kAdd ? 2 : l.input_count);
  const int shifts = l.op == Op::kAdd ? 1 : per_channel;
  const Uses u = uses(l.op, has_table);
  struct Ref {
    const char* what;
    std::size_t field;
    bool used;
    std::size_t bytes;
    std::size_t align;
    const std::uint8_t** dst;
  };
  const std::uint8_t* weights = nullptr;
  const std::uint8_t* table = nullptr;
  const Ref refs[] = {
      {"weights", fl::kWeightsOffset, u.weights, sz(out_c) * sz(kk), 1, &weights},
      {"bias", fl::kBiasOffset, u.bias, 4 * sz(out_c), 4, &l.bias},
      {"multiplier", fl::kMultiplierOffset, u.multiplier, 4 * sz(per_channel), 4, &l.multiplier},
      {"shift", fl::kShiftOffset, u.shift, sz(shifts), 1, &l.shift},
      {"table", fl::kTableOffset, u.table, 256, 1, &table},
  };
  for (const Ref& ref : refs) {
    const std::size_t off = f::read_u32(r + ref.field);
    if (!ref.used) {
      if (off != 0) {
        return make_status(StatusCode::kBadBlobReference,
                           "layer %zu (%s): %s offset %zu given but unused, must be 0", index, name,
                           ref.what, off);
      }
      continue;
    }
    if (off % ref.align != 0 || off > blob_bytes || ref.bytes > blob_bytes - off) {
      return make_status(
          StatusCode::kBadBlobReference,
          "layer %zu (%s): %s array [%zu, +%zu) outside the %zu-byte blob or not %zu-byte aligned",
          index, name, ref.what, off, ref.bytes, blob_bytes, ref.align);
    }
    *ref.dst = blob + off;
  }
  l.weights = reinterpret_cast<const std::int8_t*>(weights);
  l.table = reinterpret_cast<const std::int8_t*>(table);
  return check_param_values(index, name, l, u, per_channel, shifts, out_c);
}

Status Model::check_layer_shapes(std::size_t index, const LayerInfo& l) const {
  const char* name = op_name(l.op);
  const TensorInfo& in = tensors_[l.inputs[0]];
  const TensorInfo& out = tensors_[l.outputs[0]];
  const Shape& is = in.shape;
  const Shape& os = out.shape;
  auto bad = [&](const char* why) {
    return make_status(StatusCode::kBadLayer, "layer %zu (%s): input %dx%dx%d, output %dx%dx%d: %s",
                       index, name, is.height, is.width, is.channels, os.height, os.width,
                       os.channels, why);
  };
  switch (l.op) {
    case Op::kConv2d:
    case Op::kMaxPool:
      if (window_out(is.height, l.kernel, l.stride, l.pad) != os.height ||
          window_out(is.width, l.kernel, l.stride, l.pad) != os.width) {
        return bad("output size is not (in + 2*pad - kernel) / stride + 1");
      }
      if (l.op == Op::kMaxPool && is.channels != os.channels)
        return bad("max-pool changes the channel count");
      if (l.op == Op::kMaxPool && !same_quant(in, out))
        return bad("max-pool output must share the input's scale and zero point");
      return ok_status();
    case Op::kUpsampleNearest:
      if (os.height != is.height * l.stride || os.width != is.width * l.stride ||
          os.channels != is.channels) {
        return bad("output is not the input scaled by the factor");
      }
      if (!same_quant(in, out))
        return bad("upsample output must share the input's scale and zero point");
      return ok_status();
    case Op::kConcat: {
      int channels = 0;
      for (int k = 0; k < l.input_count; ++k) {
        const Shape& s = tensors_[l.inputs[sz(k)]].shape;
        if (s.height != os.height || s.width != os.width)
          return bad("inputs differ in height or width");
        channels += s.channels;
      }
      if (channels != os.channels) return bad("output channels are not the sum of the inputs'");
      return ok_status();
    }
    case Op::kSplit: {
      int channels = 0;
      for (int k = 0; k < l.output_count; ++k) {
        const TensorInfo& o = tensors_[l.outputs[sz(k)]];
        if (o.shape.height != is.height || o.shape.width != is.width)
          return bad("outputs differ in height or width");
        if (!same_quant(in, o))
          return bad("split outputs must share the input's scale and zero point");
        channels += o.shape.channels;
      }
      if (channels != is.channels) return bad("input channels are not the sum of the outputs'");
      return ok_status();
    }
    case Op::kAdd:
      if (!(tensors_[l.inputs[1]].shape == is) || !(os == is)) return bad("add needs equal shapes");
      return ok_status();
    case Op::kTable:
      if (!(os == is)) return bad("table needs equal shapes");
      return ok_status();
  }
  return bad("unknown op");
}

}  // namespace parallax::perception
