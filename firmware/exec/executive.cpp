#include "firmware/exec/executive.hpp"

#include <cmath>

namespace parallax::exec {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::kStopRequested:
      return "stop-requested";
    case StopReason::kClockStopped:
      return "clock-stopped";
    case StopReason::kNotRunnable:
      return "not-runnable";
  }
  return "?";
}

double liu_layland_bound_for(std::size_t n) {
  if (n == 0) return 0.0;
  const auto nd = static_cast<double>(n);
  return nd * (std::exp2(1.0 / nd) - 1.0);
}

}  // namespace parallax::exec
