// One screen of parallax-monitor as text: robot (supervisor, pose, velocities), the last
// decision (state, Q-values, action), detections and every diagnostics status. Pure: the
// caller adds the ANSI "home + clear" and writes it, so a test can read the screen.
#pragma once

#include <string>

#include "tools/monitor/monitor_state.hpp"

namespace parallax::monitor {

struct ViewOptions {
  int width = 100;
  bool colour = true;  // ANSI colours for levels and stale data
  unsigned domain = 0;
  double stale_after_s = 2.0;
  std::string status_line;  // e.g. the result of a command just sent
};

std::string render(const MonitorState& s, Clock_ns now_ns, const ViewOptions& o);

}  // namespace parallax::monitor
