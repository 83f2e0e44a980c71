// Configuration from options: the components' configurations as pure functions of the
// parsed parameters (fw_options.hpp) and the robot description. No I/O, no hardware: what
// parallax-fw runs with can be checked in a unit test.
#pragma once

#include "firmware/app/control_task.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/exec/task.hpp"
#include "firmware/main/fw_options.hpp"
#include "hal/board.hpp"

namespace parallax::fw {

hal::BoardConfig board_config(const Options& o);
exec::SafetyConfig safety_config(const Options& o);
// The action shield: the robot's footprint and ramp (control::with_robot) with the
// profile's / file's / flags' options.
control::ShieldConfig shield_config(const Options& o, const config::RobotParams& robot);
app::ControlConfig control_config(const Options& o, const config::RobotParams& robot);

// What the policy file says about how it must run (control::PolicyMeta's flags).
struct PolicyFlags {
  bool sector_memory = true;
  bool action_shield = false;
  bool occupancy_grid = false;
  bool subgoal = false;
  bool people = false;
  bool motion = false;  // the motion state (needs people)
};
// Without the links to other objects (decision event, band helper): the wiring sets them.
app::PerceptionConfig perception_config(const Options& o, const config::RobotParams& robot,
                                        PolicyFlags policy);

// The two tasks' release specs. Under lockstep both on the fixed grid; in real time
// perception starts when a frame arrives and control also wakes on a written decision
// (`decision_ready`).
struct TaskSpecs {
  exec::TaskSpec control;
  exec::TaskSpec perception;
};
TaskSpecs task_specs(const config::RobotParams& robot, bool lockstep, hal::Event* decision_ready);

}  // namespace parallax::fw
