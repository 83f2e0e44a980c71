#include "firmware/perception/stereo/box_occlusion.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::perception {

namespace {

// Strict "a is processed before b": lower bottom edge, then larger area, then lower index.
bool nearer_first(const Detection& a, std::size_t ia, const Detection& b, std::size_t ib) {
  const float ba = std::max(a.y0, a.y1);
  const float bb = std::max(b.y0, b.y1);
  if (ba != bb) return ba > bb;
  const float aa = std::fabs((a.x1 - a.x0) * (a.y1 - a.y0));
  const float ab = std::fabs((b.x1 - b.x0) * (b.y1 - b.y0));
  if (aa != ab) return aa > ab;
  return ia < ib;
}

bool finite_box(const Detection& d) {
  return std::isfinite(d.x0) && std::isfinite(d.x1) && std::isfinite(d.y0) && std::isfinite(d.y1);
}

}  // namespace

std::size_t occlusion_order(const Detections& d, std::array<std::uint8_t, kMaxDetections>& order) {
  const std::size_t n = std::min(d.count, kMaxDetections);
  // Insertion sort: n ≤ 32, stable and allocation-free. Non-finite boxes (compare false
  // every way) would break a strict weak order, so they go last in index order.
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite_box(d.items[i])) continue;
    std::size_t j = m++;
    while (j > 0 && nearer_first(d.items[i], i, d.items[order[j - 1]], order[j - 1])) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = static_cast<std::uint8_t>(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite_box(d.items[i])) order[m++] = static_cast<std::uint8_t>(i);
  }
  return n;
}

Occluder make_occluder(const Detection& det, bool ok, float disparity_px, float distance_m,
                       int margin_px, float band_fraction, float band_px, int width_px,
                       int height_px) {
  Occluder o;
  if (!finite_box(det) || width_px <= 0 || height_px <= 0) return o;
  const float x0 = std::min(det.x0, det.x1) - static_cast<float>(margin_px);
  const float x1 = std::max(det.x0, det.x1) + static_cast<float>(margin_px);
  const float y0 = std::min(det.y0, det.y1) - static_cast<float>(margin_px);
  const float y1 = std::max(det.y0, det.y1) + static_cast<float>(margin_px);
  if (x1 < 0.0F || y1 < 0.0F || x0 > static_cast<float>(width_px - 1) ||
      y0 > static_cast<float>(height_px - 1)) {
    return o;  // empty rect
  }
  // Outward rounding: a pixel partly inside the box is claimed.
  o.rect.x0 = static_cast<int>(std::floor(std::max(x0, 0.0F)));
  o.rect.y0 = static_cast<int>(std::floor(std::max(y0, 0.0F)));
  o.rect.x1 = static_cast<int>(std::ceil(std::min(x1, static_cast<float>(width_px - 1))));
  o.rect.y1 = static_cast<int>(std::ceil(std::min(y1, static_cast<float>(height_px - 1))));
  if (ok && disparity_px > 0.0F) {
    const float tol = std::max(band_px, band_fraction * disparity_px);
    // Stays > 0, so a measured occluder never claims the pixels of a far background.
    o.min_disparity_px = std::max(disparity_px - tol, 0.5F * disparity_px);
    o.distance_m = distance_m;
  }
  return o;
}

MaskResult mask_occluded(const DisparityView& disp, const PixelRect& roi,
                         std::span<const Occluder> nearer) {
  MaskResult r;
  if (!disp.valid() || roi.empty()) return r;
  for (const Occluder& o : nearer) {
    // The occluder's rect in disp coordinates, clipped to the map.
    const int x0 = std::max(o.rect.x0, roi.x0) - roi.x0;
    const int x1 = std::min({o.rect.x1, roi.x1, roi.x0 + disp.width_px - 1}) - roi.x0;
    const int y0 = std::max(o.rect.y0, roi.y0) - roi.y0;
    const int y1 = std::min({o.rect.y1, roi.y1, roi.y0 + disp.height_px - 1}) - roi.y0;
    if (o.rect.empty() || x1 < x0 || y1 < y0) continue;
    const bool all = !(o.min_disparity_px > 0.0F);
    int masked = 0;
    for (int y = y0; y <= y1; ++y) {
      float* row = disp.row(y);
      for (int x = x0; x <= x1; ++x) {
        if (row[x] < 0.0F) continue;
        if (all || row[x] >= o.min_disparity_px) {
          row[x] = kNoDisparity;
          ++masked;
        }
      }
    }
    if (masked == 0) continue;
    r.masked_px += masked;
    if (all) {
      r.by_unmeasured = true;
    } else if (r.nearest_m <= 0.0F || o.distance_m < r.nearest_m) {
      r.nearest_m = o.distance_m;
    }
  }
  return r;
}

}  // namespace parallax::perception
