// Human-readable decoding of Parallax bus frames for logs and the demo, driven by the
// protocol tables (every signal with its unit), e.g.
//   WHEEL_CMD      Counter=3 Enable=1 LeftOmega=1.250rad/s RightOmega=0.830rad/s
#pragma once

#include <string>

#include "hal/can_frame.hpp"

namespace parallax::tools {

std::string describe_frame(const hal::CanFrame& f);

}  // namespace parallax::tools
