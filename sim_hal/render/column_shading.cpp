// Shading down one column, by runs of rows with the same owner: a run is one surface, so
// its pattern, texel column and light are fixed and its rows are shaded in vectorised
// chunks (floor_pattern.hpp, vertical_pattern.hpp).
#include <algorithm>

#include "sim_hal/render/column_pass.hpp"
#include "sim_hal/render/shading.hpp"

namespace parallax::sim {
namespace {

// Writes grey(v) (+ noise[v]) for rows [v0, v1) of a column-major image column. `column`
// is restrict: byte stores may alias anything, and without it every store would force the
// loop to reload all its inputs.
template <class Grey>
[[gnu::always_inline]] inline void fill_run(std::uint8_t* __restrict column, int v0, int v1,
                                            const float* noise, Grey&& grey) {
  for (int v = v0; v < v1; ++v)
    column[v] = to_pixel(grey(v) + noise[v]);
}

// Row tables the run shaders read.
struct Rows {
  const double* b = nullptr;   // (v − cy)/fy
  const float* b_f = nullptr;  // the same in float
  const float* inv_b_f = nullptr;
  const double* zbuf = nullptr;  // hit distances
};

// Rows [v0, v1) seeing a vertical surface at horizontal distance s: the texel column is
// fixed, only the height changes (z = h − b·s/n).
template <Pattern P>
void vertical_run(const ColumnRay& c, const Rows& r, const TextureBank& bank,
                  const SurfaceStyle& style, double u_m, double s, double cos_incidence, int level,
                  float shade, int v0, int v1) {
  const double depth = s * c.inv_n;
  const VerticalColumn col = VerticalColumn::make<P>(
      bank, style, u_m, level, depth * c.inv_f / std::max(cos_incidence, 0.05));
  // Height of row v: h − b·depth.
  const auto h = static_cast<float>(c.h);
  const auto dz = static_cast<float>(depth);
  const float* __restrict b = r.b_f;
  const float* __restrict noise = c.noise;
  std::uint8_t* __restrict img = c.img;
  while (v0 < v1) {
    const int n = std::min(v1 - v0, kVerticalChunk);
    alignas(16) float z[kVerticalChunk];
    alignas(16) float albedo[kVerticalChunk];
    for (int i = 0; i < n; ++i)
      z[i] = h - b[v0 + i] * dz;
    vertical_albedo<P>(col, z, n, albedo);
    for (int i = 0; i < n; ++i)
      img[v0 + i] = to_pixel(albedo[i] * shade + noise[v0 + i]);
    v0 += n;
  }
}

void floor_run(const ColumnRay& c, const Rows& r, const PreparedScene& sc, const TextureBank& bank,
               const int* floor_level, int v0, int v1) {
  // Floor point in texels = eye + (h·n/b)·d, from per-column constants and 1/b per row.
  const double inv_texel = sc.floor.inv_texel_m;
  const auto ox = static_cast<float>(c.ox * inv_texel);
  const auto oy = static_cast<float>(c.oy * inv_texel);
  const auto hx = static_cast<float>(c.h * c.n * c.dx * inv_texel);
  const auto hy = static_cast<float>(c.h * c.n * c.dy * inv_texel);
  const float* __restrict inv_b = r.inv_b_f;
  const float* __restrict noise = c.noise;
  std::uint8_t* __restrict img = c.img;
  const float shade = sc.floor_shade;
  while (v0 < v1) {  // chunks of one mip level
    int e = v0 + 1;
    while (e < v1 && e - v0 < kFloorChunk && floor_level[e] == floor_level[v0])
      ++e;
    const int n = e - v0;
    alignas(16) float x_t[kFloorChunk];
    alignas(16) float y_t[kFloorChunk];
    alignas(16) float albedo[kFloorChunk];
    for (int i = 0; i < n; ++i) {
      x_t[i] = ox + hx * inv_b[v0 + i];
      y_t[i] = oy + hy * inv_b[v0 + i];
    }
    floor_albedo(bank, sc.floor, FloorLevel::make(bank, floor_level[v0]), x_t, y_t, n, albedo);
    for (int i = 0; i < n; ++i)
      img[v0 + i] = to_pixel(albedo[i] * shade + noise[v0 + i]);
    v0 = e;
  }
}

// Rows [v0, v1) owned by one part: side rows (hit at the footprint entry) by vertical_run,
// the others see its top or bottom face.
void part_run(const ColumnRay& c, const Rows& r, const PreparedScene& sc, const TextureBank& bank,
              const PreparedPart& part, const CasterScratch::PartColumn& pc, double inv_f, int v0,
              int v1) {
  while (v0 < v1) {
    const bool side = r.zbuf[v0] == pc.s_side;
    int e = v0 + 1;
    while (e < v1 && (r.zbuf[e] == pc.s_side) == side)
      ++e;
    if (side) {
      with_pattern(part.style.pattern, [&](auto pat) {
        vertical_run<decltype(pat)::value>(c, r, bank, part.style, pc.u_m, pc.s_side,
                                           pc.cos_incidence, pc.level, pc.shade, v0, e);
      });
    } else {
      fill_run(c.img, v0, e, c.noise, [&](int v) {
        const double s = r.zbuf[v];
        const double b = r.b[v];
        return cap_grey(sc, bank, part, c.ox + s * c.dx, c.oy + s * c.dy, b > 0.0, s * c.inv_n,
                        inv_f, -b);
      });
    }
    v0 = e;
  }
}

}  // namespace

void shade_column(const ColumnRay& ray, const PreparedScene& sc, const TextureBank& bank,
                  const CasterScratch& scr, SlotStats* stats) {
  const int height = static_cast<int>(scr.zbuf.size());
  const int u = ray.u;
  const double inv_n = ray.inv_n;
  const double inv_f = ray.inv_f;
  const double* zbuf = scr.zbuf.data();
  const int* owner = scr.owner.data();
  const double* row_b = scr.row_b.data();
  const Rows rows{row_b, scr.row_b_f.data(), scr.row_inv_b_f.data(), zbuf};
  const WallHit& wall = ray.wall;
  int v0 = 0;
  while (v0 < height) {
    const int o = owner[v0];
    int v1 = v0 + 1;
    while (v1 < height && owner[v1] == o)
      ++v1;
    if (o >= 0) {
      const PreparedPart& part = sc.parts[static_cast<std::size_t>(o)];
      part_run(ray, rows, sc, bank, part, scr.parts[static_cast<std::size_t>(o)], inv_f, v0, v1);
      if (stats != nullptr) {
        SlotStats& st = stats[part.slot];
        if (st.visible_px == 0) {
          st.x_min = u;
          st.nearest_depth_m = kNoHitDepth;
        }
        st.visible_px += v1 - v0;
        st.x_max = u;
        st.y_min = std::min(st.y_min, v0);
        st.y_max = std::max(st.y_max, v1 - 1);
        for (int v = v0; v < v1; ++v) {
          st.nearest_depth_m = std::min(st.nearest_depth_m, static_cast<float>(zbuf[v] * inv_n));
        }
      }
    } else if (o == kOwnerFloor) {
      floor_run(ray, rows, sc, bank, scr.floor_level.data(), v0, v1);
    } else if (o == kOwnerWall) {
      const auto wi = static_cast<std::size_t>(wall.wall);
      const int level =
          mip_level(sc.walls[wi], side_footprint_sq(wall.s * inv_n, inv_f, wall.cos_incidence));
      vertical_run<Pattern::kWallPlaster>(ray, rows, bank, sc.walls[wi], wall.u_m, wall.s,
                                          wall.cos_incidence, level, sc.wall_shade[wi], v0, v1);
    } else {
      fill_run(ray.img, v0, v1, ray.noise, [&](int v) { return sky_grey(sc, -row_b[v]); });
    }
    v0 = v1;
  }
}

}  // namespace parallax::sim
