// Shape and quantisation of an int8 activation tensor (batch 1, NHWC: channels fastest).
// real = scale * (q - zero_point).
#pragma once

#include <cstddef>
#include <cstdint>

namespace parallax::perception {

struct Shape {
  int height = 0;
  int width = 0;
  int channels = 0;
  [[nodiscard]] constexpr std::size_t elements() const {
    return static_cast<std::size_t>(height) * static_cast<std::size_t>(width) *
           static_cast<std::size_t>(channels);
  }
  constexpr bool operator==(const Shape&) const = default;
};

struct QuantParams {
  float scale = 1.0F;
  std::int32_t zero_point = 0;
};

struct TensorView {
  const std::int8_t* data = nullptr;
  Shape shape;
  QuantParams quant;
  [[nodiscard]] std::int8_t at(int y, int x, int c) const {
    return data[(static_cast<std::size_t>(y) * static_cast<std::size_t>(shape.width) +
                 static_cast<std::size_t>(x)) *
                    static_cast<std::size_t>(shape.channels) +
                static_cast<std::size_t>(c)];
  }
};

}  // namespace parallax::perception
