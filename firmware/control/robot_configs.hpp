// The control layer's configurations filled from one robot description
// (firmware/config/robot_params.hpp): wheels, speed and acceleration limits, footprint and
// camera geometry come from the description, the remaining fields (tuning, the policy's
// own values) are kept as the caller set them. Every consumer wires its configs through
// these — parallax-fw, the DQN tool's environment, the scripted driver — so another robot
// is one changed description, not edits in each config's defaults.
#pragma once

#include "firmware/config/robot_params.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/control/actions.hpp"
#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/odometry.hpp"
#include "firmware/control/sector_memory.hpp"
#include "firmware/control/state_builder.hpp"

namespace parallax::control {

KinematicLimits kinematic_limits(const config::RobotParams& robot);
OdometryGeometry odometry_geometry(const config::RobotParams& robot);

// Footprint radius (contact reach = footprint + margin) and the rollout's ramp.
ShieldConfig with_robot(ShieldConfig c, const config::RobotParams& robot);
// Camera columns and the eye's offset from the axle.
SectorMemoryConfig with_robot(SectorMemoryConfig c, const config::RobotParams& robot);
// The camera's image width (sector columns).
StateConfig with_robot(StateConfig c, const config::RobotParams& robot);
// Eq. 7's v_base = the robot's top speed.
ActionConfig with_robot(ActionConfig c, const config::RobotParams& robot);

}  // namespace parallax::control
