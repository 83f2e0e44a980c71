// The int8 inference engine: runs a validated Model layer by layer inside one
// caller-supplied arena (TensorFlow Lite Micro's shape: the arena size is known from
// Model::arena_bytes_required() at load, and nothing is allocated at init or inference).
//
//   static std::array<std::uint8_t, kBytes> arena;   // >= model.arena_bytes_required()
//   Engine e;  e.init(model, arena);                 // Status: refuses a short arena
//   e.set_input(pixels, w, h, stride);  e.invoke(KernelPath::kOptimised);
//   e.head_level(i) -> the raw int8 box/class logits for the decoder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/kernel_path.hpp"
#include "firmware/perception/model.hpp"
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
  [[nodiscard]] std::int8_t* data(std::size_t tensor) const;

  const Model* model_ = nullptr;
  std::uint8_t* base_ = nullptr;  // arena aligned to kArenaBaseAlignment
  bool input_fresh_ = false;
};

}  // namespace parallax::perception
