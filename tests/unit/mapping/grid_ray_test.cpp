#include "firmware/mapping/grid_ray.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace parallax::mapping {
namespace {

struct Visited {
  int i;
  int j;
  double t;
  bool end;
};

std::vector<Visited> walk(double x0, double y0, double x1, double y1, int side = 64,
                          int max_steps = 1000) {
  std::vector<Visited> v;
  traverse_ray(x0, y0, x1, y1, side, max_steps, [&](int i, int j, double t, bool end) {
    v.push_back({i, j, t, end});
    return true;
  });
  return v;
}

TEST(GridRay, AnAxisAlignedRayVisitsEveryCellFromStartToEndInOrder) {
  const auto v = walk(0.5, 0.5, 5.5, 0.5);
  ASSERT_EQ(v.size(), 6U);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(v[k].i, k);
    EXPECT_EQ(v[k].j, 0);
    EXPECT_EQ(v[k].end, k == 5);
  }
  EXPECT_DOUBLE_EQ(v[0].t, 0.0);
  EXPECT_DOUBLE_EQ(v[1].t, 0.1);  // enters cell 1 at x = 1.0, a tenth of the way
}

TEST(GridRay, AnObliqueRayIsAFourConnectedPathWithNonDecreasingEntryParameter) {
  for (const auto& [x0, y0, x1, y1] :
       std::vector<std::array<double, 4>>{{0.2, 0.3, 13.7, 9.9},
                                          {20.9, 3.1, 2.2, 17.6},
                                          {30.5, 30.5, 30.6, 2.4},
                                          {10.0, 10.0, 20.0, 20.0},
                                          {5.01, 40.99, 41.2, 39.3}}) {
    const auto v = walk(x0, y0, x1, y1);
    ASSERT_FALSE(v.empty());
    EXPECT_EQ(v.front().i, static_cast<int>(std::floor(x0)));
    EXPECT_EQ(v.front().j, static_cast<int>(std::floor(y0)));
    EXPECT_EQ(v.back().i, static_cast<int>(std::floor(x1)));
    EXPECT_EQ(v.back().j, static_cast<int>(std::floor(y1)));
    EXPECT_TRUE(v.back().end);
    const auto expected =
        std::abs(static_cast<int>(std::floor(x1)) - static_cast<int>(std::floor(x0))) +
        std::abs(static_cast<int>(std::floor(y1)) - static_cast<int>(std::floor(y0))) + 1;
    EXPECT_EQ(static_cast<int>(v.size()), expected);
    for (std::size_t k = 1; k < v.size(); ++k) {
      EXPECT_EQ(std::abs(v[k].i - v[k - 1].i) + std::abs(v[k].j - v[k - 1].j), 1);
      EXPECT_GE(v[k].t, v[k - 1].t);
      EXPECT_LE(v[k].t, 1.0);
      EXPECT_FALSE(v[k - 1].end);
    }
  }
}

TEST(GridRay, TheWalkStopsAtTheWindowEdgeAndAtTheStepBound) {
  const auto out = walk(60.5, 10.5, 80.5, 10.5, 64);
  ASSERT_EQ(out.size(), 4U);  // cells 60..63
  EXPECT_FALSE(out.back().end);
  EXPECT_EQ(walk(0.5, 0.5, 50.5, 0.5, 64, 7).size(), 7U);
  EXPECT_TRUE(walk(-3.5, 0.5, -1.0, 0.5, 64).empty());  // starts outside
}

TEST(GridRay, NonFiniteOrHugeEndpointsVisitNothing) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(walk(kNan, 0.5, 3.5, 0.5).empty());
  EXPECT_TRUE(walk(0.5, 0.5, kInf, 0.5).empty());
  EXPECT_TRUE(walk(0.5, 0.5, 1e12, 0.5).empty());
}

TEST(GridRay, ASegmentInsideOneCellVisitsThatCellAsItsEnd) {
  const auto v = walk(3.2, 4.7, 3.9, 4.1);
  ASSERT_EQ(v.size(), 1U);
  EXPECT_TRUE(v[0].end);
}

}  // namespace
}  // namespace parallax::mapping
