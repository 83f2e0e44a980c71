// The pitch-0 column caster (see caster.hpp): per eye, cull parts to column ranges and
// fix the floor's mip level per row; per column, one horizontal ray, its visibility pass
// (column_visibility.cpp) and shading pass (column_shading.cpp). Results go to
// column-major buffers (sequential writes) and are transposed into the caller's row-major
// images once at the end.
#include <algorithm>
#include <cmath>

#include "sim_hal/render/bearing_cull.hpp"
#include "sim_hal/render/caster.hpp"
#include "sim_hal/render/column_pass.hpp"
#include "sim_hal/render/shading.hpp"
#include "sim_hal/render/transpose.hpp"

namespace parallax::sim {

void cast_columns(const CastInputs& in, CasterScratch& scr, EyeTarget out) {
  const StereoRig& rig = *in.rig;
  const PreparedScene& sc = *in.scene;
  const TextureBank& bank = *in.bank;
  const int width = rig.width_px;
  const int height = rig.height_px;
  const double h = in.eye.z_m;
  const double inv_f = 1.0 / rig.fx_px;
  const double cyaw = std::cos(in.eye.yaw_rad);
  const double syaw = std::sin(in.eye.yaw_rad);
  const std::size_t n_parts = sc.parts.size();
  scr.size_for(rig, n_parts);
  double* zbuf = scr.zbuf.data();
  int* owner = scr.owner.data();
  const double* row_b = scr.row_b.data();
  const auto hs = static_cast<std::size_t>(height);

  // Floor mip level per row: at pitch 0 the floor's depth is h/b in row v.
  for (int v = 0; v < height; ++v) {
    const double b = row_b[v];
    scr.floor_level[static_cast<std::size_t>(v)] =
        b > 0.0 ? mip_level(sc.floor, flat_footprint_sq(h / b, inv_f, b)) : 0;
  }
  cull_parts(sc, in.eye, scr);
  for (std::size_t p = 0; p < n_parts; ++p) {
    if (!span_columns(scr.bearings[p], rig, 1.0, scr.part_u0[p], scr.part_u1[p])) {
      scr.part_u0[p] = width;  // never
      scr.part_u1[p] = -1;
    }
  }

  for (int u = 0; u < width; ++u) {
    const double a = (u - rig.cx_px) / rig.fx_px;
    ColumnRay ray;
    ray.u = u;
    ray.ox = in.eye.x_m;
    ray.oy = in.eye.y_m;
    ray.h = h;
    ray.n = std::sqrt(1.0 + a * a);
    ray.inv_n = 1.0 / ray.n;
    ray.inv_f = inv_f;
    // Body direction (1, −a)/n turned by the heading.
    ray.dx = (cyaw + syaw * a) * ray.inv_n;
    ray.dy = (syaw - cyaw * a) * ray.inv_n;
    const double inv_n = ray.inv_n;

    ray.wall = wall_hit(sc, ray.ox, ray.oy, ray.dx, ray.dy);
    ray.noise = in.noise != nullptr ? in.noise->line() : scr.zeros.data();
    ray.img = &scr.image_t[static_cast<std::size_t>(u) * hs];
    resolve_column(ray, rig, sc, scr, out.stats);
    shade_column(ray, sc, bank, scr, out.stats);

    if (out.depth_m != nullptr) {
      float* depth = &scr.depth_t[static_cast<std::size_t>(u) * hs];
      for (int v = 0; v < height; ++v) {
        depth[v] = owner[v] == kOwnerSky ? kNoHitDepth : static_cast<float>(zbuf[v] * inv_n);
      }
    }
    if (out.instance != nullptr) {
      std::uint16_t* inst = &scr.instance_t[static_cast<std::size_t>(u) * hs];
      for (int v = 0; v < height; ++v) {
        inst[v] = owner[v] >= 0 ? sc.parts[static_cast<std::size_t>(owner[v])].instance : 0;
      }
    }
  }

  transpose_to_rows(scr.image_t.data(), width, height, out.image);
  if (out.depth_m != nullptr) transpose_to_rows(scr.depth_t.data(), width, height, out.depth_m);
  if (out.instance != nullptr) {
    transpose_to_rows(scr.instance_t.data(), width, height, out.instance);
  }
}

}  // namespace parallax::sim
