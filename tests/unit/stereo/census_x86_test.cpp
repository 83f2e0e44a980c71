// The x86-64 AVX2 census and Hamming costs equal the scalar definition, and the matcher gives
// the same disparities and counts with them as with its scalar path (MatcherConfig::simd =
// false), on random images and on the stage probe's rendered frame, for widths around the
// 32-pixel vectors, ROIs touching both borders, disparity counts that are not multiples of 16
// or 32, every window radius, the left border searched or not, with and without scanline
// optimisation. Skipped on a CPU without AVX2 and on other architectures.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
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

// The window sums' definition (census_x86.hpp): h_new = Σ_{o = −r..r} pcost[i + o · d],
// v += h_new − h, h = h_new, modulo 2^16, for the flat entries of columns [xa, xb].
void window_sums_reference(const std::uint8_t* pcost, int xa, int xb, int r, int d,
                           std::uint16_t* h, std::uint16_t* v) {
  for (std::size_t i = sz(xa) * sz(d); i < sz(xb + 1) * sz(d); ++i) {
    unsigned sum = 0;
    for (int o = -r; o <= r; ++o)
      sum += pcost[static_cast<std::ptrdiff_t>(i) + static_cast<std::ptrdiff_t>(o) * d];
    v[i] = static_cast<std::uint16_t>(v[i] + sum - h[i]);
    h[i] = static_cast<std::uint16_t>(sum);
  }
}

