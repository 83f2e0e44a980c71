// A validated int8 detector model (file format: MODEL_FORMAT.md). load() checks the whole
// file — size, magic, version, CRC-32, every tensor, layer and head record, every parameter
// array — and refuses anything inconsistent with a status and message; afterwards the
// engine trusts the tables without further checks. The tables have fixed capacities
// (capacities.hpp), so loading allocates nothing; parameter arrays stay in the file bytes,
// which must outlive the Model (keep the file in static or init-time memory).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/arena_plan.hpp"
#include "firmware/perception/capacities.hpp"
#include "firmware/perception/model_format.hpp"
#include "firmware/perception/status.hpp"
#include "firmware/perception/tensor_view.hpp"

namespace parallax::perception {

using format::Op;

struct TensorInfo {
  Shape shape;
  QuantParams quant;
};

struct LayerInfo {
  Op op = Op::kConv2d;
  int input_count = 0;
  int output_count = 0;
  std::array<std::uint16_t, kMaxLayerInputs> inputs{};
  std::array<std::uint16_t, kMaxLayerOutputs> outputs{};
  int kernel = 0;
  int stride = 0;  // upsample: the factor
  int pad = 0;
  std::int32_t requant_zero_point = 0;  // of the requantised value, before the table
  const std::int8_t* weights = nullptr;
  const std::uint8_t* bias = nullptr;        // int32 LE
  const std::uint8_t* multiplier = nullptr;  // int32 LE
  const std::uint8_t* shift = nullptr;       // uint8
  const std::int8_t* table = nullptr;        // 256 entries or nullptr
};

// One detection-head scale: DFL box logits (4 * reg_max channels) and class logits.
struct HeadLevelInfo {
  std::uint16_t box_tensor = 0;
  std::uint16_t class_tensor = 0;
  int stride_px = 0;
};

const char* op_name(Op op);

class Model {
 public:
  Status load(std::span<const std::uint8_t> file);

  [[nodiscard]] bool loaded() const { return loaded_; }
  [[nodiscard]] std::size_t tensor_count() const { return tensor_count_; }
  [[nodiscard]] std::size_t layer_count() const { return layer_count_; }
  [[nodiscard]] std::size_t level_count() const { return level_count_; }
  [[nodiscard]] const TensorInfo& tensor(std::size_t i) const { return tensors_[i]; }
  [[nodiscard]] const LayerInfo& layer(std::size_t i) const { return layers_[i]; }
  [[nodiscard]] const HeadLevelInfo& level(std::size_t i) const { return levels_[i]; }
  [[nodiscard]] std::uint16_t input_tensor() const { return input_tensor_; }
  [[nodiscard]] int reg_max() const { return reg_max_; }
  [[nodiscard]] int class_count() const { return class_count_; }
  [[nodiscard]] const ArenaPlan& arena_plan() const { return plan_; }
  // Bytes of arena Engine::init needs for this model (any alignment).
  [[nodiscard]] std::size_t arena_bytes_required() const { return plan_.total_bytes; }

 private:
  Status parse_header(std::span<const std::uint8_t> file);
  Status parse_tensors(const std::uint8_t* table);
  Status parse_layer(std::size_t index, const std::uint8_t* record, const std::uint8_t* blob,
                     std::size_t blob_bytes, std::array<bool, kMaxTensors>& produced);
  Status read_layer_tensors(std::size_t index, const std::uint8_t* record, const char* name,
                            LayerInfo& l, std::array<bool, kMaxTensors>& produced) const;
  Status check_layer_fields(std::size_t index, const std::uint8_t* record, const char* name,
                            bool has_table, LayerInfo& l) const;
  Status read_layer_params(std::size_t index, const std::uint8_t* record, const std::uint8_t* blob,
                           std::size_t blob_bytes, const char* name, bool has_table,
                           LayerInfo& l) const;
  Status check_layer_shapes(std::size_t index, const LayerInfo& l) const;
  Status parse_levels(const std::uint8_t* table);
  void plan_arena();

  bool loaded_ = false;
  std::size_t tensor_count_ = 0;
  std::size_t layer_count_ = 0;
  std::size_t level_count_ = 0;
  std::size_t blob_bytes_ = 0;
  std::uint16_t input_tensor_ = 0;
  int reg_max_ = 0;
  int class_count_ = 0;
  std::array<TensorInfo, kMaxTensors> tensors_{};
  std::array<LayerInfo, kMaxLayers> layers_{};
  std::array<HeadLevelInfo, kMaxHeadLevels> levels_{};
  ArenaPlan plan_{};
};

}  // namespace parallax::perception
