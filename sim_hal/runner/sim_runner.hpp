// One simulated mission: the world, the plant, the two motor-controller nodes on the CAN
// bus, the stereo camera publishing to shared memory, and the clock — stepped at 1 kHz
// until the goal, a collision, the time limit, or the firmware going away.
//
// Per 1 ms tick t (lockstep handshake in lockstep_channel.hpp):
//   lockstep: publish t, then wait until the firmware, if due at t, is asleep again;
//   realtime: sleep until t
//   log the frames the firmware sent; motor controllers step (PI, feedback, heartbeat)
//   plant advances 1 ms; the swept footprint is checked for first contact
//   every camera period: render the view at the pose, publish it (and, with --save-frames,
//   write every N-th left image as left_<frame counter>.png)
//   with --progress: a JSON line {t_s, x_m, y_m, goal_m, frames} every progress period,
//   flushed, for a supervising process (parallax-hil)
#pragma once

#include <memory>
#include <string>

#include "sim_hal/runner/sim_config.hpp"
#include "sim_hal/runner/sim_report.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

class SimRunner {
 public:
  explicit SimRunner(SimConfig config);
  ~SimRunner();
  SimRunner(const SimRunner&) = delete;
  SimRunner& operator=(const SimRunner&) = delete;

  // Loads the world and opens the bus, camera channel and clock. False with error() set.
  bool init();
  // Runs the mission to its end; writes the log, report, trajectory and map if asked.
  SimReport run();
  // Asks run() to stop at the next tick (signal handlers).
  void request_stop();

  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const World& world() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string error_;
};

}  // namespace parallax::sim
