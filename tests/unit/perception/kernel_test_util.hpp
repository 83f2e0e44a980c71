// Small helpers for kernel tests: owned NHWC tensors and little-endian parameter arrays.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "firmware/perception/kernels/kernel_params.hpp"

namespace parallax::perception::testing {

struct OwnedTensor {
  int height = 0;
  int width = 0;
  int channels = 0;
  std::vector<std::int8_t> data;

  OwnedTensor() = default;
  OwnedTensor(int h, int w, int c, std::vector<std::int8_t> values = {})
      : height(h), width(w), channels(c), data(std::move(values)) {
    data.resize(
        static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * static_cast<std::size_t>(c), 0);
  }
  [[nodiscard]] ConstTensor8 view() const { return {data.data(), height, width, channels}; }
  Tensor8 mut() { return {data.data(), height, width, channels}; }
};

inline std::vector<std::uint8_t> i32_le(const std::vector<std::int32_t>& v) {
  std::vector<std::uint8_t> out(v.size() * 4);
  for (std::size_t i = 0; i < v.size(); ++i)
    std::memcpy(out.data() + 4 * i, &v[i], 4);
  return out;
}

}  // namespace parallax::perception::testing
