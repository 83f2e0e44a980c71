// Helpers shared by the engine's tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "firmware/core/crc32.hpp"
#include "firmware/perception/engine.hpp"

namespace parallax::perception::testing {

// CRC-32 of every head level's box and class bytes: one number that is equal exactly when
// two runs wrote the same head outputs.
inline std::uint32_t head_crc(const Engine& e) {
  std::uint32_t crc = core::kCrc32Init;
  for (std::size_t i = 0; i < e.level_count(); ++i) {
    for (const TensorView& t : {e.head_level(i).box, e.head_level(i).cls}) {
      crc = core::crc32_update(
          crc, std::span(reinterpret_cast<const std::uint8_t*>(t.data), t.shape.elements()));
    }
  }
  return core::crc32_final(crc);
}

// A whole file's bytes (empty when it cannot be read).
inline std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Head bytes of `e` that differ from `golden` (the levels' box then class bytes in order, as
// tests/detector/golden/heads.i8 stores them); golden.size() + 1 when it is too short.
inline std::size_t head_mismatches(const Engine& e, std::span<const std::uint8_t> golden) {
  std::size_t off = 0;
  std::size_t bad = 0;
  for (std::size_t l = 0; l < e.level_count(); ++l) {
    const HeadLevel h = e.head_level(l);
    for (const TensorView* v : {&h.box, &h.cls}) {
      if (off + v->shape.elements() > golden.size()) return golden.size() + 1;
      for (std::size_t i = 0; i < v->shape.elements(); ++i)
        bad += v->data[i] != static_cast<std::int8_t>(golden[off + i]) ? 1 : 0;
      off += v->shape.elements();
    }
  }
  return bad;
}

}  // namespace parallax::perception::testing
