// What the control task needs from whoever runs it (the executive in parallax-fw, a fake
// in tests): the deadline record of the control task and a way to end the mission.
#pragma once

#include <cstdint>

namespace parallax::app {

struct DeadlineMisses {
  std::uint64_t control = 0;
  std::uint64_t perception = 0;
};

class MissionHost {
 public:
  virtual ~MissionHost() = default;
  // Consecutive deadline misses of the control task so far (for the safety supervisor).
  [[nodiscard]] virtual std::uint32_t control_consecutive_misses() const = 0;
  // Ends the run after the current job (mission complete or time limit).
  virtual void request_stop() = 0;
  // Called at the start of the control task's first job: init is over (the host takes its
  // "heap allocations after init" baseline here).
  virtual void on_first_cycle() {}
  // Deadline misses per task so far, for telemetry (any thread's counters may be read).
  [[nodiscard]] virtual DeadlineMisses deadline_misses() const { return {}; }
};

}  // namespace parallax::app
