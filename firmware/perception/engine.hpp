// The int8 inference engine: runs a validated Model layer by layer inside one
// caller-supplied arena (TensorFlow Lite Micro's shape: the arena size is known from
// Model::arena_bytes_required() at load, and nothing is allocated at init or inference).
//
//   static std::array<std::uint8_t, kBytes> arena;   // >= model.arena_bytes_required()
//   Engine e;  e.init(model, arena);                 // Status: refuses a short arena
//   e.set_input(pixels, w, h, stride);  e.invoke(KernelPath::kOptimised);
//   e.head_level(i) -> the raw int8 box/class logits for the decoder.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/capacities.hpp"
#include "firmware/perception/kernel_path.hpp"
#include "firmware/perception/kernels/kernel_params.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/parallel_for.hpp"
#include "firmware/perception/status.hpp"
#include "firmware/perception/tensor_view.hpp"

namespace parallax::perception {

// Raw outputs of one head scale.
struct HeadLevel {
  TensorView box;  // H x W x (4 * reg_max) DFL logits, sides in order left, top, right, bottom
  TensorView cls;  // H x W x classes logits (before the sigmoid)
  int stride_px = 0;
};

class Engine {
 public:
  // The model and the arena must outlive the engine (and the model must not be reloaded
  // while the engine uses it). The arena may have any alignment.
  Status init(const Model& model, std::span<std::uint8_t> arena);

  // Copies an 8-bit grey image into the input tensor as q = pixel - 128 (the input
  // tensor's zero point is -128, so real = scale * pixel). Needed before every invoke: the
  // planner reuses the input's memory once its last reader has run.
  Status set_input(std::span<const std::uint8_t> pixels, int width, int height,
                   std::size_t row_stride_bytes);

  // Init only (after init(), before invoke): the optimised path then splits each large
  // convolution's output rows into `parallel->parts()` parts run by `parallel` (part 0 on
  // the invoking thread), each with its own scratch: part k > 0 uses the k-th region of
  // `worker_scratch`, which must hold worker_scratch_bytes(model, parts) bytes (any
  // alignment). The output bytes are the same as with one thread. nullptr: one thread.
  // A convolution splits when it has at least `min_split_macs` multiply-accumulates and
  // four output rows (tests lower the first to split small models).
  static constexpr std::uint64_t kMinSplitMacs = std::uint64_t{1} << 20;
  Status set_parallel(ParallelFor* parallel, std::span<std::uint8_t> worker_scratch,
                      std::uint64_t min_split_macs = kMinSplitMacs);
  [[nodiscard]] static std::size_t worker_scratch_bytes(const Model& model, unsigned parts);
  // Init only (after init()): the optimised convolutions' weight repacking done once, into
  // `storage` (packed_weights_bytes(model) bytes, any alignment, outliving the engine's use),
  // instead of on every invoke; the same outputs. 0 bytes: this CPU's kernels pack nothing.
  // A short storage is refused and nothing is packed.
  [[nodiscard]] static std::size_t packed_weights_bytes(const Model& model);
  Status set_packed_weights(std::span<std::uint8_t> storage);
  // Whether the optimised path splits `layer` when parallel (a convolution with enough work
  // and four output rows); the same answer for any thread count above one.
  [[nodiscard]] bool splits_layer(std::size_t layer) const;

  // Runs all layers in order; false (and does nothing) before a successful init or when
  // no set_input() has happened since the previous invoke.
  bool invoke(KernelPath path);
  // Runs one layer (per-layer profiling, tests); layers depend on their predecessors.
  void run_layer(std::size_t layer, KernelPath path);

  [[nodiscard]] bool ready() const { return model_ != nullptr; }
  // Valid only when ready().
  [[nodiscard]] const Model& model() const { return *model_; }
  [[nodiscard]] TensorView tensor(std::size_t index) const;
  [[nodiscard]] HeadLevel head_level(std::size_t level) const;
  [[nodiscard]] std::size_t level_count() const {
    return model_ != nullptr ? model_->level_count() : 0;
  }

 private:
  void run_conv(std::size_t layer, const ConvParams& p, const ConstTensor8& in, const Tensor8& out,
                const Scratch& scratch, bool reference_path);
  [[nodiscard]] std::int8_t* data(std::size_t tensor) const;
  [[nodiscard]] static ConvParams conv_params(const Model& model, std::size_t layer, int& in_c,
                                              int& out_c);
  [[nodiscard]] static std::size_t worker_scratch_stride(const Model& model);

  const Model* model_ = nullptr;
  ParallelFor* parallel_ = nullptr;
  std::uint64_t min_split_macs_ = kMinSplitMacs;
  std::uint8_t* worker_scratch_ = nullptr;                // aligned to kTensorAlignment
  std::uint8_t* base_ = nullptr;                          // arena aligned to kArenaBaseAlignment
  std::array<const std::uint8_t*, kMaxLayers> packed_{};  // per layer, or nullptr
  bool input_fresh_ = false;
};

}  // namespace parallax::perception
