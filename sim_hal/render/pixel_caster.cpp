// The reference caster for any pitch (see caster.hpp): each pixel's ray is split into its
// horizontal direction and slope and tested against the walls, the floor and every part
// that can reach its column in this row. About 14 ms for a 320×240 pair of a 60-part
// room: fine for a pitched camera, and the reference the column caster is tested against.
#include <algorithm>
#include <cmath>

#include "sim_hal/render/caster.hpp"
#include "sim_hal/render/shading.hpp"

namespace parallax::sim {

namespace {

// One pixel's ray: the eye, its horizontal direction and its slope (k, and 1/k or inf).
struct PixelRay {
  double ox, oy, h, dx, dy, k, inv_k;
};

// The nearest part that the ray hits before `best` (the background's distance): best, its
// side-entry distance best_s0 and owner are updated. With stats, each part hit counts
// this pixel once as unoccluded.
void nearest_part(const PreparedScene& sc, const CasterScratch& scr, int u, std::uint32_t pixel,
                  const PixelRay& r, SlotStats* stats, double& best, double& best_s0, int& owner) {
  const int* part_u0 = scr.part_u0.data();
  const int* part_u1 = scr.part_u1.data();
  const std::size_t n_parts = sc.parts.size();
  for (std::size_t p = 0; p < n_parts; ++p) {
    if (u < part_u0[p] || u > part_u1[p]) continue;
    const PreparedPart& part = sc.parts[p];
    double s0 = 0.0;
    double s1 = 0.0;
    if (!footprint_span(part, r.ox, r.oy, r.dx, r.dy, s0, s1)) continue;
    double s = 0.0;
    if (!height_window(std::max(s0, 0.0), s1, part.z_min_m - r.h, part.z_max_m - r.h, r.k, r.inv_k,
                       s)) {
      continue;
    }
    if (stats != nullptr) {
      SlotStats& st = stats[part.slot];
      if (st.stamp != pixel) {
        st.stamp = pixel;
        ++st.unoccluded_px;
      }
    }
    if (s < best) {
      best = s;
      best_s0 = s0;
      owner = static_cast<int>(p);
    }
  }
}

// A visible pixel (u, v) of a part at `depth`: its count, box and nearest depth.
void note_visible(SlotStats& st, int u, int v, double depth) {
  if (st.visible_px++ == 0) st.nearest_depth_m = static_cast<float>(depth);
  st.x_min = std::min(st.x_min, u);
  st.x_max = std::max(st.x_max, u);
  st.y_min = std::min(st.y_min, v);
  st.y_max = std::max(st.y_max, v);
  st.nearest_depth_m = std::min(st.nearest_depth_m, static_cast<float>(depth));
}

}  // namespace

void cast_pixels(const CastInputs& in, CasterScratch& scr, EyeTarget out) {
  const StereoRig& rig = *in.rig;
  const PreparedScene& sc = *in.scene;
  const TextureBank& bank = *in.bank;
  const int width = rig.width_px;
  const int height = rig.height_px;
  const double ox = in.eye.x_m;
  const double oy = in.eye.y_m;
  const double h = in.eye.z_m;
  const double inv_f = 1.0 / rig.fx_px;
  const double cyaw = std::cos(in.eye.yaw_rad);
  const double syaw = std::sin(in.eye.yaw_rad);
  const double cp = std::cos(rig.mount_pitch_rad);
  const double sp = std::sin(rig.mount_pitch_rad);
  const double wall_top_rel = sc.wall_height_m - h;
  const bool truth = out.stats != nullptr;
  const std::size_t n_parts = sc.parts.size();
  scr.size_for(rig, n_parts);
  cull_parts(sc, in.eye, scr);
  int* part_u0 = scr.part_u0.data();
  int* part_u1 = scr.part_u1.data();

  for (int v = 0; v < height; ++v) {
    const double b = (v - rig.cy_px) / rig.fy_px;
    const float* noise = in.noise != nullptr ? in.noise->line() : nullptr;
    // Columns each part can reach in this row (the row's rays share their forward part).
    const double row_fwd = cp - b * sp;
    for (std::size_t p = 0; p < n_parts; ++p) {
      if (!span_columns(scr.bearings[p], rig, row_fwd, part_u0[p], part_u1[p])) {
        part_u0[p] = width;
        part_u1[p] = -1;
      }
    }
    for (int u = 0; u < width; ++u) {
      const double a = (u - rig.cx_px) / rig.fx_px;
      // Depth-1 ray in the body frame (see pixel_ray), split into horizontal and slope.
      const double fwd = cp - b * sp;
      const double up = -sp - b * cp;
      const double n = std::max(std::sqrt(fwd * fwd + a * a), 1e-12);
      const double inv_n = 1.0 / n;
      const double dx = (cyaw * fwd + syaw * a) * inv_n;
      const double dy = (syaw * fwd - cyaw * a) * inv_n;
      const double k = up * inv_n;
      const double inv_k = k != 0.0 ? n / up : kInf;

      const WallHit wall = wall_hit(sc, ox, oy, dx, dy);
      double best = kInf;
      int owner = kOwnerSky;
      if (k < 0.0 && -h * inv_k < wall.s) {
        best = -h * inv_k;
        owner = kOwnerFloor;
      } else if (k * wall.s <= wall_top_rel) {
        best = wall.s;
        owner = kOwnerWall;
      }
      double best_s0 = 0.0;
      const auto pixel = static_cast<std::uint32_t>(v * width + u);
      nearest_part(sc, scr, u, pixel, PixelRay{ox, oy, h, dx, dy, k, inv_k},
                   truth ? out.stats : nullptr, best, best_s0, owner);

      const double depth = best * inv_n;
      float grey = 0.0f;
      std::uint16_t instance = 0;
      if (owner >= 0) {
        const PreparedPart& part = sc.parts[static_cast<std::size_t>(owner)];
        const double px = ox + best * dx;
        const double py = oy + best * dy;
        if (best_s0 > 0.0 && best == best_s0) {
          const SideSurface side = side_surface(part, px, py);
          const double cos_inc = -(side.nx * dx + side.ny * dy);
          const int level = mip_level(part.style, side_footprint_sq(depth, inv_f, cos_inc));
          const double width_m = depth * inv_f / std::max(cos_inc, 0.05);
          with_pattern(part.style.pattern, [&](auto pat) {
            grey = vertical_point_albedo<decltype(pat)::value>(bank, part.style, side.u_m,
                                                               h + k * best, level, width_m);
          });
          grey *= sc.light.shade(side.nx, side.ny, 0.0);
        } else {
          grey = cap_grey(sc, bank, part, px, py, k < 0.0, depth, inv_f, up);
        }
        instance = part.instance;
        if (truth) note_visible(out.stats[part.slot], u, v, depth);
      } else if (owner == kOwnerFloor) {
        const int level = mip_level(sc.floor, flat_footprint_sq(depth, inv_f, up));
        grey = floor_grey(sc, bank, ox + best * dx, oy + best * dy, level);
      } else if (owner == kOwnerWall) {
        grey = wall_grey(sc, bank, wall, h + k * best, depth, inv_f);
      } else {
        grey = sky_grey(sc, up);
      }
      if (noise != nullptr) grey += noise[u];
      const auto idx = static_cast<std::size_t>(pixel);
      out.image[idx] = to_pixel(grey);
      if (out.depth_m != nullptr) {
        out.depth_m[idx] = owner == kOwnerSky ? kNoHitDepth : static_cast<float>(depth);
      }
      if (out.instance != nullptr) out.instance[idx] = instance;
    }
  }
}

}  // namespace parallax::sim
