// Visibility down one column at pitch 0: every ray of the column lies in one vertical
// plane, so each part's footprint is crossed once (s in [s0, s1]) and the rows that see it
// form one interval. Background first (sky, wall, floor rows from the wall distance), then
// a depth test over each part's rows: side rows all hit at s0; rows above or below can
// only see a top or bottom face and get the full test.
#include <algorithm>
#include <cmath>

#include "sim_hal/render/column_pass.hpp"
#include "sim_hal/render/shading.hpp"

namespace parallax::sim {
namespace {

// floor / ceil of x clamped to [lo, hi] (x may be ±inf or huge), without libm calls: the
// baseline x86-64 target has no rounding instruction and these run per part and column.
int floor_in(double x, int lo, int hi) {
  if (!(x > lo)) return lo;  // also NaN
  if (x >= hi) return hi;
  return floor_int(x);
}
int ceil_in(double x, int lo, int hi) {
  return -floor_in(-x, -hi, -lo);
}

// Rows of the image whose rays can hit a part whose cross-section in the column's vertical
// plane is [s0, s1] × [z_lo_rel, z_hi_rel] (heights relative to the camera): the corner
// slopes bound the slopes of all rays through it. One row of margin absorbs rounding; the
// exact test per row decides.
bool candidate_rows(double s0, double s1, double z_lo_rel, double z_hi_rel, double n,
                    const StereoRig& rig, int& first, int& last) {
  double k_max = 0.0;
  double k_min = 0.0;
  const double inv_s1 = 1.0 / s1;
  if (s0 > 1e-9) {
    const double inv_s0 = 1.0 / s0;
    k_max = std::max(z_hi_rel * inv_s0, z_hi_rel * inv_s1);
    k_min = std::min(z_lo_rel * inv_s0, z_lo_rel * inv_s1);
  } else {  // camera above or below a part whose footprint contains it
    k_max = z_hi_rel > 0.0 ? kInf : z_hi_rel * inv_s1;
    k_min = z_lo_rel < 0.0 ? -kInf : z_lo_rel * inv_s1;
  }
  // Row v has slope k = −(v − cy)/(fy·n): larger slopes are higher rows.
  constexpr double kLim = 1e6;
  const double v_top = rig.cy_px - rig.fy_px * n * std::min(k_max, kLim);
  const double v_bottom = rig.cy_px - rig.fy_px * n * std::max(k_min, -kLim);
  first = std::max(0, floor_in(v_top, -2, rig.height_px + 2) - 1);
  last = std::min(rig.height_px - 1, ceil_in(v_bottom, -2, rig.height_px + 2) + 1);
  return first <= last;
}

// Adds the rows covered by the union of each obstacle's part intervals (they arrive
// grouped by obstacle) to its unoccluded count.
void add_coverage(std::vector<CasterScratch::Interval>& iv, SlotStats* stats) {
  std::size_t g0 = 0;
  while (g0 < iv.size()) {
    std::size_t g1 = g0 + 1;
    while (g1 < iv.size() && iv[g1].slot == iv[g0].slot)
      ++g1;
    // Insertion sort by start: a handful of parts per obstacle.
    for (std::size_t i = g0 + 1; i < g1; ++i) {
      const CasterScratch::Interval x = iv[i];
      std::size_t j = i;
      while (j > g0 && iv[j - 1].first > x.first) {
        iv[j] = iv[j - 1];
        --j;
      }
      iv[j] = x;
    }
    int covered = 0;
    int end = -1;  // last row already counted
    for (std::size_t i = g0; i < g1; ++i) {
      const int a = std::max(iv[i].first, end + 1);
      if (iv[i].last >= a) covered += iv[i].last - a + 1;
      end = std::max(end, iv[i].last);
    }
    stats[iv[g0].slot].unoccluded_px += covered;
    g0 = g1;
  }
}

// Background: sky above the wall's top edge, wall down to its foot, floor below. The
// edges follow from the wall distance; the per-row tests (as in cast_pixels) settle the
// rows next to them.
void fill_background(const ColumnRay& ray, const StereoRig& rig, const PreparedScene& sc,
                     CasterScratch& scr) {
  const int height = rig.height_px;
  const double h = ray.h;
  const double n = ray.n;
  const double inv_n = ray.inv_n;
  const double wall_top_rel = sc.wall_height_m - h;
  const WallHit& wall = ray.wall;
  double* zbuf = scr.zbuf.data();
  int* owner = scr.owner.data();
  const double* row_b = scr.row_b.data();
  const double* row_inv_b = scr.row_inv_b.data();
  auto is_floor = [&](int v) { return row_b[v] > 0.0 && h * n * row_inv_b[v] < wall.s; };
  auto is_wall_or_floor = [&](int v) { return -row_b[v] * inv_n * wall.s <= wall_top_rel; };
  const double rows_per_rel_m = rig.fy_px * n / wall.s;
  int v_wall = ceil_in(rig.cy_px - rows_per_rel_m * wall_top_rel, 0, height);
  while (v_wall > 0 && is_wall_or_floor(v_wall - 1))
    --v_wall;
  while (v_wall < height && !is_wall_or_floor(v_wall))
    ++v_wall;
  int v_floor = ceil_in(rig.cy_px + rows_per_rel_m * h, v_wall, height);
  while (v_floor > v_wall && is_floor(v_floor - 1))
    --v_floor;
  while (v_floor < height && !is_floor(v_floor))
    ++v_floor;
  for (int v = 0; v < v_wall; ++v) {
    zbuf[v] = kInf;
    owner[v] = kOwnerSky;
  }
  for (int v = v_wall; v < v_floor; ++v) {
    zbuf[v] = wall.s;
    owner[v] = kOwnerWall;
  }
  const double hn = h * n;
  for (int v = v_floor; v < height; ++v) {
    zbuf[v] = hn * row_inv_b[v];
    owner[v] = kOwnerFloor;
  }
}

}  // namespace

void resolve_column(const ColumnRay& ray, const StereoRig& rig, const PreparedScene& sc,
                    CasterScratch& scr, SlotStats* stats) {
  const int u = ray.u;
  const double ox = ray.ox;
  const double oy = ray.oy;
  const double h = ray.h;
  const double dx = ray.dx;
  const double dy = ray.dy;
  const double n = ray.n;
  const double inv_n = ray.inv_n;
  const double inv_f = ray.inv_f;
  double* zbuf = scr.zbuf.data();
  int* owner = scr.owner.data();
  const double* row_b = scr.row_b.data();
  const double* row_inv_b = scr.row_inv_b.data();
  const std::size_t n_parts = sc.parts.size();

  fill_background(ray, rig, sc, scr);

  // Parts: depth test over the rows each one can cover.
  scr.intervals.clear();
  for (std::size_t p = 0; p < n_parts; ++p) {
    if (u < scr.part_u0[p] || u > scr.part_u1[p]) continue;
    const PreparedPart& part = sc.parts[p];
    double s0 = 0.0;
    double s1 = 0.0;
    if (!footprint_span(part, ox, oy, dx, dy, s0, s1)) continue;
    const double s_lo = std::max(s0, 0.0);
    const double z_lo = part.z_min_m - h;
    const double z_hi = part.z_max_m - h;
    int first = 0;
    int last = 0;
    if (!candidate_rows(s_lo, s1, z_lo, z_hi, n, rig, first, last)) continue;
    const auto pi = static_cast<int>(p);
    // Rows whose ray enters through the side wall all hit at s0: found from the side's
    // edges, then checked with the exact test. The other candidate rows can only see a
    // top or bottom face and get the full test.
    auto hit = [&](int v, double& s) {
      return height_window(s_lo, s1, z_lo, z_hi, -row_b[v] * inv_n, -n * row_inv_b[v], s);
    };
    auto side_hit = [&](int v) {
      double s = 0.0;
      return hit(v, s) && s == s_lo;
    };
    int side_first = last + 1;  // empty
    int side_last = last;
    if (s0 > 0.0) {
      const double rows_per_m = rig.fy_px * n / s0;
      const double v_top = rig.cy_px - rows_per_m * z_hi;
      const double v_bottom = rig.cy_px - rows_per_m * z_lo;
      side_first = ceil_in(v_top, first, last + 1);
      side_last = floor_in(v_bottom, first - 1, last);
      while (side_first > first && side_hit(side_first - 1))
        --side_first;
      while (side_first <= side_last && !side_hit(side_first))
        ++side_first;
      while (side_last < last && side_hit(side_last + 1))
        ++side_last;
      while (side_last >= side_first && !side_hit(side_last))
        --side_last;
      if (side_first > side_last) {
        side_first = last + 1;
        side_last = last;
      }
    }
    int hit_first = side_first <= side_last ? side_first : -1;
    int hit_last = side_first <= side_last ? side_last : -1;
    for (int v = side_first; v <= side_last; ++v) {
      if (s0 < zbuf[v]) {
        zbuf[v] = s0;
        owner[v] = pi;
      }
    }
    auto cap_rows = [&](int v_begin, int v_end) {
      for (int v = v_begin; v < v_end; ++v) {
        double s = 0.0;
        if (!hit(v, s)) continue;
        if (hit_first < 0 || v < hit_first) hit_first = v;
        hit_last = std::max(hit_last, v);
        if (s < zbuf[v]) {
          zbuf[v] = s;
          owner[v] = pi;
        }
      }
    };
    cap_rows(first, std::min(side_first, last + 1));
    cap_rows(std::max(side_last + 1, first), last + 1);
    if (hit_first < 0) continue;
    CasterScratch::PartColumn& pc = scr.parts[p];
    pc.s_side = -1.0;
    if (s0 > 0.0) {
      const SideSurface side = side_surface(part, ox + s0 * dx, oy + s0 * dy);
      pc.s_side = s0;
      pc.u_m = side.u_m;
      pc.shade = sc.light.shade(side.nx, side.ny, 0.0);
      const double cos_inc = -(side.nx * dx + side.ny * dy);
      pc.cos_incidence = cos_inc;
      pc.level = mip_level(part.style, side_footprint_sq(s0 * inv_n, inv_f, cos_inc));
    }
    if (stats != nullptr) scr.intervals.push_back({part.slot, hit_first, hit_last});
  }
  if (stats != nullptr) add_coverage(scr.intervals, stats);
}

}  // namespace parallax::sim
