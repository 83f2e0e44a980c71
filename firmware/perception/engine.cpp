#include "firmware/perception/engine.hpp"

#include <cstdint>

#include "firmware/perception/kernels/optimised_kernels.hpp"
#include "firmware/perception/kernels/reference_kernels.hpp"

namespace parallax::perception {
namespace {

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

}  // namespace

Status Engine::init(const Model& model, std::span<std::uint8_t> arena) {
  model_ = nullptr;
  input_fresh_ = false;
  if (!model.loaded())
    return make_status(StatusCode::kNotReady, "engine init: the model is not loaded");
  const std::size_t need = model.arena_bytes_required();
  if (arena.size() < need) {
    return make_status(StatusCode::kArenaTooSmall, "arena has %zu bytes, the model needs %zu",
                       arena.size(), need);
  }
  const auto addr = reinterpret_cast<std::uintptr_t>(arena.data());
  const std::uintptr_t aligned =
      (addr + kArenaBaseAlignment - 1) & ~(std::uintptr_t{kArenaBaseAlignment} - 1);
  base_ = arena.data() + (aligned - addr);
  model_ = &model;
  return ok_status();
}

std::int8_t* Engine::data(std::size_t tensor) const {
  return reinterpret_cast<std::int8_t*>(base_ + model_->arena_plan().tensor_offset[tensor]);
}

TensorView Engine::tensor(std::size_t index) const {
  if (model_ == nullptr || index >= model_->tensor_count()) return {};
  const TensorInfo& t = model_->tensor(index);
  return {data(index), t.shape, t.quant};
}

HeadLevel Engine::head_level(std::size_t level) const {
  if (model_ == nullptr || level >= model_->level_count()) return {};
  const HeadLevelInfo& l = model_->level(level);
  return {tensor(l.box_tensor), tensor(l.class_tensor), l.stride_px};
}

Status Engine::set_input(std::span<const std::uint8_t> pixels, int width, int height,
                         std::size_t row_stride_bytes) {
  if (model_ == nullptr)
    return make_status(StatusCode::kNotReady, "set_input before a successful init");
  const Shape& s = model_->tensor(model_->input_tensor()).shape;
  if (width != s.width || height != s.height) {
    return make_status(StatusCode::kBadInput, "image is %dx%d, the model's input is %dx%d", width,
                       height, s.width, s.height);
  }
  if (row_stride_bytes < sz(width) ||
      pixels.size() < (sz(height) - 1) * row_stride_bytes + sz(width)) {
    return make_status(StatusCode::kBadInput,
                       "image buffer of %zu bytes (row stride %zu) is too small for %dx%d",
                       pixels.size(), row_stride_bytes, width, height);
  }
  std::int8_t* dst = data(model_->input_tensor());
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = pixels.data() + sz(y) * row_stride_bytes;
    for (int x = 0; x < width; ++x)
      dst[sz(y) * sz(width) + sz(x)] = static_cast<std::int8_t>(src[x] - 128);
  }
  input_fresh_ = true;
  return ok_status();
}

bool Engine::invoke(KernelPath path) {
  if (model_ == nullptr || !input_fresh_) return false;
  input_fresh_ = false;
  for (std::size_t i = 0; i < model_->layer_count(); ++i)
    run_layer(i, path);
  return true;
}

void Engine::run_layer(std::size_t layer, KernelPath path) {
  if (model_ == nullptr || layer >= model_->layer_count()) return;
  const LayerInfo& l = model_->layer(layer);
  const bool ref = path == KernelPath::kReference;
  auto in_view = [&](int k) {
    const Shape& s = model_->tensor(l.inputs[sz(k)]).shape;
    return ConstTensor8{data(l.inputs[sz(k)]), s.height, s.width, s.channels};
  };
  auto out_view = [&](int k) {
    const Shape& s = model_->tensor(l.outputs[sz(k)]).shape;
    return Tensor8{data(l.outputs[sz(k)]), s.height, s.width, s.channels};
  };
  auto in_zp = [&](int k) { return model_->tensor(l.inputs[sz(k)]).quant.zero_point; };
  const ArenaPlan& plan = model_->arena_plan();
  const Scratch scratch{base_ + plan.scratch_offset, plan.scratch_bytes};

  switch (l.op) {
    case Op::kConv2d: {
      const ConvParams p{l.kernel,  l.stride, l.pad,        in_zp(0), l.requant_zero_point,
                         l.weights, l.bias,   l.multiplier, l.shift,  l.table};
      ref ? reference::conv2d(p, in_view(0), out_view(0))
          : optimised::conv2d(p, in_view(0), out_view(0), scratch);
      return;
    }
    case Op::kMaxPool: {
      const PoolParams p{l.kernel, l.stride, l.pad};
      ref ? reference::max_pool(p, in_view(0), out_view(0))
          : optimised::max_pool(p, in_view(0), out_view(0), scratch);
      return;
    }
    case Op::kUpsampleNearest:
      ref ? reference::upsample_nearest(l.stride, in_view(0), out_view(0))
          : optimised::upsample_nearest(l.stride, in_view(0), out_view(0));
      return;
    case Op::kConcat: {
      ConcatParams p{};
      p.input_count = l.input_count;
      for (int k = 0; k < l.input_count; ++k) {
        p.inputs[k] = in_view(k);
        p.zero_point[k] = in_zp(k);
        p.multiplier[k] = load_i32le(l.multiplier, k);
        p.shift[k] = l.shift[k];
      }
      p.output_zero_point = l.requant_zero_point;
      ref ? reference::concat(p, out_view(0)) : optimised::concat(p, out_view(0));
      return;
    }
    case Op::kSplit: {
      SplitParams p{};
      p.output_count = l.output_count;
      for (int k = 0; k < l.output_count; ++k)
        p.outputs[k] = out_view(k);
      ref ? reference::split(in_view(0), p) : optimised::split(in_view(0), p);
      return;
    }
    case Op::kAdd: {
      const AddParams p{in_zp(0),
                        in_zp(1),
                        load_i32le(l.multiplier, 0),
                        load_i32le(l.multiplier, 1),
                        l.shift[0],
                        l.requant_zero_point,
                        l.table};
      ref ? reference::add(p, in_view(0), in_view(1), out_view(0))
          : optimised::add(p, in_view(0), in_view(1), out_view(0));
      return;
    }
    case Op::kTable:
      ref ? reference::table_lookup(l.table, in_view(0), out_view(0))
          : optimised::table_lookup(l.table, in_view(0), out_view(0));
      return;
  }
}

}  // namespace parallax::perception
