// Which image columns can show a part: the horizontal bearings its bounding circle spans
// from an eye, turned into a column range for a row of rays. Both casters cull parts
// with it before any ray test (most parts are out of most columns).
//
// Row geometry: a pixel's depth-1 ray has body-frame horizontal part (fwd, −a), with
// a = (u − cx)/fx and fwd = cos(pitch) − b·sin(pitch) fixed along a row (1 at pitch 0), so
// bearing ψ (counter-clockwise from forward) has tan ψ = −a/fwd: u = cx − fx·fwd·tan ψ.
#pragma once

#include "sim_hal/render/stereo_rig.hpp"

namespace parallax::sim {

struct BearingSpan {
  bool everywhere = false;  // the eye is inside the circle
  bool nowhere = false;     // the circle is wholly behind the eye
  bool open_left = false;   // reaches past +90° (the left edge of any view)
  bool open_right = false;  // reaches past −90°
  double tan_left = 0.0;    // tan of the left- and rightmost bearings otherwise
  double tan_right = 0.0;
};

// Circle (cx, cy, r) seen from eye (ox, oy) heading (cos_yaw, sin_yaw).
BearingSpan bearing_span(double ox, double oy, double cos_yaw, double sin_yaw, double cx, double cy,
                         double r);

// Columns [u0, u1] (one column of margin) of a row with forward component fwd where the
// circle can appear; false if none.
bool span_columns(const BearingSpan& b, const StereoRig& rig, double fwd, int& u0, int& u1);

}  // namespace parallax::sim
