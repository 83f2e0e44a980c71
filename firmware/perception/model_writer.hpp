// Host-side writer of the model file format (MODEL_FORMAT.md), for tests, benchmarks and
// the training tool's exporter (tools/). It allocates (std::vector) and is not linked into
// the firmware. It writes what it is told without validating, so tests can also build
// deliberately broken files; Model::load is the validator.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "firmware/perception/model_format.hpp"
#include "firmware/perception/tensor_view.hpp"

namespace parallax::perception {

// real multiplier ~= multiplier / 2^shift with multiplier in [2^30, 2^31) when the value
// allows (shift in [1, 62]); round(real * 2^shift) half away from zero. Exporters use it
// for conv (s_in * s_w[oc] / s_out), concat (s_in / s_out) and add.
struct FixedMultiplier {
  std::int32_t multiplier = 0;
  int shift = 1;
};
FixedMultiplier quantize_multiplier(double real);
// Two multipliers sharing one shift (the add op): chosen for the larger one.
std::array<std::int32_t, 2> quantize_multiplier_pair(double real_a, double real_b, int& shift);

// table[q + 128] = clamp(round(fn(in.scale * (q - in.zp)) / out.scale) + out.zp).
std::array<std::int8_t, 256> make_activation_table(const std::function<double(double)>& fn,
                                                   QuantParams in, QuantParams out);
double silu(double x);

// Recomputes the trailing CRC-32 after editing a file's bytes (tests of later checks).
void refresh_crc(std::vector<std::uint8_t>& file);

class ModelWriter {
 public:
  struct Layer {
    format::Op op = format::Op::kConv2d;
    std::uint8_t flags = 0;
    std::vector<std::uint16_t> inputs;
    std::vector<std::uint16_t> outputs;
    std::uint8_t kernel = 0;
    std::uint8_t stride = 0;
    std::uint8_t pad = 0;
    std::int16_t requant_zero_point = 0;
    std::uint32_t weights_offset = 0;
    std::uint32_t bias_offset = 0;
    std::uint32_t multiplier_offset = 0;
    std::uint32_t shift_offset = 0;
    std::uint32_t table_offset = 0;
  };

  std::uint16_t add_tensor(Shape shape, QuantParams quant);
  [[nodiscard]] const QuantParams& quant(std::uint16_t tensor) const {
    return tensors_[tensor].quant;
  }
  [[nodiscard]] const Shape& shape(std::uint16_t tensor) const { return tensors_[tensor].shape; }
  void set_input(std::uint16_t tensor) { input_ = tensor; }
  void set_head(int reg_max, int class_count);
  void add_level(std::uint16_t box_tensor, std::uint16_t class_tensor, int stride_px);

  // Blob arrays; each returns its offset in the blob. i32 arrays are 4-byte aligned.
  std::uint32_t add_bytes(std::span<const std::uint8_t> bytes, std::size_t align);
  std::uint32_t add_i8(std::span<const std::int8_t> values);
  std::uint32_t add_i32(std::span<const std::int32_t> values);

  void add_layer(const Layer& layer) { layers_.push_back(layer); }

  // Convenience builders for each op (requant zero point = the output's unless a table
  // follows; `table` empty for none).
  void add_conv(std::uint16_t in, std::uint16_t out, int kernel, int stride, int pad,
                std::span<const std::int8_t> weights, std::span<const std::int32_t> bias,
                std::span<const FixedMultiplier> requant, std::int32_t requant_zero_point,
                std::span<const std::int8_t> table);
  void add_max_pool(std::uint16_t in, std::uint16_t out, int kernel, int stride, int pad);
  void add_upsample(std::uint16_t in, std::uint16_t out, int factor);
  void add_concat(std::span<const std::uint16_t> inputs, std::uint16_t out,
                  std::span<const FixedMultiplier> requant);
  void add_split(std::uint16_t in, std::span<const std::uint16_t> outputs);
  void add_add(std::uint16_t a, std::uint16_t b, std::uint16_t out, std::int32_t a_multiplier,
               std::int32_t b_multiplier, int shift, std::int32_t requant_zero_point,
               std::span<const std::int8_t> table);
  void add_table(std::uint16_t in, std::uint16_t out, std::span<const std::int8_t> table);

  [[nodiscard]] std::size_t layer_count() const { return layers_.size(); }
  [[nodiscard]] std::vector<std::uint8_t> serialize() const;

 private:
  struct Tensor {
    Shape shape;
    QuantParams quant;
  };
  std::vector<Tensor> tensors_;
  std::vector<Layer> layers_;
  std::vector<std::array<std::uint16_t, 3>> levels_;
  std::vector<std::uint8_t> blob_;
  std::uint16_t input_ = 0;
  int reg_max_ = 16;
  int class_count_ = 1;
};

}  // namespace parallax::perception