TEST(CensusX86, WindowSumsAvx512EqualAvx2AndTheDefinition) {
  if (!have_avx512_bitalg()) GTEST_SKIP() << "this CPU has no AVX-512 BW/VL/BITALG";
  Lcg rng{777};
  const std::vector<int> ds{16, 17, 24, 31, 32, 33, 35, 48, 63, 64, 65, 97, 112, 127, 128};
  struct Cols {
    int xa, xb;
  };
  const std::vector<Cols> cols{{0, 0}, {0, 1}, {3, 3}, {1, 6}, {2, 40}, {5, 70}, {0, 13}};
  constexpr int kGuard = 80;  // entries either side that must stay untouched
  int cases = 0;
  for (const int d : ds) {
    for (int r = 0; r <= 5; ++r) {
      for (const Cols& c : cols) {
        SCOPED_TRACE(::testing::Message()
                     << "d " << d << " r " << r << " columns " << c.xa << ".." << c.xb);
        // pcost columns −5 .. xb + 5, costs 0..48 (48: the most a pixel cost can be).
        std::vector<std::uint8_t> pcost(sz(c.xb + 11) * sz(d));
        for (std::uint8_t& b : pcost)
          b = static_cast<std::uint8_t>(rng.next() % 49U);
        const std::uint8_t* p0 = pcost.data() + 5 * sz(d);
        const std::size_t n = sz(c.xb + 1) * sz(d) + 2 * kGuard;
        std::vector<std::uint16_t> h_init(n);
        std::vector<std::uint16_t> v_init(n);
        for (std::size_t i = 0; i < n; ++i) {
          h_init[i] = static_cast<std::uint16_t>(rng.next() << 8U | rng.next());
          v_init[i] = static_cast<std::uint16_t>(rng.next() << 8U | rng.next());
        }
        std::vector<std::uint16_t> h[3] = {h_init, h_init, h_init};
        std::vector<std::uint16_t> v[3] = {v_init, v_init, v_init};
        window_sums_reference(p0, c.xa, c.xb, r, d, h[0].data() + kGuard, v[0].data() + kGuard);
        census_x86::window_sums_avx2(p0, c.xa, c.xb, r, d, h[1].data() + kGuard,
                                     v[1].data() + kGuard);
        census_x86::window_sums_avx512(p0, c.xa, c.xb, r, d, h[2].data() + kGuard,
                                       v[2].data() + kGuard);
        ASSERT_EQ(h[1], h[0]) << "AVX2";
        ASSERT_EQ(v[1], v[0]) << "AVX2";
        ASSERT_EQ(h[2], h[0]) << "AVX-512";
        ASSERT_EQ(v[2], v[0]) << "AVX-512";
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 15 * 6 * 7);
}

// census_matcher.cpp's select_row on 16-bit costs, written out plainly: the definition both
// SIMD selections must reproduce (winner, ties, checks and the float fit).
void select_row_reference(const std::uint16_t* cost, const std::uint32_t* tex_sum,
                          const census_x86::SelectParams& p, float* orow,
                          census_x86::SelectCounts& st) {
  const int d = p.d;
  constexpr std::uint32_t kInf = 0xFFFFFFFFU;
  for (int x = p.x0; x <= p.x1; ++x) {
    float& o = orow[x - p.x0];
    o = kNoDisparity;
    ++st.pixels;
    if (tex_sum[x] < p.tex_min) continue;
    ++st.textured;
    if (!p.search_left_border && x < d - 1) continue;
    const std::uint16_t* t = cost + sz(x) * sz(d);
    const int dmax = std::min(d - 1, x);
    if (dmax < 1) continue;
    int best = 0;
    for (int k = 1; k <= dmax; ++k)
      best = t[k] < t[best] ? k : best;
    const std::uint32_t c1 = t[best];
    std::uint32_t c2 = kInf;
    for (int k = 0; k <= dmax; ++k) {
      if (std::abs(k - best) > 1) c2 = std::min<std::uint32_t>(c2, t[k]);
    }
    if (c2 != kInf && static_cast<std::uint64_t>(c2) * sz(100 - p.uniqueness_percent) <
                          static_cast<std::uint64_t>(c1) * 100U) {
      continue;
    }
    if (p.lr_tolerance_px >= 0) {
      const int xr = x - best;
      int rd = 0;
      for (int k = 1; k <= std::min(d - 1, p.xb - xr); ++k) {
        rd = cost[sz(xr + k) * sz(d) + sz(k)] < cost[sz(xr + rd) * sz(d) + sz(rd)] ? k : rd;
      }
      if (std::abs(rd - best) > p.lr_tolerance_px) continue;
    }
    float disp = static_cast<float>(best);
    if (p.subpixel && best > 0 && best < dmax) {
      const auto cm = static_cast<float>(t[best - 1]);
      const auto c0 = static_cast<float>(t[best]);
      const auto cp = static_cast<float>(t[best + 1]);
      const float rise = std::max(cm, cp) - c0;
      if (rise > 0.0F) disp += 0.5F * (cm - cp) / rise;
    }
    o = disp;
    ++st.valid;
  }
}

// Aggregated costs like the matcher's: per column a V around a true disparity with noise, or
// (one column in four) few levels with many ties; scale 1 (small sums) or up to the largest
// 11 × 11 window sum (121 · 48).
std::vector<std::uint16_t> random_cost_volume(Lcg& rng, int columns, int d, int scale) {
  std::vector<std::uint16_t> cost(sz(columns) * sz(d) + 8);  // + 8: AVX2's last vector load
  for (int x = 0; x < columns; ++x) {
    const int truth = static_cast<int>(rng.next() % sz(d));
    const bool ties = rng.next() % 4U == 0U;
    const int base = static_cast<int>(rng.next() % 40U);
    for (int k = 0; k < d; ++k) {
      const int c = ties ? static_cast<int>(rng.next() % 4U)
                         : base + 3 * std::abs(k - truth) + static_cast<int>(rng.next() % 8U);
      cost[sz(x) * sz(d) + sz(k)] = static_cast<std::uint16_t>(std::min(c * scale, 121 * 48));
    }
  }
  return cost;
}

TEST(CensusX86, SelectRowAvx512EqualsAvx2AndTheDefinition) {
  if (!have_avx512_bitalg()) GTEST_SKIP() << "this CPU has no AVX-512 BW/VL/BITALG";
  Lcg rng{4242};
  const std::vector<int> ds{2,  3,  7,  8,  9,  15, 16,  17,  31,  32, 33,
                            35, 48, 63, 64, 65, 97, 100, 112, 127, 128};
  constexpr int kWidth = 300;
  int cases = 0;
  int valid = 0;
  for (const int d : ds) {
    for (const int scale : {1, 40}) {
      const std::vector<std::uint16_t> cost = random_cost_volume(rng, kWidth, d, scale);
      std::vector<std::uint32_t> tex(kWidth);
      for (std::uint32_t& t : tex)
        t = rng.next() % 100U;
      struct Cols {
        int x0, x1;
      };
      const std::vector<Cols> cols{{0, kWidth - 1}, {0, 0},         {1, 2},
                                   {5, 37},         {d + 3, d + 3}, {kWidth - 9, kWidth - 1}};
      for (const Cols& c : cols) {
        for (const int lr : {-1, 0, 1, 3}) {
          for (const int uniq : {0, 15, 33, 60, 99}) {
            for (int flags = 0; flags < 4; ++flags) {
              census_x86::SelectParams sp;
              sp.d = d;
              sp.x0 = c.x0;
              sp.x1 = c.x1;
              sp.xb = std::min(kWidth - 1, c.x1 + d - 1);
              sp.tex_min = 20;
              sp.uniqueness_percent = uniq;
              sp.lr_tolerance_px = lr;
              sp.subpixel = (flags & 1) != 0;
              sp.search_left_border = (flags & 2) != 0;
              SCOPED_TRACE(::testing::Message()
                           << "d " << d << " scale " << scale << " columns " << c.x0 << ".." << c.x1
                           << " lr " << lr << " uniqueness " << uniq << " subpixel " << sp.subpixel
                           << " left border " << sp.search_left_border);
              const std::size_t n = sz(c.x1 - c.x0 + 1);
              std::vector<float> out[3];
              census_x86::SelectCounts st[3];
              std::vector<std::uint32_t> right_best[2];
              for (int path = 0; path < 3; ++path) {
                out[path].assign(n, -7.0F);
                st[path] = census_x86::SelectCounts{3, 2, 1};  // the counts accumulate
              }
              for (int path = 1; path < 3; ++path)
                right_best[path - 1].assign(kWidth + 128 + 8, 0xA5A5A5A5U);
              select_row_reference(cost.data(), tex.data(), sp, out[0].data(), st[0]);
              census_x86::select_row_avx2(cost.data(), tex.data(), sp, right_best[0].data(),
                                          out[1].data(), st[1]);
              census_x86::select_row_avx512(cost.data(), tex.data(), sp, right_best[1].data(),
                                            out[2].data(), st[2]);
              for (int path = 1; path < 3; ++path) {
                SCOPED_TRACE(path == 1 ? "AVX2" : "AVX-512");
                ASSERT_EQ(st[path].pixels, st[0].pixels);
                ASSERT_EQ(st[path].textured, st[0].textured);
                ASSERT_EQ(st[path].valid, st[0].valid);
                for (std::size_t i = 0; i < n; ++i) {
                  ASSERT_EQ(std::memcmp(&out[path][i], &out[0][i], sizeof(float)), 0)
                      << "column " << c.x0 + static_cast<int>(i) << ": " << out[path][i]
                      << " instead of " << out[0][i];
                }
              }
              if (lr >= 0) {
                const int xr_lo = std::max(0, c.x0 - (d - 1));
                for (int xr = xr_lo; xr <= sp.xb; ++xr) {
                  ASSERT_EQ(right_best[1][sz(xr - xr_lo)], right_best[0][sz(xr - xr_lo)])
                      << "right winner of column " << xr;
                }
              }
              ++cases;
              valid += st[0].valid - 1;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 21 * 2 * 6 * 4 * 5 * 4);
  // Comparing rejections only proves little: many pixels must pass every check.
  EXPECT_GT(valid, cases * 5);
}

#else

TEST(CensusX86, CostsEqualTheScalarDefinition) {
  GTEST_SKIP() << "the AVX2 census is x86-64 only";
}

#endif

}  // namespace
}  // namespace parallax::perception
