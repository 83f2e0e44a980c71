// The simulated robot, built from one robot description (firmware/config/robot_params.hpp),
// the one parallax-fw wires its controller from: the plant (wheels, motors, encoders), the
// disc the collision check sweeps and the stereo rig the camera renders with. A robot of
// another size or camera is another description passed here, not edits in the simulator.
#pragma once

#include "firmware/config/robot_params.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"
#include "sim_hal/render/stereo_rig.hpp"
#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// The collision code's view of the robot: its footprint radius and height.
RobotDisc robot_disc(const config::RobotParams& robot);

class SimRobot {
 public:
  explicit SimRobot(const config::RobotParams& robot, PlantOptions plant_options = {});

  // Advances the plant dt_s from t_s, then sweeps the disc along the move; at the first
  // contact the robot is put where it touched and blocked, and it stays there (later calls
  // do nothing). The contact of this call (hit = false: none).
  Contact advance(const World& w, double t_s, double dt_s);
  // Distance from the disc to the nearest obstacle or wall at the current pose.
  [[nodiscard]] Clearance clearance(const World& w, double t_s) const;

  [[nodiscard]] DiffDrivePlant& plant() { return plant_; }
  [[nodiscard]] const DiffDrivePlant& plant() const { return plant_; }
  [[nodiscard]] const RobotDisc& disc() const { return disc_; }
  [[nodiscard]] StereoRig rig() const { return StereoRig::from_config(plant_.params().camera); }
  [[nodiscard]] bool collided() const { return collided_; }

 private:
  DiffDrivePlant plant_;
  RobotDisc disc_;
  bool collided_ = false;
};

}  // namespace parallax::sim
