// The casters' shared per-eye preparation: scratch sizing and part culling.
#include <cmath>

#include "sim_hal/render/caster.hpp"
#include "sim_hal/render/ray_geometry.hpp"

namespace parallax::sim {

void CasterScratch::size_for(const StereoRig& rig, std::size_t n_parts) {
  const auto h = static_cast<std::size_t>(rig.height_px);
  const std::size_t pixels = h * static_cast<std::size_t>(rig.width_px);
  if (row_b.size() != h) {
    row_b.resize(h);
    row_inv_b.resize(h);
    row_b_f.resize(h);
    row_inv_b_f.resize(h);
    zeros.assign(h, 0.0f);
    floor_level.resize(h);
    zbuf.resize(h);
    owner.resize(h);
  }
  if (image_t.size() != pixels) {
    image_t.resize(pixels);
    depth_t.resize(pixels);
    instance_t.resize(pixels);
  }
  for (std::size_t v = 0; v < h; ++v) {
    row_b[v] = (static_cast<double>(v) - rig.cy_px) / rig.fy_px;
    row_inv_b[v] = row_b[v] != 0.0 ? 1.0 / row_b[v] : kInf;
    row_b_f[v] = static_cast<float>(row_b[v]);
    row_inv_b_f[v] = static_cast<float>(row_inv_b[v]);
  }
  if (parts.size() < n_parts) {
    parts.resize(n_parts);
    part_u0.resize(n_parts);
    part_u1.resize(n_parts);
    bearings.resize(n_parts);
  }
  if (intervals.capacity() < n_parts) intervals.reserve(n_parts);
}

void cull_parts(const PreparedScene& sc, const EyePose& eye, CasterScratch& scr) {
  const double cyaw = std::cos(eye.yaw_rad);
  const double syaw = std::sin(eye.yaw_rad);
  for (std::size_t p = 0; p < sc.parts.size(); ++p) {
    const PreparedPart& part = sc.parts[p];
    const double r =
        part.shape == Part::Shape::kCylinder ? part.radius_m : std::hypot(part.hx_m, part.hy_m);
    scr.bearings[p] = bearing_span(eye.x_m, eye.y_m, cyaw, syaw, part.cx_m, part.cy_m, r);
  }
}

}  // namespace parallax::sim
