#include "sim_hal/runner/sim_robot.hpp"

namespace parallax::sim {

RobotDisc robot_disc(const config::RobotParams& robot) {
  return {robot.chassis.footprint_radius_m, robot.chassis.height_m};
}

SimRobot::SimRobot(const config::RobotParams& robot, PlantOptions plant_options)
    : plant_(robot, plant_options), disc_(robot_disc(robot)) {}

Contact SimRobot::advance(const World& w, double t_s, double dt_s) {
  if (collided_) return {};
  const Pose2d before = plant_.pose();
  plant_.advance_s(dt_s);
  const Pose2d after = plant_.pose();
  const Contact c =
      first_contact(w, {before.x_m, before.y_m}, {after.x_m, after.y_m}, t_s, t_s + dt_s, disc_);
  if (c.hit) {
    collided_ = true;
    plant_.set_pose({c.robot_centre_m.x(), c.robot_centre_m.y(), after.yaw_rad});
    plant_.set_blocked(true);
  }
  return c;
}

Clearance SimRobot::clearance(const World& w, double t_s) const {
  const Pose2d p = plant_.pose();
  return clearance_at(w, {p.x_m, p.y_m}, t_s, disc_);
}

}  // namespace parallax::sim
