// The NEON census and Hamming costs (aarch64) equal the scalar definition on random images:
// 7×7 census with rows and columns clamped at the border, bit set where the neighbour is
// darker than the centre, cost = popcount(L(x) ^ R(x − k)) for k <= x, else 48. Widths around
// the 16-pixel vectors, column ranges touching both borders, disparity counts that are not
// multiples of 16, rows at the top and bottom (clamped).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "firmware/perception/stereo/census_neon.hpp"
#include "tests/unit/stereo/census_reference.hpp"

namespace parallax::perception {
namespace {

#if defined(PARALLAX_STEREO_NEON_CENSUS)

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

using testing::census_at;

TEST(CensusNeon, CostsEqualTheScalarDefinition) {
  std::uint32_t state = 12345;
  auto next = [&state] {
    state = state * 1664525U + 1013904223U;
    return state >> 24U;
  };
  struct Case {
    int w, h, pa, pb, d, y;
  };
  const std::vector<Case> cases{{40, 9, 0, 39, 64, 0},    {40, 9, 5, 20, 16, 8},
                                {17, 7, 0, 16, 2, 3},     {16, 7, 0, 15, 33, 3},
                                {15, 7, 2, 14, 17, 6},    {100, 11, 30, 99, 128, 5},
                                {320, 12, 0, 319, 64, 1}, {320, 12, 200, 260, 48, 10},
                                {23, 5, 22, 22, 7, 2},    {64, 8, 3, 60, 31, 4}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "w " << c.w << " pa " << c.pa << " pb " << c.pb << " d "
                                      << c.d << " y " << c.y);
    std::vector<std::uint8_t> left(sz(c.w) * sz(c.h));
    std::vector<std::uint8_t> right(left.size());
    for (std::size_t i = 0; i < left.size(); ++i) {
      // Few grey levels, so equal neighbours (not darker) occur often.
      left[i] = static_cast<std::uint8_t>(next() % 6U * 40U);
      right[i] = static_cast<std::uint8_t>(next());
    }
    const GreyView lv{left.data(), c.w, c.h, static_cast<std::size_t>(c.w)};
    const GreyView rv{right.data(), c.w, c.h, static_cast<std::size_t>(c.w)};
    const std::size_t stride = census_neon::plane_stride(c.w);
    std::vector<std::uint8_t> planes(2 * census_neon::kPlanes * stride, 0xA5);
    std::uint8_t* pl = planes.data();
    std::uint8_t* pr = pl + census_neon::kPlanes * stride;
    census_neon::census_planes(lv, c.y, c.pa, c.pb, false, pl, stride);
    census_neon::census_planes(rv, c.y, std::max(0, c.pa - c.d + 1), c.pb, true, pr, stride);
    std::vector<std::uint8_t> cost(sz(c.w) * sz(c.d) + 16, 0);
    census_neon::pixel_costs(pl, pr, stride, c.w, c.pa, c.pb, c.d, cost.data());
    for (int x = c.pa; x <= c.pb; ++x) {
      const std::uint64_t l = census_at(left, c.w, c.h, c.y, x);
      for (int k = 0; k < c.d; ++k) {
        const int want = k <= x ? std::popcount(l ^ census_at(right, c.w, c.h, c.y, x - k)) : 48;
        ASSERT_EQ(cost[sz(x) * sz(c.d) + sz(k)], want) << "x " << x << " k " << k;
      }
    }
  }
}

#else

TEST(CensusNeon, CostsEqualTheScalarDefinition) {
  GTEST_SKIP() << "the NEON census is aarch64 only; the scalar matcher runs here";
}

#endif

}  // namespace
}  // namespace parallax::perception
