// The x86-64 AVX2 census and Hamming costs equal the scalar definition, and the matcher gives
// the same disparities and counts with them as with its scalar path (MatcherConfig::simd =
// false), on random images and on the stage probe's rendered frame, for widths around the
// 32-pixel vectors, ROIs touching both borders, disparity counts that are not multiples of 16
// or 32, every window radius, the left border searched or not, with and without scanline
// optimisation. Skipped on a CPU without AVX2 and on other architectures.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/perception/stereo/census_matcher.hpp"
#include "firmware/perception/stereo/census_x86.hpp"
#include "tests/unit/stereo/census_reference.hpp"
#include "tests/unit/stereo/synthetic_pair.hpp"

namespace parallax::perception {
namespace {

#if defined(PARALLAX_STEREO_X86_CENSUS)

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

bool have_avx2() {
  return __builtin_cpu_supports("avx2");
}

bool have_avx512_bitalg() {
  return have_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bitalg");
}

struct Lcg {
  std::uint32_t state;
  std::uint32_t next() {
    state = state * 1664525U + 1013904223U;
    return state >> 24U;
  }
};

using testing::census_at;

census_x86::CensusRows rows_of(const std::vector<std::uint8_t>& img, int w, int h, int y) {
  census_x86::CensusRows rows{};
  for (int k = -3; k <= 3; ++k)
    rows.row[k + 3] = img.data() + sz(std::clamp(y + k, 0, h - 1)) * sz(w);
  rows.width_px = w;
  return rows;
}

TEST(CensusX86, CostsEqualTheScalarDefinition) {
  if (!have_avx2()) GTEST_SKIP() << "this CPU has no AVX2; the scalar matcher runs here";
  Lcg rng{12345};
  struct Case {
    int w, h, pa, pb, d, y;
  };
  const std::vector<Case> cases{
      {40, 9, 0, 39, 64, 0},     {40, 9, 5, 20, 16, 8},       {17, 7, 0, 16, 2, 3},
      {16, 7, 0, 15, 33, 3},     {15, 7, 2, 14, 17, 6},       {100, 11, 30, 99, 128, 5},
      {320, 12, 0, 319, 64, 1},  {320, 12, 200, 260, 48, 10}, {23, 5, 22, 22, 7, 2},
      {64, 8, 3, 60, 31, 4},     {38, 7, 0, 37, 35, 3},       {39, 7, 0, 38, 33, 6},
      {71, 9, 0, 70, 97, 4},     {160, 9, 0, 159, 33, 8},     {80, 9, 1, 79, 35, 0},
      {200, 9, 40, 190, 113, 4}, {96, 9, 0, 95, 112, 2},      {300, 9, 0, 299, 127, 3},
      {38, 7, 1, 36, 20, 2},     {39, 7, 2, 38, 33, 1},       {70, 9, 0, 69, 64, 8},
      {41, 7, 0, 40, 9, 3}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "w " << c.w << " pa " << c.pa << " pb " << c.pb << " d "
                                      << c.d << " y " << c.y);
    std::vector<std::uint8_t> left(sz(c.w) * sz(c.h));
    std::vector<std::uint8_t> right(left.size());
    for (std::size_t i = 0; i < left.size(); ++i) {
      // Few grey levels, so equal neighbours (not darker) occur often; and the full range, so
      // the signed compare of bytes either side of 128 is exercised.
      left[i] = static_cast<std::uint8_t>(rng.next() % 6U * 51U);
      right[i] = static_cast<std::uint8_t>(rng.next());
    }
    const std::size_t stride = census_x86::plane_stride(c.w);
    std::vector<std::uint8_t> planes(2 * census_x86::kPlanes * stride, 0xA5);
    std::uint8_t* pl = planes.data();
    std::uint8_t* pr = pl + census_x86::kPlanes * stride;
    census_x86::census_planes_avx2(rows_of(left, c.w, c.h, c.y), c.pa, c.pb, false, pl, stride);
    census_x86::census_planes_avx2(rows_of(right, c.w, c.h, c.y), std::max(0, c.pa - c.d + 1), c.pb,
                                   true, pr, stride);
    std::vector<std::uint8_t> cost(sz(c.w) * sz(c.d) + census_x86::kCostPadBytes, 0);
    std::vector<std::uint8_t> cost512(cost.size(), 0);
    census_x86::pixel_costs_avx2(pl, pr, stride, c.w, c.pa, c.pb, c.d, cost.data());
    if (have_avx512_bitalg()) {
      census_x86::pixel_costs_avx512bitalg(pl, pr, stride, c.w, c.pa, c.pb, c.d, cost512.data());
    }
    for (int x = c.pa; x <= c.pb; ++x) {
      const std::uint64_t l = census_at(left, c.w, c.h, c.y, x);
      for (int k = 0; k < c.d; ++k) {
        const int want = k <= x ? std::popcount(l ^ census_at(right, c.w, c.h, c.y, x - k)) : 48;
        ASSERT_EQ(cost[sz(x) * sz(c.d) + sz(k)], want) << "x " << x << " k " << k;
        if (have_avx512_bitalg()) {
          ASSERT_EQ(cost512[sz(x) * sz(c.d) + sz(k)], want) << "AVX-512, x " << x << " k " << k;
        }
      }
    }
  }
}

struct Pair {
  std::vector<std::uint8_t> left, right;
  int w = 0, h = 0;
};

// The probe's rendered frame (the demo room, tests/budget/probe_frame.pgm): a binary PGM,
// left and right images side by side.
Pair probe_pair() {
  Pair p;
  std::ifstream f(PARALLAX_PROBE_FRAME, std::ios::binary);
  std::string magic;
  int w2 = 0, h = 0, maxval = 0;
  f >> magic >> w2 >> h >> maxval;
  f.get();
  if (magic != "P5" || w2 <= 0 || h <= 0 || maxval != 255 || w2 % 2 != 0) return p;
  std::vector<std::uint8_t> sbs(sz(w2) * sz(h));
  f.read(reinterpret_cast<char*>(sbs.data()), static_cast<std::streamsize>(sbs.size()));
  if (!f) return p;
  p.w = w2 / 2;
  p.h = h;
  p.left.resize(sz(p.w) * sz(h));
  p.right.resize(p.left.size());
  for (int y = 0; y < h; ++y) {
    std::memcpy(&p.left[sz(y) * sz(p.w)], &sbs[sz(y) * sz(w2)], sz(p.w));
    std::memcpy(&p.right[sz(y) * sz(p.w)], &sbs[sz(y) * sz(w2) + sz(p.w)], sz(p.w));
  }
  return p;
}

Pair random_pair(int w, int h, std::uint32_t seed) {
  Pair p;
  p.w = w;
  p.h = h;
  Lcg rng{seed};
  p.left.resize(sz(w) * sz(h));
  p.right.resize(p.left.size());
  for (std::size_t i = 0; i < p.left.size(); ++i) {
    p.left[i] = static_cast<std::uint8_t>(rng.next());
    p.right[i] = static_cast<std::uint8_t>(rng.next() % 4U * 60U);
  }
  return p;
}

Pair texture_pair(int w, int h, std::uint32_t seed) {
  Pair p;
  p.w = w;
  p.h = h;
  const test::Texture tex(seed);
  test::make_pair(
      tex, w, h, [w](int x, int) { return x < w / 2 ? 9.0 : 23.5; }, p.left, p.right);
  return p;
}

// The matcher's output and counts with the SIMD paths (AVX-512 costs where the CPU has them,
// AVX2 costs) and with the scalar one, bit for bit. Returns the valid pixels.
int expect_paths_equal(const Pair& p, MatcherConfig cfg, PixelRect roi) {
  SCOPED_TRACE(::testing::Message()
               << "w " << p.w << " roi " << roi.x0 << ".." << roi.x1 << " × " << roi.y0 << ".."
               << roi.y1 << " d " << cfg.max_disparity_px << " r " << cfg.window_radius_px
               << " left border " << cfg.search_left_border << " scanline " << cfg.scanline);
  const GreyView lv{p.left.data(), p.w, p.h, sz(p.w)};
  const GreyView rv{p.right.data(), p.w, p.h, sz(p.w)};
  constexpr int kScalar = 2;
  std::vector<float> out[3];
  MatchStats st[3];
  for (int path = 0; path < 3; ++path) {
    cfg.simd = path != kScalar;
    cfg.avx512 = path == 0;
    CensusMatcher m;
    EXPECT_EQ(m.init(p.w, cfg), StereoStatus::kOk);
    out[path].assign(sz(p.w) * sz(p.h), -7.0F);
    EXPECT_EQ(m.match(lv, rv, roi, DisparityView{out[path].data(), p.w, p.h, sz(p.w)}, &st[path]),
              StereoStatus::kOk);
  }
  for (int path = 0; path < kScalar; ++path) {
    SCOPED_TRACE(path == 0 ? "AVX-512 costs" : "AVX2 costs");
    EXPECT_EQ(st[path].pixels, st[kScalar].pixels);
    EXPECT_EQ(st[path].textured, st[kScalar].textured);
    EXPECT_EQ(st[path].valid, st[kScalar].valid);
    int differ = 0;
    for (std::size_t i = 0; i < out[path].size(); ++i)
      differ += std::memcmp(&out[path][i], &out[kScalar][i], sizeof(float)) != 0 ? 1 : 0;
    EXPECT_EQ(differ, 0) << "pixels whose disparity differs from the scalar path";
  }
  return st[kScalar].valid;
}

TEST(CensusX86, MatcherEqualsScalarPath) {
  if (!have_avx2()) GTEST_SKIP() << "this CPU has no AVX2; the scalar matcher runs here";
  const Pair probe = probe_pair();
  ASSERT_GT(probe.w, 0) << "cannot read " << PARALLAX_PROBE_FRAME;
  const std::vector<Pair> pairs{probe, random_pair(45, 20, 7), random_pair(97, 24, 8),
                                texture_pair(160, 40, 3), texture_pair(200, 30, 4)};
  struct Setting {
    int d, r;
    bool left_border, scanline;
  };
  const std::vector<Setting> settings{
      {64, 3, true, false},  {33, 2, true, false}, {35, 2, false, false},
      {17, 0, true, false},  {2, 1, true, false},  {40, 1, false, false},
      {128, 5, true, false}, {48, 4, true, true},  {31, 3, false, true}};
  int cases = 0;
  int cases_with_matches = 0;
  for (const Pair& p : pairs) {
    const std::vector<PixelRect> rois{{0, 0, p.w - 1, p.h - 1},
                                      {3, 2, p.w / 2, p.h - 1},
                                      {p.w / 3, p.h / 4, p.w - 1, p.h / 2},
                                      {p.w - 20, 0, p.w + 30, 9}};
    for (const Setting& s : settings) {
      MatcherConfig cfg;
      cfg.max_disparity_px = s.d;
      cfg.window_radius_px = s.r;
      cfg.search_left_border = s.left_border;
      cfg.scanline = s.scanline;
      cfg.texture_min_grey = 0.5F;
      for (const PixelRect& roi : rois) {
        ++cases;
        cases_with_matches += expect_paths_equal(p, cfg, roi) > 0 ? 1 : 0;
      }
    }
  }
  // Comparing maps without matches proves nothing: most cases must have some.
  EXPECT_GT(cases_with_matches, cases * 3 / 4) << cases << " cases";
}

#else

TEST(CensusX86, CostsEqualTheScalarDefinition) {
  GTEST_SKIP() << "the AVX2 census is x86-64 only";
}

#endif

}  // namespace
}  // namespace parallax::perception
