#include "firmware/perception/stereo/census_matcher.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "firmware/perception/stereo/census_neon.hpp"
#include "firmware/perception/stereo/census_x86.hpp"

namespace parallax::perception {

namespace {

inline int clampi(int v, int lo, int hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

bool config_ok(const MatcherConfig& c) {
  return c.max_disparity_px >= 2 && c.max_disparity_px <= kMaxDisparityCandidates &&
         c.window_radius_px >= 0 && c.window_radius_px <= kMaxWindowRadius &&
         c.uniqueness_percent >= 0 && c.uniqueness_percent < 100 && c.p1 >= 0 && c.p2 >= c.p1 &&
         c.p2 < 4096 && std::isfinite(c.texture_min_grey);
}

#if defined(PARALLAX_STEREO_X86_CENSUS)
bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

bool cpu_has_avx512_bitalg() {
  static const bool has =
      cpu_has_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bitalg");
  return has;
}
#endif

}  // namespace

StereoStatus CensusMatcher::init(int max_width_px, const MatcherConfig& config) {
  max_width_px_ = 0;
  if (max_width_px <= 0 || max_width_px > 8192 || !config_ok(config)) {
    return StereoStatus::kBadInput;
  }
  const auto w = static_cast<std::size_t>(max_width_px);
  const auto d = static_cast<std::size_t>(config.max_disparity_px);
  const auto k = 2 * static_cast<std::size_t>(config.window_radius_px) + 1;
  census_l_.assign(w, 0);
  census_r_.assign(w, 0);
  // + 2 · kMaxWindowRadius columns: the AVX2 path's replicated border columns; + 32: the SIMD
  // cost rows' last vector store.
  pixel_cost_.assign((w + 2 * static_cast<std::size_t>(kMaxWindowRadius)) * d + 32, 0);
  right_best_.assign(w + static_cast<std::size_t>(kMaxDisparityCandidates) + 8, 0);
#if defined(PARALLAX_STEREO_NEON_CENSUS)
  census_planes_.assign(2 * census_neon::kPlanes * census_neon::plane_stride(max_width_px), 0);
#elif defined(PARALLAX_STEREO_X86_CENSUS)
  census_planes_.assign(2 * census_x86::kPlanes * census_x86::plane_stride(max_width_px), 0);
#endif
  h_ring_.assign(k * w * d, 0);
  v_sum_.assign(w * d + 8, 0);  // + 8: the AVX2 select's last vector load
  tex_ring_.assign(k * w, 0);
  tex_sum_.assign(w, 0);
  grad_.assign(w + 2 * static_cast<std::size_t>(kGradOffset), 0);
  sgm_prev_.assign(w * d, 0);
  sgm_lr_.assign(w * d, 0);
  sgm_total_.assign(w * d, 0);
  cfg_ = config;
  init_disparities_ = config.max_disparity_px;
  init_radius_ = config.window_radius_px;
  d_ = config.max_disparity_px;
  r_ = config.window_radius_px;
  set_simd();
  max_width_px_ = max_width_px;
  return StereoStatus::kOk;
}

StereoStatus CensusMatcher::reconfigure(const MatcherConfig& config) {
  if (!initialised()) return StereoStatus::kNotInitialised;
  if (!config_ok(config) || config.max_disparity_px > init_disparities_ ||
      config.window_radius_px > init_radius_) {
    return StereoStatus::kBadInput;
  }
  cfg_ = config;
  d_ = config.max_disparity_px;
  r_ = config.window_radius_px;
  set_simd();
  return StereoStatus::kOk;
}

void CensusMatcher::set_simd() {
#if defined(PARALLAX_STEREO_X86_CENSUS)
  use_avx2_ = cfg_.simd && cpu_has_avx2();
  use_avx512_ = use_avx2_ && cfg_.avx512 && cpu_has_avx512_bitalg();
#else
  use_avx2_ = false;
  use_avx512_ = false;
#endif
}

// 7×7 census of row y (rows clamped to the image), columns [xa, xb]: bit set where the
// neighbour is darker than the centre. Columns are clamped at the image border.
void CensusMatcher::census_row(const GreyView& img, int y, int xa, int xb,
                               std::uint64_t* out) const {
  const int w = img.width_px;
  const int h = img.height_px;
  const std::uint8_t* rows[2 * kCensusRadius + 1];
  for (int k = -kCensusRadius; k <= kCensusRadius; ++k) {
    rows[k + kCensusRadius] = img.row(clampi(y + k, 0, h - 1));
  }
  const std::uint8_t* centre = rows[kCensusRadius];
  // Interior columns need no clamping (vectorisable); the border ones do.
  const int ia = std::max(xa, kCensusRadius);
  const int ib = std::min(xb, w - 1 - kCensusRadius);
  for (int x = xa; x <= xb; ++x)
    out[x] = 0;
  for (int dy = 0; dy <= 2 * kCensusRadius; ++dy) {
    const std::uint8_t* rr = rows[dy];
    for (int dx = -kCensusRadius; dx <= kCensusRadius; ++dx) {
      if (dy == kCensusRadius && dx == 0) continue;
      for (int x = ia; x <= ib; ++x) {
        out[x] = (out[x] << 1U) | static_cast<std::uint64_t>(rr[x + dx] < centre[x]);
      }
      for (int x = xa; x <= xb && x < ia; ++x) {
        const int xx = clampi(x + dx, 0, w - 1);
        out[x] = (out[x] << 1U) | static_cast<std::uint64_t>(rr[xx] < centre[x]);
      }
      for (int x = std::max(xa, ib + 1); x <= xb; ++x) {
        const int xx = clampi(x + dx, 0, w - 1);
        out[x] = (out[x] << 1U) | static_cast<std::uint64_t>(rr[xx] < centre[x]);
      }
    }
  }
}

// Hamming cost of every candidate of pixel-cost columns [pa, pb] of image row y_img into
// pixel_cost_[x·d + disparity], 48 for candidates beyond the left border: the definition the
// SIMD paths reproduce.
void CensusMatcher::scalar_pixel_costs(int y_img, int pa, int pb, const GreyView& left,
                                       const GreyView& right) {
  const int d = d_;
  census_row(left, y_img, pa, pb, census_l_.data());
  census_row(right, y_img, std::max(0, pa - d + 1), pb, census_r_.data());

  const std::uint64_t* cl = census_l_.data();
  const std::uint64_t* cr = census_r_.data();
  for (int x = pa; x <= pb; ++x) {
    std::uint8_t* p = &pixel_cost_[static_cast<std::size_t>(x) * static_cast<std::size_t>(d)];
    const int dmax = std::min(d - 1, x);
    const std::uint64_t c = cl[x];
    for (int k = 0; k <= dmax; ++k) {
      p[k] = static_cast<std::uint8_t>(std::popcount(c ^ cr[x - k]));
    }
    for (int k = dmax + 1; k < d; ++k)
      p[k] = static_cast<std::uint8_t>(kCensusBits);
  }
}

// Running horizontal window sums of pixel_cost_ (columns [pa, pb], replicated beyond) for
// columns [xa, xb] into h_out and v_sum_ (leaving row out, new row in).
void CensusMatcher::scalar_window_sums(int xa, int xb, int pa, int pb, std::uint16_t* h_out) {
  const int d = d_;
  const int r = r_;
  // Running horizontal sum with replicated border columns.
  std::uint16_t acc[kMaxDisparityCandidates];
  for (int k = 0; k < d; ++k)
    acc[k] = 0;
  for (int o = -r; o <= r; ++o) {
    const std::uint8_t* p = &pixel_cost_[static_cast<std::size_t>(clampi(xa + o, pa, pb)) *
                                         static_cast<std::size_t>(d)];
    for (int k = 0; k < d; ++k)
      acc[k] = static_cast<std::uint16_t>(acc[k] + p[k]);
  }
  for (int x = xa; x <= xb; ++x) {
    std::uint16_t* hrow = h_out + static_cast<std::size_t>(x) * static_cast<std::size_t>(d);
    std::uint16_t* v = &v_sum_[static_cast<std::size_t>(x) * static_cast<std::size_t>(d)];
    for (int k = 0; k < d; ++k) {
      v[k] = static_cast<std::uint16_t>(v[k] + acc[k] - hrow[k]);  // leaving row out, new in
      hrow[k] = acc[k];
    }
    if (x == xb) break;
    const std::uint8_t* add = &pixel_cost_[static_cast<std::size_t>(clampi(x + r + 1, pa, pb)) *
                                           static_cast<std::size_t>(d)];
    const std::uint8_t* sub =
        &pixel_cost_[static_cast<std::size_t>(clampi(x - r, pa, pb)) * static_cast<std::size_t>(d)];
    for (int k = 0; k < d; ++k)
      acc[k] = static_cast<std::uint16_t>(acc[k] + add[k] - sub[k]);
  }
}

// Horizontal window sums of the Hamming costs of image row y_img for left columns
// [xa, xb] (into h_out[x·d + disparity]) and of the texture measure (into t_out[x]).
void CensusMatcher::cost_row(int y_img, int xa, int xb, const GreyView& left, const GreyView& right,
                             std::uint16_t* h_out, std::uint16_t* t_out) {
  const int w = left.width_px;
  const int r = r_;
  const int pa = std::max(0, xa - r);  // pixel-cost columns
  const int pb = std::min(w - 1, xb + r);
  bool summed = false;  // the window sums done with the pixel costs
#if defined(PARALLAX_STEREO_NEON_CENSUS)
  const int d = d_;
  const std::size_t stride = census_neon::plane_stride(max_width_px_);
  std::uint8_t* planes_l = census_planes_.data();
  std::uint8_t* planes_r = planes_l + census_neon::kPlanes * stride;
  census_neon::census_planes(left, y_img, pa, pb, false, planes_l, stride);
  census_neon::census_planes(right, y_img, std::max(0, pa - d + 1), pb, true, planes_r, stride);
  census_neon::pixel_costs(planes_l, planes_r, stride, w, pa, pb, d, pixel_cost_.data());
#elif defined(PARALLAX_STEREO_X86_CENSUS)
  if (use_avx2_) {
    summed = x86_costs(y_img, xa, xb, pa, pb, left, right, h_out);
  } else {
    scalar_pixel_costs(y_img, pa, pb, left, right);
  }
#else
  scalar_pixel_costs(y_img, pa, pb, left, right);
#endif
  if (!summed) scalar_window_sums(xa, xb, pa, pb, h_out);
  texture_sums(y_img, xa, xb, left, t_out);
}

bool CensusMatcher::x86_costs(int y_img, int xa, int xb, int pa, int pb, const GreyView& left,
                              const GreyView& right, std::uint16_t* h_out) {
#if defined(PARALLAX_STEREO_X86_CENSUS)
  const int w = left.width_px;
  const int d = d_;
  const int r = r_;
  const std::size_t stride = census_x86::plane_stride(max_width_px_);
  std::uint8_t* planes_l = census_planes_.data();
  std::uint8_t* planes_r = planes_l + census_x86::kPlanes * stride;
  census_x86::CensusRows rows_l{};
  census_x86::CensusRows rows_r{};
  for (int k = -kCensusRadius; k <= kCensusRadius; ++k) {
    const int yy = clampi(y_img + k, 0, left.height_px - 1);
    rows_l.row[k + kCensusRadius] = left.row(yy);
    rows_r.row[k + kCensusRadius] = right.row(yy);
  }
  rows_l.width_px = w;
  rows_r.width_px = w;
  census_x86::census_planes_avx2(rows_l, pa, pb, false, planes_l, stride);
  census_x86::census_planes_avx2(rows_r, std::max(0, pa - d + 1), pb, true, planes_r, stride);
  // d >= 16: the window sums are vectorised over the flat row (x · d + k), reading the
  // columns x − r .. x + r unclamped, so the costs sit kMaxWindowRadius columns into the
  // buffer and the image's border columns are replicated on each side.
  const bool vector_sums = d >= 16;
  const std::size_t du = static_cast<std::size_t>(d);
  std::uint8_t* pc = pixel_cost_.data() + (vector_sums ? kMaxWindowRadius * du : 0U);
  if (use_avx512_) {
    census_x86::pixel_costs_avx512bitalg(planes_l, planes_r, stride, w, pa, pb, d, pc);
  } else {
    census_x86::pixel_costs_avx2(planes_l, planes_r, stride, w, pa, pb, d, pc);
  }
  if (!vector_sums) return false;
  for (int x = xa - r; x < pa; ++x)
    std::memcpy(pc + static_cast<std::ptrdiff_t>(x) * d, pc + static_cast<std::size_t>(pa) * du,
                du);
  for (int x = pb + 1; x <= xb + r; ++x)
    std::memcpy(pc + static_cast<std::size_t>(x) * du, pc + static_cast<std::size_t>(pb) * du, du);
  if (use_avx512_) {
    census_x86::window_sums_avx512(pc, xa, xb, r, d, h_out, v_sum_.data());
  } else {
    census_x86::window_sums_avx2(pc, xa, xb, r, d, h_out, v_sum_.data());
  }
  return true;
#else
  (void)y_img, (void)xa, (void)xb, (void)pa, (void)pb, (void)left, (void)right, (void)h_out;
  return false;
#endif
}

// Texture: |I(x+1) − I(x−1)| summed over the window's columns. The gradients of columns
// xa − r .. xb + r + 1 first (clamped only at the border, so the interior vectorises).
void CensusMatcher::texture_sums(int y_img, int xa, int xb, const GreyView& left,
                                 std::uint16_t* t_out) {
  const int w = left.width_px;
  const int r = r_;
  const std::uint8_t* row = left.row(clampi(y_img, 0, left.height_px - 1));
  std::uint16_t* g = grad_.data() + kGradOffset;  // g[x], x from −kGradOffset
  auto grad = [&](int x) -> std::uint16_t {
    const int xc = clampi(x, 0, w - 1);
    return static_cast<std::uint16_t>(std::abs(static_cast<int>(row[clampi(xc + 1, 0, w - 1)]) -
                                               static_cast<int>(row[clampi(xc - 1, 0, w - 1)])));
  };
  const int ga = xa - r;
  const int gb = xb + r + 1;
  for (int x = ga; x <= gb && x < 1; ++x)
    g[x] = grad(x);
  for (int x = std::max(ga, 1); x <= std::min(gb, w - 2); ++x) {
    g[x] = static_cast<std::uint16_t>(
        std::abs(static_cast<int>(row[x + 1]) - static_cast<int>(row[x - 1])));
  }
  for (int x = std::max(std::max(ga, 1), w - 1); x <= gb; ++x)
    g[x] = grad(x);
  std::uint32_t t = 0;
  for (int o = -r; o <= r; ++o)
    t += g[xa + o];
  for (int x = xa; x <= xb; ++x) {
    tex_sum_[static_cast<std::size_t>(x)] += t - t_out[x];
    t_out[x] = static_cast<std::uint16_t>(t);
    t = t + g[x + r + 1] - g[x - r];
  }
}

// Scanline optimisation of the aggregated costs in v_sum_ for columns [xa, xb]:
// sgm_total_ = L→ + L← + L↓ (SGM recurrences with penalties p1, p2).
void CensusMatcher::scanline_row(int xa, int xb, bool first_row) {
  const int d = d_;
  const auto du = static_cast<std::size_t>(d);
  const std::uint32_t p1 = static_cast<std::uint32_t>(cfg_.p1);
  const std::uint32_t p2 = static_cast<std::uint32_t>(cfg_.p2);
  // Recurrence on one candidate vector given the previous path vector `prev`.
  auto step = [&](const std::uint16_t* cost, const std::uint16_t* prev, std::uint16_t* out) {
    std::uint32_t prev_min = std::numeric_limits<std::uint32_t>::max();
    for (int k = 0; k < d; ++k)
      prev_min = std::min<std::uint32_t>(prev_min, prev[k]);
    for (int k = 0; k < d; ++k) {
      std::uint32_t best = prev[k];
      if (k > 0) best = std::min<std::uint32_t>(best, prev[k - 1] + p1);
      if (k + 1 < d) best = std::min<std::uint32_t>(best, prev[k + 1] + p1);
      best = std::min<std::uint32_t>(best, prev_min + p2);
      out[k] = static_cast<std::uint16_t>(cost[k] + best - prev_min);
    }
  };
  std::uint16_t tmp[kMaxDisparityCandidates];
  // ↓ path (in place in sgm_prev_) and → path.
  for (int x = xa; x <= xb; ++x) {
    const std::uint16_t* c = &v_sum_[static_cast<std::size_t>(x) * du];
    std::uint16_t* down = &sgm_prev_[static_cast<std::size_t>(x) * du];
    if (first_row) {
      for (int k = 0; k < d; ++k)
        down[k] = c[k];
    } else {
      step(c, down, tmp);
      for (int k = 0; k < d; ++k)
        down[k] = tmp[k];
    }
    std::uint16_t* lr = &sgm_lr_[static_cast<std::size_t>(x) * du];
    if (x == xa) {
      for (int k = 0; k < d; ++k)
        lr[k] = c[k];
    } else {
      step(c, lr - du, lr);
    }
  }
  // ← path, summed on the fly.
  std::uint16_t rl_prev[kMaxDisparityCandidates];
  std::uint16_t rl_cur[kMaxDisparityCandidates];
  for (int x = xb; x >= xa; --x) {
    const std::uint16_t* c = &v_sum_[static_cast<std::size_t>(x) * du];
    if (x == xb) {
      for (int k = 0; k < d; ++k)
        rl_cur[k] = c[k];
    } else {
      step(c, rl_prev, rl_cur);
    }
    std::uint32_t* tot = &sgm_total_[static_cast<std::size_t>(x) * du];
    const std::uint16_t* down = &sgm_prev_[static_cast<std::size_t>(x) * du];
    const std::uint16_t* lr = &sgm_lr_[static_cast<std::size_t>(x) * du];
    for (int k = 0; k < d; ++k) {
      tot[k] = static_cast<std::uint32_t>(down[k]) + lr[k] + rl_cur[k];
      rl_prev[k] = rl_cur[k];
    }
  }
}

// Winner-take-all with the texture, uniqueness and left-right checks and the sub-pixel fit,
// for output columns [x0, x1] of one row; cost[x·d + k] is the row's cost volume, valid
// for columns [x0, xb].
template <typename Cost>
void CensusMatcher::select_row(const Cost* cost, int x0, int x1, int xb, std::uint32_t tex_min,
                               float* orow, MatchStats& st) const {
  const int d = d_;
  const auto du = static_cast<std::size_t>(d);
  const auto unique_num = static_cast<std::uint64_t>(100 - cfg_.uniqueness_percent);
  for (int x = x0; x <= x1; ++x) {
    float& o = orow[x - x0];
    o = kNoDisparity;
    ++st.pixels;
    if (tex_sum_[static_cast<std::size_t>(x)] < tex_min) continue;
    ++st.textured;
    if (!cfg_.search_left_border && x < d - 1) continue;
    const Cost* t = cost + static_cast<std::size_t>(x) * du;
    const int dmax = std::min(d - 1, x);
    if (dmax < 1) continue;
    // Cost and candidate packed in one word (costs < 2^24): one min gives the argmin,
    // lowest candidate first on ties. Branch-free, so the compiler vectorises it.
    std::uint32_t packed = std::numeric_limits<std::uint32_t>::max();
    for (int k = 0; k <= dmax; ++k) {
      packed = std::min(packed,
                        (static_cast<std::uint32_t>(t[k]) << 8U) | static_cast<std::uint32_t>(k));
    }
    const int best = static_cast<int>(packed & 0xFFU);
    const std::uint32_t c1 = packed >> 8U;
    std::uint32_t c2 = std::numeric_limits<std::uint32_t>::max();
    for (int k = 0; k < best - 1; ++k)
      c2 = std::min<std::uint32_t>(c2, t[k]);
    for (int k = best + 2; k <= dmax; ++k)
      c2 = std::min<std::uint32_t>(c2, t[k]);
    if (c2 != std::numeric_limits<std::uint32_t>::max() &&
        static_cast<std::uint64_t>(c2) * unique_num < static_cast<std::uint64_t>(c1) * 100U) {
      continue;
    }
    if (cfg_.lr_tolerance_px >= 0) {
      // The right pixel xr = x − best: its best match over the left columns available.
      const int xr = x - best;
      const int kmax = std::min(d - 1, xb - xr);
      const Cost* tr = cost + static_cast<std::size_t>(xr) * du;
      // Four independent minima: the strided loads do not vectorise, so break the chain.
      constexpr std::uint32_t kInf = std::numeric_limits<std::uint32_t>::max();
      std::uint32_t rp0 = kInf, rp1 = kInf, rp2 = kInf, rp3 = kInf;
      const std::size_t step = du + 1;  // column xr + k, candidate k
      auto pk = [&](int k) {
        return (static_cast<std::uint32_t>(tr[static_cast<std::size_t>(k) * step]) << 8U) |
               static_cast<std::uint32_t>(k);
      };
      int k = 0;
      for (; k + 3 <= kmax; k += 4) {
        rp0 = std::min(rp0, pk(k));
        rp1 = std::min(rp1, pk(k + 1));
        rp2 = std::min(rp2, pk(k + 2));
        rp3 = std::min(rp3, pk(k + 3));
      }
      for (; k <= kmax; ++k)
        rp0 = std::min(rp0, pk(k));
      const std::uint32_t rp = std::min(std::min(rp0, rp1), std::min(rp2, rp3));
      const int rd = static_cast<int>(rp & 0xFFU);
      if (std::abs(rd - best) > cfg_.lr_tolerance_px) continue;
    }
    float disp = static_cast<float>(best);
    if (cfg_.subpixel && best > 0 && best < dmax) {
      // Equiangular (V) fit: census/L1 costs are V-shaped around the minimum; a parabola
      // there pulls the estimate towards integers (measured: 0.11 px at d = x.25).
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

// Zero the vertical sums, the texture sums and their rings for columns [xa, xb].
void CensusMatcher::reset_sums(int xa, int xb) {
  const auto du = static_cast<std::size_t>(d_);
  const int k_rows = 2 * r_ + 1;
  const auto wd = static_cast<std::size_t>(max_width_px_) * du;
  for (int x = xa; x <= xb; ++x) {
    std::uint16_t* v = &v_sum_[static_cast<std::size_t>(x) * du];
    for (std::size_t k = 0; k < du; ++k)
      v[k] = 0;
    tex_sum_[static_cast<std::size_t>(x)] = 0;
  }
  for (int s = 0; s < k_rows; ++s) {
    std::uint16_t* hr = &h_ring_[static_cast<std::size_t>(s) * wd];
    for (int x = xa; x <= xb; ++x) {
      std::uint16_t* hx = hr + static_cast<std::size_t>(x) * du;
      for (std::size_t k = 0; k < du; ++k)
        hx[k] = 0;
      tex_ring_[static_cast<std::size_t>(s) * static_cast<std::size_t>(max_width_px_) +
                static_cast<std::size_t>(x)] = 0;
    }
  }
}

void CensusMatcher::select_row_x86(int x0, int x1, int xb, std::uint32_t tex_min, float* orow,
                                   MatchStats& st) {
#if defined(PARALLAX_STEREO_X86_CENSUS)
  census_x86::SelectParams sp;
  sp.d = d_;
  sp.x0 = x0;
  sp.x1 = x1;
  sp.xb = xb;
  sp.tex_min = tex_min;
  sp.uniqueness_percent = cfg_.uniqueness_percent;
  sp.lr_tolerance_px = cfg_.lr_tolerance_px;
  sp.search_left_border = cfg_.search_left_border;
  sp.subpixel = cfg_.subpixel;
  census_x86::SelectCounts sc{st.pixels, st.textured, st.valid};
  if (use_avx512_) {
    census_x86::select_row_avx512(v_sum_.data(), tex_sum_.data(), sp, right_best_.data(), orow, sc);
  } else {
    census_x86::select_row_avx2(v_sum_.data(), tex_sum_.data(), sp, right_best_.data(), orow, sc);
  }
  st.pixels = sc.pixels;
  st.textured = sc.textured;
  st.valid = sc.valid;
#else
  (void)x0, (void)x1, (void)xb, (void)tex_min, (void)orow, (void)st;
#endif
}

StereoStatus CensusMatcher::match(const GreyView& left, const GreyView& right, PixelRect roi,
                                  const DisparityView& out, MatchStats* stats) {
  if (stats != nullptr) *stats = MatchStats{};
  if (!initialised()) return StereoStatus::kNotInitialised;
  if (!left.valid() || !right.valid() || left.width_px != right.width_px ||
      left.height_px != right.height_px || !out.valid()) {
    return StereoStatus::kBadInput;
  }
  if (left.width_px > max_width_px_) return StereoStatus::kCapacityExceeded;
  if (roi.empty()) return StereoStatus::kEmptyBox;
  const int w = left.width_px;
  const int h = left.height_px;
  if (roi.x1 < 0 || roi.y1 < 0 || roi.x0 >= w || roi.y0 >= h) return StereoStatus::kOutsideImage;
  const int x0 = std::max(0, roi.x0);
  const int x1 = std::min(w - 1, roi.x1);
  const int y0 = std::max(0, roi.y0);
  const int y1 = std::min(h - 1, roi.y1);
  if (out.width_px < x1 - x0 + 1 || out.height_px < y1 - y0 + 1) {
    return StereoStatus::kCapacityExceeded;
  }

  const int d = d_;
  const int r = r_;
  const auto du = static_cast<std::size_t>(d);
  const int k_rows = 2 * r + 1;
  // Extra columns on both sides for the left-right check: right pixel xr = x − best is
  // compared with left columns xr .. xr + d − 1, which reach down to x0 − (d − 1) and up to
  // x1 + d − 1. (Computing from x0 only left the costs of columns below x0 stale from an
  // earlier call, so a box's pixels with x − best < x0 failed the check on garbage: close
  // objects in narrow boxes came out nearly empty.)
  const int xa = std::max(0, x0 - (d - 1));
  const int xb = std::min(w - 1, x1 + d - 1);
  const auto wd = static_cast<std::size_t>(max_width_px_) * du;
  const float area = static_cast<float>(k_rows * k_rows);
  const auto tex_min =
      static_cast<std::uint32_t>(std::max(0.0F, std::ceil(cfg_.texture_min_grey * 2.0F * area)));

  reset_sums(xa, xb);

  MatchStats st{};
  bool first_out_row = true;

  for (int yi = y0 - r; yi <= y1 + r; ++yi) {
    const int slot = (yi - (y0 - r)) % k_rows;
    std::uint16_t* hr = &h_ring_[static_cast<std::size_t>(slot) * wd];
    std::uint16_t* tr =
        &tex_ring_[static_cast<std::size_t>(slot) * static_cast<std::size_t>(max_width_px_)];
    cost_row(clampi(yi, 0, h - 1), xa, xb, left, right, hr, tr);
    if (yi < y0 + r) continue;
    const int yo = yi - r;

    float* orow = out.row(yo - y0);
    if (cfg_.scanline) {
      scanline_row(xa, xb, first_out_row);
      select_row(sgm_total_.data(), x0, x1, xb, tex_min, orow, st);
    } else if (use_avx2_) {
      select_row_x86(x0, x1, xb, tex_min, orow, st);
    } else {
      select_row(v_sum_.data(), x0, x1, xb, tex_min, orow, st);
    }
    first_out_row = false;
  }
  if (stats != nullptr) *stats = st;
  return StereoStatus::kOk;
}

const char* to_string(StereoStatus s) {
  switch (s) {
    case StereoStatus::kOk:
      return "ok";
    case StereoStatus::kNotInitialised:
      return "not initialised";
    case StereoStatus::kBadInput:
      return "bad input";
    case StereoStatus::kEmptyBox:
      return "empty box";
    case StereoStatus::kOutsideImage:
      return "box outside the image";
    case StereoStatus::kNoTexture:
      return "no texture";
    case StereoStatus::kNoValidDisparity:
      return "no valid disparity";
    case StereoStatus::kOutOfRange:
      return "out of range";
    case StereoStatus::kCapacityExceeded:
      return "capacity exceeded";
    case StereoStatus::kBadCalibration:
      return "bad calibration";
    case StereoStatus::kOccluded:
      return "occluded";
  }
  return "?";
}

}  // namespace parallax::perception
