#include "firmware/main/fw_config.hpp"

#include <cmath>

#include "firmware/control/robot_configs.hpp"

namespace parallax::fw {

namespace {

hal::TimeNs period_ns(double rate_hz) {
  return static_cast<hal::TimeNs>(std::llround(1e9 / rate_hz));
}

}  // namespace

hal::BoardConfig board_config(const Options& o) {
  hal::BoardConfig b;
  b.can = o.can;
  b.clock = o.clock;
  b.camera = o.camera;
  b.clock_stall_timeout_ns = static_cast<hal::TimeNs>(o.clock_timeout_ms * 1e6);
  b.attach_timeout_ns = static_cast<hal::TimeNs>(o.attach_timeout_s * 1e9);
  return b;
}

exec::SafetyConfig safety_config(const Options& o) {
  exec::SafetyConfig s;
  s.feedback_timeout_ns = static_cast<hal::TimeNs>(o.feedback_timeout_ms * 1e6);
  return s;
}

control::ShieldConfig shield_config(const Options& o, const config::RobotParams& robot) {
  control::ShieldConfig c = control::with_robot(control::ShieldConfig{}, robot);
  c.margin_m = o.shield_margin_m;
  c.avoid_unseen = o.shield_unseen;
  c.turn_in_place_when_blocked = o.shield_turn_in_place;
  c.keep_turn_direction_when_blocked = o.shield_keep_turn;
  c.stop_when_blocked = o.shield_stop_when_blocked;
  c.contact_only_when_closer = o.shield_only_closer;
  c.memory_keep_within_m = o.shield_memory_keep_m;
  c.memory_body_depth_m = o.shield_memory_body_m;
  c.person_stop_distance_m = o.shield_person_stop_m;
  return c;
}

app::ControlConfig control_config(const Options& o, const config::RobotParams& robot) {
  app::ControlConfig cc;
  cc.period_ns = period_ns(robot.timing.control_rate_hz);
  cc.start = {o.start[0], o.start[1], o.start[2]};
  cc.goal_x_m = o.goal[0];
  cc.goal_y_m = o.goal[1];
  cc.goal_radius_m = o.goal_radius_m;
  cc.limits = control::kinematic_limits(robot);
  cc.odometry = control::odometry_geometry(robot);
  cc.models_ok = true;
  cc.hold_until_reset = o.hold_until_reset;
  return cc;
}

app::PerceptionConfig perception_config(const Options& o, const config::RobotParams& robot,
                                        PolicyFlags policy) {
  app::PerceptionConfig pc;
  pc.camera_period_ns = period_ns(robot.camera.rate_hz);
  pc.test_stall_at_ns = static_cast<hal::TimeNs>(o.test_perception_stall_at_s * 1e9);
  pc.test_stall_ns = static_cast<hal::TimeNs>(o.test_perception_stall_s * 1e9);
  pc.goal_x_m = o.goal[0];
  pc.goal_y_m = o.goal[1];
  pc.start = {o.start[0], o.start[1], o.start[2]};
  // As the policy was trained, unless forced (a contradiction is refused at init).
  pc.use_memory = o.memory == "policy" ? policy.sector_memory : o.memory == "on";
  pc.use_shield = policy.action_shield;
  pc.use_grid = policy.occupancy_grid;
  pc.use_subgoal = policy.subgoal;
  // Written only where the grid files go (write_grid_files): no snapshots without them.
  pc.grid_snapshot_every_s = o.grid_dir.empty() && o.report.empty() ? 0.0 : o.grid_snapshot_every_s;
  pc.shield = shield_config(o, robot);
  // On the grid the shield never creeps into contact (control::grid_shield_config()), and
  // its margin is the grid's.
  if (policy.occupancy_grid)
    pc.shield = control::on_grid(pc.shield, o.grid_margin_m, o.grid_margin_per_speed_s);
  pc.map = mapping::local_map_config_for(robot, policy.subgoal, pc.shield.margin_m);
  pc.map.track_people = o.people == "policy" ? policy.people : o.people == "on";
  pc.map.remember_walks = o.walks;
  pc.use_motion = policy.motion;
  pc.shield_governor = o.shield_governor;
  pc.depth_mode =
      o.depth == "objects" ? perception::DepthMode::kObjectsOnly : perception::DepthMode::kFused;
  // The robot's size, limits and camera: the memory's and the state's camera geometry,
  // Eq. 7's top speed (robot_configs.hpp; the shield's reach and ramp in shield_config).
  pc.memory = control::with_robot(pc.memory, robot);
  pc.state = control::with_robot(pc.state, robot);
  pc.actions = control::with_robot(pc.actions, robot);
  return pc;
}

TaskSpecs task_specs(const config::RobotParams& robot, bool lockstep, hal::Event* decision_ready) {
  const hal::TimeNs control_period = period_ns(robot.timing.control_rate_hz);
  const hal::TimeNs camera_period = period_ns(robot.camera.rate_hz);
  TaskSpecs t{{"control", control_period, control_period, 0},
              // Perception 1 ms after the camera instant, so under lockstep it sees the frame
              // of that instant (the simulator renders it in the tick after the firmware ran).
              {"perception", camera_period, camera_period, hal::kNsPerMs}};
  // In real time the camera's phase is its own: perception starts when a frame arrives
  // (not up to a period later), and the control task also runs the moment a decision is
  // written (not up to 10 ms later). Frame → wheel command is then the perception job plus
  // one control job (firmware/exec/EXECUTIVE.md). Lockstep keeps the fixed grid.
  if (!lockstep) {
    t.perception.input_driven = true;
    t.control.wake_event = decision_ready;
  }
  return t;
}

}  // namespace parallax::fw
