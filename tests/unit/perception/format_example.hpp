// The worked example of MODEL_FORMAT.md ("A complete minimal file") built with the model
// writer: one 4×4 input, a box and a class head on one level. format_example_test checks
// that it serialises to the document's bytes; the fuzzer's seed maker starts from it.
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/perception/model_writer.hpp"

namespace parallax::perception::testing {

inline std::vector<std::uint8_t> format_example_file() {
  ModelWriter w;
  const auto in = w.add_tensor({4, 4, 1}, {1.0F / 255.0F, -128});
  const auto box = w.add_tensor({1, 1, 4}, {0.25F, 0});
  const auto cls = w.add_tensor({1, 1, 1}, {0.125F, -10});
  w.set_input(in);
  w.set_head(1, 1);
  std::vector<std::int8_t> wb(64);
  for (int i = 0; i < 64; ++i)
    wb[static_cast<std::size_t>(i)] = static_cast<std::int8_t>((i * 7) % 23 - 11);
  std::vector<std::int8_t> wc(16);
  for (int i = 0; i < 16; ++i)
    wc[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(i - 8);
  const std::vector<std::int32_t> bb{100, -100, 0, 7};
  const std::vector<std::int32_t> bc{-50};
  const std::vector<perception::FixedMultiplier> mb{
      {1 << 30, 36}, {1 << 30, 36}, {0x5A827999, 37}, {1 << 30, 35}};
  const std::vector<perception::FixedMultiplier> mc{{0x60000000, 38}};
  w.add_conv(in, box, 4, 4, 0, wb, bb, mb, 0, {});
  w.add_conv(in, cls, 4, 4, 0, wc, bc, mc, -10, {});
  w.add_level(box, cls, 4);
  return w.serialize();
}

}  // namespace parallax::perception::testing
