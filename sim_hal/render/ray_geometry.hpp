// Ray tests for a scene of vertical prisms on a flat floor. A camera ray is split into its
// horizontal part (origin o, unit direction d, distance s along the floor) and its slope
// k = dz/ds. A vertical prism is hit where the horizontal ray crosses its footprint
// (s in [s0, s1]) *and* the ray's height h + k·s is inside the prism's z range; the first
// such s is the hit, on the side wall if it is s0, else on the top or bottom face.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim_hal/render/prepared_scene.hpp"

namespace parallax::sim {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Horizontal ray against a part's footprint; s0 may be negative (origin inside).
inline bool footprint_span(const PreparedPart& p, double ox, double oy, double dx, double dy,
                           double& s0, double& s1) {
  const double ex = ox - p.cx_m;
  const double ey = oy - p.cy_m;
  if (p.shape == Part::Shape::kCylinder) {
    const double b = ex * dx + ey * dy;
    const double disc = b * b - (ex * ex + ey * ey - p.radius_m * p.radius_m);
    if (disc < 0.0) return false;
    const double q = std::sqrt(disc);
    s0 = -b - q;
    s1 = -b + q;
    return s1 > 0.0;
  }
  // Box: slab test in the box's own axes.
  const double lx = p.cos_yaw * ex + p.sin_yaw * ey;
  const double ly = -p.sin_yaw * ex + p.cos_yaw * ey;
  const double ldx = p.cos_yaw * dx + p.sin_yaw * dy;
  const double ldy = -p.sin_yaw * dx + p.cos_yaw * dy;
  double t0 = -kInf;
  double t1 = kInf;
  auto slab = [&](double o, double d, double half) {
    if (std::abs(d) < 1e-12) return std::abs(o) <= half;
    const double inv = 1.0 / d;
    double ta = (-half - o) * inv;
    double tb = (half - o) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
  };
  if (!slab(lx, ldx, p.hx_m) || !slab(ly, ldy, p.hy_m)) return false;
  s0 = t0;
  s1 = t1;
  return s1 > 0.0;
}

// First s in [s_lo, s_hi] where the ray's height relative to the camera, k·s, lies in
// [z_lo_rel, z_hi_rel]. inv_k = 1/k (unused when k = 0).
inline bool height_window(double s_lo, double s_hi, double z_lo_rel, double z_hi_rel, double k,
                          double inv_k, double& s) {
  if (k > 0.0) {
    s_lo = std::max(s_lo, z_lo_rel * inv_k);
    s_hi = std::min(s_hi, z_hi_rel * inv_k);
  } else if (k < 0.0) {
    s_lo = std::max(s_lo, z_hi_rel * inv_k);
    s_hi = std::min(s_hi, z_lo_rel * inv_k);
  } else if (z_lo_rel > 0.0 || z_hi_rel < 0.0) {
    return false;
  }
  s = s_lo;
  return s_lo <= s_hi;
}

// atan2 within about 1e-5 rad (a minimax polynomial): the texture coordinate around a
// cylinder only has to be a smooth function of the surface point, and libm's atan2 was a
// visible share of the frame time.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const double hi = std::max(ax, ay);
  if (hi == 0.0) return 0.0;
  const double a = std::min(ax, ay) / hi;
  const double s = a * a;
  double r = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  if (ay > ax) r = 1.5707963267948966 - r;
  if (x < 0.0) r = 3.141592653589793 - r;
  return y < 0.0 ? -r : r;
}

// Outward normal and surface coordinate (metres around / along the side) of a part's side
// wall at horizontal point (px, py) on it.
struct SideSurface {
  double nx = 0.0;
  double ny = 0.0;
  double u_m = 0.0;
};

inline SideSurface side_surface(const PreparedPart& p, double px, double py) {
  const double ex = px - p.cx_m;
  const double ey = py - p.cy_m;
  const double lx = p.cos_yaw * ex + p.sin_yaw * ey;
  const double ly = -p.sin_yaw * ex + p.cos_yaw * ey;
  SideSurface s;
  if (p.shape == Part::Shape::kCylinder) {
    const double inv_r = 1.0 / p.radius_m;
    s.nx = ex * inv_r;
    s.ny = ey * inv_r;
    // Arc length from the part's front; the seam is at its back.
    s.u_m = p.radius_m * fast_atan2(ly, lx);
    return s;
  }
  double nlx = 0.0;
  double nly = 0.0;
  // Offsets per face keep the four faces' textures unrelated.
  if (std::abs(lx) * p.hy_m >= std::abs(ly) * p.hx_m) {
    nlx = lx >= 0.0 ? 1.0 : -1.0;
    s.u_m = lx >= 0.0 ? ly : 10.0 - ly;
  } else {
    nly = ly >= 0.0 ? 1.0 : -1.0;
    s.u_m = ly >= 0.0 ? 20.0 - lx : 30.0 + lx;
  }
  s.nx = p.cos_yaw * nlx - p.sin_yaw * nly;
  s.ny = p.sin_yaw * nlx + p.cos_yaw * nly;
  return s;
}

// Point (px, py) in the part's own axes, the coordinates of its top and bottom faces.
inline void part_local(const PreparedPart& p, double px, double py, double& lx, double& ly) {
  const double ex = px - p.cx_m;
  const double ey = py - p.cy_m;
  lx = p.cos_yaw * ex + p.sin_yaw * ey;
  ly = -p.sin_yaw * ex + p.cos_yaw * ey;
}

// Where a horizontal ray from inside the room meets the walls' plane.
struct WallHit {
  double s = kInf;
  int wall = 0;      // index as in PreparedScene
  double u_m = 0.0;  // position along the wall
  double cos_incidence = 1.0;
};

inline WallHit wall_hit(const PreparedScene& sc, double ox, double oy, double dx, double dy) {
  WallHit w;
  const double tx = dx > 0.0 ? (sc.size_x_m - ox) / dx : dx < 0.0 ? -ox / dx : kInf;
  const double ty = dy > 0.0 ? (sc.size_y_m - oy) / dy : dy < 0.0 ? -oy / dy : kInf;
  if (tx <= ty) {
    w.s = tx;
    w.wall = dx > 0.0 ? 1 : 0;
    w.u_m = oy + tx * dy;
    w.cos_incidence = std::abs(dx);
  } else {
    w.s = ty;
    w.wall = dy > 0.0 ? 3 : 2;
    w.u_m = ox + ty * dx;
    w.cos_incidence = std::abs(dy);
  }
  return w;
}

}  // namespace parallax::sim
