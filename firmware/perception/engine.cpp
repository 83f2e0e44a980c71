#include "firmware/perception/engine.hpp"

#include <cstdint>

#include "firmware/perception/kernels/optimised_kernels.hpp"
#include "firmware/perception/kernels/reference_kernels.hpp"

namespace parallax::perception {
namespace {

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// One convolution's output rows, split evenly (the first parts take the remainder).
class ConvRows final : public PartJob {
 public:
  ConvRows(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch own, std::uint8_t* workers,
           std::size_t stride, std::size_t bytes)
      : p_(p), in_(in), out_(out), own_(own), workers_(workers), stride_(stride), bytes_(bytes) {}
  void run_part(unsigned part, unsigned parts) override {
    const int h = out_.height;
    const auto row = [&](unsigned k) {
      return static_cast<int>(static_cast<std::uint64_t>(h) * k / parts);
    };
    const Scratch s = part == 0 ? own_ : Scratch{workers_ + (part - 1) * stride_, bytes_};
    optimised::conv2d_rows(p_, in_, out_, s, {row(part), row(part + 1)});
  }

 private:
  const ConvParams& p_;
  ConstTensor8 in_;
  Tensor8 out_;
  Scratch own_;
  std::uint8_t* workers_;
  std::size_t stride_;
  std::size_t bytes_;
};

}  // namespace

std::size_t Engine::worker_scratch_stride(const Model& model) {
  const std::size_t a = kTensorAlignment;
  return (model.arena_plan().scratch_bytes + a - 1) / a * a;
}

std::size_t Engine::worker_scratch_bytes(const Model& model, unsigned parts) {
  if (parts <= 1) return 0;
  return (parts - 1) * worker_scratch_stride(model) + kTensorAlignment;
}

// Below kMinSplitMacs multiply-accumulates a layer runs on the invoking thread alone: waking
// a helper and waiting for it (a futex each way, tens of microseconds) would cost more than
// its share of the layer saves.
Status Engine::set_parallel(ParallelFor* parallel, std::span<std::uint8_t> worker_scratch,
                            std::uint64_t min_split_macs) {
  parallel_ = nullptr;
  min_split_macs_ = min_split_macs;
  worker_scratch_ = nullptr;
  if (model_ == nullptr)
    return make_status(StatusCode::kNotReady, "set_parallel before a successful init");
  if (parallel == nullptr || parallel->parts() <= 1) return ok_status();
  const std::size_t need = worker_scratch_bytes(*model_, parallel->parts());
  if (worker_scratch.size() < need) {
    return make_status(StatusCode::kArenaTooSmall,
                       "worker scratch has %zu bytes, %u parts need %zu", worker_scratch.size(),
                       parallel->parts(), need);
  }
  const auto addr = reinterpret_cast<std::uintptr_t>(worker_scratch.data());
  const std::uintptr_t aligned =
      (addr + kTensorAlignment - 1) & ~(std::uintptr_t{kTensorAlignment} - 1);
  worker_scratch_ = worker_scratch.data() + (aligned - addr);
  parallel_ = parallel;
  return ok_status();
}

// Conv layer `layer`'s kernel parameters (without packed weights), with its input and
// output channel counts.
ConvParams Engine::conv_params(const Model& model, std::size_t layer, int& in_c, int& out_c) {
  const LayerInfo& l = model.layer(layer);
  const TensorInfo& in = model.tensor(l.inputs[0]);
  in_c = in.shape.channels;
  out_c = model.tensor(l.outputs[0]).shape.channels;
  return {
      l.kernel,     l.stride, l.pad,  in.quant.zero_point, l.requant_zero_point, l.weights, l.bias,
      l.multiplier, l.shift,  l.table};
}

std::size_t Engine::packed_weights_bytes(const Model& model) {
  std::size_t total = 0;
  for (std::size_t i = 0; i < model.layer_count() && i < kMaxLayers; ++i) {
    if (model.layer(i).op != Op::kConv2d) continue;
    int in_c = 0;
    int out_c = 0;
    const ConvParams p = conv_params(model, i, in_c, out_c);
    total += optimised::conv_packed_bytes(p, in_c, out_c);
  }
  return total;
}

Status Engine::set_packed_weights(std::span<std::uint8_t> storage) {
  packed_.fill(nullptr);
  if (model_ == nullptr)
    return make_status(StatusCode::kNotReady, "set_packed_weights before a successful init");
  const std::size_t need = packed_weights_bytes(*model_);
  if (storage.size() < need) {
    return make_status(StatusCode::kArenaTooSmall,
                       "packed weights storage has %zu bytes, the model needs %zu", storage.size(),
                       need);
  }
  std::size_t used = 0;
  for (std::size_t i = 0; i < model_->layer_count() && i < kMaxLayers; ++i) {
    if (model_->layer(i).op != Op::kConv2d) continue;
    int in_c = 0;
    int out_c = 0;
    const ConvParams p = conv_params(*model_, i, in_c, out_c);
    const std::size_t bytes = optimised::conv_packed_bytes(p, in_c, out_c);
    if (bytes == 0) continue;
    if (optimised::pack_conv(p, in_c, out_c, storage.subspan(used, bytes)))
      packed_[i] = storage.data() + used;
    used += bytes;
  }
  return ok_status();
}

bool Engine::splits_layer(std::size_t layer) const {
  if (model_ == nullptr || layer >= model_->layer_count()) return false;
  const LayerInfo& l = model_->layer(layer);
  if (l.op != Op::kConv2d) return false;
  const Shape& in = model_->tensor(l.inputs[0]).shape;
  const Shape& out = model_->tensor(l.outputs[0]).shape;
  const std::uint64_t macs = std::uint64_t{sz(out.height)} * sz(out.width) * sz(out.channels) *
                             sz(l.kernel) * sz(l.kernel) * sz(in.channels);
  // Four rows at least, so that any split up to four parts gives every part a row.
  return macs >= min_split_macs_ && out.height >= 4;
}

Status Engine::init(const Model& model, std::span<std::uint8_t> arena) {
  model_ = nullptr;
  parallel_ = nullptr;
  packed_.fill(nullptr);
  worker_scratch_ = nullptr;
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

// One convolution: the reference kernel, the optimised one on this thread, or split by
// output rows across the worker pool (splits_layer).
void Engine::run_conv(std::size_t layer, const ConvParams& p, const ConstTensor8& in,
                      const Tensor8& out, const Scratch& scratch, bool reference_path) {
  if (reference_path) {
    reference::conv2d(p, in, out);
  } else if (parallel_ != nullptr && out.height >= static_cast<int>(parallel_->parts()) &&
             splits_layer(layer)) {
    ConvRows job(p, in, out, scratch, worker_scratch_, worker_scratch_stride(*model_),
                 model_->arena_plan().scratch_bytes);
    parallel_->run(job);
  } else {
    optimised::conv2d(p, in, out, scratch);
  }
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
      int in_c = 0;
      int out_c = 0;
      ConvParams p = conv_params(*model_, layer, in_c, out_c);
      p.packed = layer < kMaxLayers ? packed_[layer] : nullptr;
      run_conv(layer, p, in_view(0), out_view(0), scratch, ref);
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
