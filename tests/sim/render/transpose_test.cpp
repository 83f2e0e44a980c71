// The column caster's transposes (SIMD register blocks plus scalar edges) against the
// definition, on the frame size and on ragged sizes.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "sim_hal/render/transpose.hpp"

namespace parallax::sim {
namespace {

template <class T>
void check(int w, int h) {
  std::vector<T> col(static_cast<std::size_t>(w * h));
  for (std::size_t i = 0; i < col.size(); ++i)
    col[i] = static_cast<T>((i * 2654435761U) >> 7);
  std::vector<T> row(col.size());
  transpose_to_rows(col.data(), w, h, row.data());
  for (int u = 0; u < w; ++u) {
    for (int v = 0; v < h; ++v) {
      ASSERT_EQ(row[static_cast<std::size_t>(v * w + u)], col[static_cast<std::size_t>(u * h + v)])
          << w << "x" << h << " at " << u << "," << v;
    }
  }
}

TEST(Transpose, MatchesDefinition) {
  for (auto [w, h] : {std::pair{320, 240}, std::pair{37, 23}, std::pair{16, 16}, std::pair{50, 7},
                      std::pair{1, 33}}) {
    check<std::uint8_t>(w, h);
    check<std::uint16_t>(w, h);
    check<float>(w, h);
  }
}

}  // namespace
}  // namespace parallax::sim
