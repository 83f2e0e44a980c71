// Occlusion between detected boxes, for the per-box distance (BoxDepthEstimator).
//
// A box's interior often holds pixels of a nearer object that stands in front of it. The
// histogram aggregate then finds the occluder's disparity (the nearest strong peak) and
// reports the occluder's distance for the hidden object. The cure here: measure the boxes
// of one frame nearest first; each measured box becomes an Occluder for the boxes after it;
// an occluder claims the pixels inside its (slightly grown) box whose disparity is at or
// above its own minus a tolerance (its pixels, and the census window's "foreground
// fattening" around its silhouette), and those pixels are removed before aggregating.
// Pixels of the farther object inside the occluder's box (its corners) keep their smaller
// disparities and stay in. A box that could not be measured claims every pixel of its box
// (nothing is known about its depth, and losing pixels is better than keeping wrong ones).
//
// Nearest first = lowest bottom edge first: every obstacle stands on the floor and the
// camera is level (mount pitch of a few degrees at most), so the floor contact of a nearer
// object is lower in the image; an occluded object's visible bottom is higher still (the
// occluder hides it or it is farther). Ties (both cut by the image's bottom border) go to
// the larger box, then the lower index, so the order is a pure function of the boxes.
//
// Everything here is fixed-size and allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/detections.hpp"
#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception {

struct Occluder {
  PixelRect rect{};               // the nearer box, grown by the margin, clipped to the image
  float min_disparity_px = 0.0F;  // pixels in rect at or above this are claimed; ≤ 0: all
  float distance_m = 0.0F;        // its measured distance, 0 when it has no measurement
};

// The processing order of `d`: order[0..n) holds indices into d.items, nearest first.
// Returns n = min(d.count, kMaxDetections).
std::size_t occlusion_order(const Detections& d, std::array<std::uint8_t, kMaxDetections>& order);

// The Occluder of detection `det` after it was measured. `ok`/`disparity_px`/`distance_m`
// are its result; `band_fraction`/`band_px` set the tolerance below its disparity
// (max(band_px, band_fraction·d)); `margin_px` grows its box on every side. Boxes with
// non-finite corners give an empty rect (they claim nothing).
Occluder make_occluder(const Detection& det, bool ok, float disparity_px, float distance_m,
                       int margin_px, float band_fraction, float band_px, int width_px,
                       int height_px);

struct MaskResult {
  int masked_px = 0;           // valid disparities removed
  float nearest_m = 0.0F;      // nearest measured occluder that removed any, 0 if none
  bool by_unmeasured = false;  // an occluder without a measurement removed some
};

// Sets to kNoDisparity every valid disparity of `disp` (which covers the left-image
// rectangle `roi`, pixel (x, y) of disp = (roi.x0 + x, roi.y0 + y)) that one of `nearer`
// claims.
MaskResult mask_occluded(const DisparityView& disp, const PixelRect& roi,
                         std::span<const Occluder> nearer);

}  // namespace parallax::perception
