#include "firmware/config/robot_params.hpp"

#include <cmath>

namespace parallax::config {

double StereoCamera::fx_px() const {
  return 0.5 * width_px / std::tan(0.5 * hfov_rad);
}

}  // namespace parallax::config
