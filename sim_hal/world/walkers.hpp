// Reactive walkers: people who see the robot and step out of its way.
//
// A blind walker's pose is a function of time (its polyline, world.hpp). A reactive one
// depends on where the robot was, so it is stepped: advance_walkers() moves every reactive
// walker of a world in fixed steps (WalkerParams::step_s) up to a time, given the robot as
// it is now, and appends the poses to the walker's track (Obstacle::track); everything that
// asks for a pose by time (obstacle_pose_at: collision, clearance, renderer, observation)
// then reads the track. The simulator's plant loop and the DQN environment call it before
// they move the robot over the next interval, so the track always covers that interval.
//
// The model is velocity-obstacle sampling in the manner of RVO (van den Berg, Lin and
// Manocha 2008): each step a walker heads for the next waypoint of its polyline at its
// preferred speed (Obstacle::speed_m_s), and when something is near (the robot it has seen,
// another reactive walker in view, a static obstacle or a wall) it picks, among sampled
// velocities, the one that minimises |v − v_preferred| + avoid_weight / time-to-collision.
// The robot is taken to keep its velocity and is avoided with a personal-space margin; other
// walkers share the avoidance (reciprocal velocity obstacles). The walker's velocity then
// moves towards the choice with bounded acceleration and speed.
//
// Field of view: a walker sees the robot when the robot's centre is within sight_range_m of
// its own and within ±sight_half_angle_rad of the way it faces; it keeps avoiding a robot it
// saw up to memory_s ago. Deterministic: same world, same robot inputs → same tracks.
#pragma once

#include <Eigen/Core>
#include <numbers>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

struct WalkerParams {
  double step_s = 0.05;                                  // walker update period
  double sight_range_m = 4.0;                            // centre to centre
  double sight_half_angle_rad = 0.5 * std::numbers::pi;  // ±90° about the heading
  double memory_s = 1.0;           // keeps avoiding a robot seen this recently
  double personal_space_m = 0.30;  // gap kept between the walker's and the robot's circles
  double walker_gap_m = 0.10;      // gap kept between two walkers' circles
  double horizon_s = 4.0;          // time-to-collision beyond this costs nothing
  double static_horizon_s = 1.5;   // the same for static obstacles and walls
  double avoid_weight = 1.0;       // m/s · s: weight of 1 / time-to-collision
  double max_accel_m_s2 = 2.0;     // |Δv| per second
  double max_speed_factor = 1.3;   // top speed = factor × preferred speed
  double waypoint_reached_m = 0.25;
};

// The robot as a walker perceives it, at the time advance_walkers() is called.
struct RobotSeen {
  Eigen::Vector2d position_m{0, 0};
  Eigen::Vector2d velocity_m_s{0, 0};  // world frame
  double radius_m = 0.20;
};

// True if the world has a reactive walker (the only kind that needs stepping).
bool has_reactive_walkers(const World& w);

// Forgets every reactive walker's track: the next advance_walkers() starts again at t = 0.
void reset_walkers(World& w);

// Steps the reactive walkers until their tracks cover [0, t_s] (the last step may end up
// to one step after t_s); each step sees `robot` as given. No-op for blind walkers and
// for times already covered.
void advance_walkers(World& w, double t_s, const RobotSeen& robot, const WalkerParams& p = {});

// Whether a walker facing yaw_rad at `walker` sees a point at `target`.
bool walker_sees(const Eigen::Vector2d& walker_m, double yaw_rad, const Eigen::Vector2d& target_m,
                 const WalkerParams& p = {});

}  // namespace parallax::sim
