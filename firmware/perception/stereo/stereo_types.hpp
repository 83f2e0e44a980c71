// Common types of the stereo depth library (parallax_stereo): image views, pixel
// rectangles and the "measurement or no measurement" status every stage returns.
//
// Images are 8-bit grey, row-major, borrowed (never owned) through GreyView. Disparity maps
// are float pixels, borrowed through DisparityView; kNoDisparity marks "no measurement".
#pragma once

#include <cstddef>
#include <cstdint>

namespace parallax::perception {

// A read-only 8-bit grey image owned by someone else.
struct GreyView {
  const std::uint8_t* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  std::size_t stride_bytes = 0;  // bytes from one row to the next (>= width_px)

  [[nodiscard]] bool valid() const {
    return data != nullptr && width_px > 0 && height_px > 0 &&
           stride_bytes >= static_cast<std::size_t>(width_px);
  }
  [[nodiscard]] const std::uint8_t* row(int y) const {
    return data + static_cast<std::size_t>(y) * stride_bytes;
  }
};

// Disparity value that means "no measurement" (invalid, occluded, ambiguous, untextured).
inline constexpr float kNoDisparity = -1.0F;

// A writable float disparity map owned by someone else (disparity in left-image pixels).
struct DisparityView {
  float* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  std::size_t stride_floats = 0;  // floats from one row to the next (>= width_px)

  [[nodiscard]] bool valid() const {
    return data != nullptr && width_px > 0 && height_px > 0 &&
           stride_floats >= static_cast<std::size_t>(width_px);
  }
  [[nodiscard]] float* row(int y) const {
    return data + static_cast<std::size_t>(y) * stride_floats;
  }
};

// Inclusive pixel rectangle [x0, x1] × [y0, y1]; empty when x1 < x0 or y1 < y0.
struct PixelRect {
  int x0 = 0;
  int y0 = 0;
  int x1 = -1;
  int y1 = -1;
  [[nodiscard]] bool empty() const { return x1 < x0 || y1 < y0; }
  [[nodiscard]] int width_px() const { return x1 - x0 + 1; }
  [[nodiscard]] int height_px() const { return y1 - y0 + 1; }
};

// Why a stage did or did not produce a measurement. Anything but kOk means "no
// measurement": the numbers next to it must not be used.
enum class StereoStatus : std::uint8_t {
  kOk,
  kNotInitialised,    // init() not called or failed
  kBadInput,          // null/mis-sized images, non-finite box coordinates
  kEmptyBox,          // box with no area (or smaller than the matcher's minimum)
  kOutsideImage,      // box does not overlap the image
  kNoTexture,         // too few textured pixels to match
  kNoValidDisparity,  // textured, but matches failed the uniqueness / left-right checks
  kOutOfRange,        // robust disparity below the minimum (farther than the max range)
  kCapacityExceeded,  // request larger than the buffers sized at init
  kBadCalibration,    // calibration file missing, malformed or inconsistent
  kOccluded,          // too little of the object is left once nearer detected boxes are
                      // removed (BoxDepth::occluder_m is a lower bound of its distance)
};

const char* to_string(StereoStatus s);

}  // namespace parallax::perception
