#include "firmware/main/fw_outcome.hpp"

namespace parallax::fw {

bool clock_lost(const RunEnd& e) {
  return e.reason == exec::StopReason::kClockStopped && e.loss != hal::ClockLoss::kShutdown;
}

Outcome classify(const RunEnd& e) {
  const bool lost = clock_lost(e);
  const bool sim_ended = e.reason == exec::StopReason::kClockStopped && !lost;
  const bool stopped =
      e.final_state == exec::SafetyState::kSafeStop || e.final_state == exec::SafetyState::kFault;
  Outcome o;
  if (lost) {
    o.outcome = "clock_lost";
    o.message = std::string("the clock was lost (") + hal::to_string(e.loss) +
                "): wheels commanded to zero, enable off";
  } else if (e.mission_end == app::MissionEnd::kGoalReached) {
    o.outcome = "goal_reached";
    o.message = "goal reached by odometry; robot stopped";
  } else if (stopped) {
    o.outcome = e.final_state == exec::SafetyState::kFault ? "fault" : "safe_stop";
    o.message = std::string("supervisor ") + exec::to_string(e.final_state) + " (" +
                exec::to_string(e.last_cause) + ")";
  } else if (sim_ended) {
    o.outcome = e.goal_reached ? "goal_reached" : "sim_ended";
    o.message = "the simulator ended the run";
  } else if (e.mission_end == app::MissionEnd::kTimeLimit) {
    o.outcome = "time_limit";
    o.message = "--duration-s reached";
  } else {
    o.outcome = "interrupted";
    o.message = "stopped by a signal";
  }
  o.exit_code = (lost || stopped || o.outcome == "interrupted") ? kExitStopped : kExitOk;
  return o;
}

}  // namespace parallax::fw
