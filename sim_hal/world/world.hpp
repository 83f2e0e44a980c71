// The simulated world: a rectangular arena with walls and obstacles made of vertical
// primitives (cylinders and boxes standing on the floor or raised above it).
//
// Frame: world x east, y north, z up; the arena spans [0, size_x_m] × [0, size_y_m];
// walls stand on its border. An obstacle's parts are given in the obstacle's own frame
// (origin at `position_m`, rotated by `yaw_rad`), so a moving person carries its legs,
// torso, arms and head along. Units are in the names.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace parallax::sim {

enum class ObstacleKind : std::uint8_t { kPerson, kBox, kPillar };
const char* to_string(ObstacleKind k);

struct Rgb {
  std::uint8_t r = 128, g = 128, b = 128;
};

// Surface pattern used by the renderer (all have enough texture for stereo matching).
enum class Texture : std::uint8_t { kPlain, kStripes, kChecker, kNoise, kCloth };

struct Part {
  enum class Shape : std::uint8_t { kCylinder, kBox };
  Shape shape = Shape::kCylinder;
  std::string name;                         // "leg_l", "torso", "head", "body", ...
  Eigen::Vector2d centre_m{0, 0};           // in the obstacle frame
  double radius_m = 0.1;                    // cylinder
  Eigen::Vector2d half_extent_m{0.1, 0.1};  // box, along its own axes
  double yaw_rad = 0.0;                     // box orientation in the obstacle frame
  double z_min_m = 0.0;
  double z_max_m = 1.0;
  Rgb colour{};
  Texture texture = Texture::kNoise;
};

struct Pose2d {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// How a walking person reacts to the robot. Blind walkers follow their polyline whatever
// happens (a pure function of time); reactive ones see the robot in their field of view
// and avoid it (walkers.hpp), so their motion depends on the robot and is stepped.
enum class WalkerBehaviour : std::uint8_t { kBlind, kReactive };
const char* to_string(WalkerBehaviour b);
// "blind" or "reactive"; false (b unchanged) for anything else.
bool parse_walker_behaviour(const std::string& s, WalkerBehaviour& b);

// What a reactive walker has walked so far: its pose every step_s from t = 0 and the state
// the next step starts from. Runtime state written by advance_walkers() (walkers.hpp), not
// part of the world file. Empty poses: not stepped yet, and the walker follows its
// polyline as a blind one does.
struct WalkerTrack {
  double step_s = 0.05;
  std::vector<Pose2d> poses;  // poses[k] at t = k * step_s
  Eigen::Vector2d velocity_m_s{0, 0};
  std::size_t target = 1;        // index of the waypoint it heads for
  int direction = 1;             // +1 along the waypoint list, -1 back
  double robot_seen_s = -1e300;  // when it last saw the robot
};

struct Obstacle {
  int id = 0;  // unique in the world, > 0 (0 is "no obstacle" in instance images)
  ObstacleKind kind = ObstacleKind::kBox;
  Eigen::Vector2d position_m{0, 0};
  double yaw_rad = 0.0;
  std::vector<Part> parts;
  // Moving persons: walk waypoint to waypoint (then back along the list), at speed_m_s.
  std::vector<Eigen::Vector2d> waypoints_m;
  double speed_m_s = 0.0;
  WalkerBehaviour walker = WalkerBehaviour::kBlind;  // only for a moving obstacle
  WalkerTrack track;                                 // reactive walkers, once stepped
  [[nodiscard]] bool moving() const { return waypoints_m.size() >= 2 && speed_m_s > 0.0; }
  [[nodiscard]] bool reactive() const { return moving() && walker == WalkerBehaviour::kReactive; }
  // A reactive walker with a track: its pose comes from the track, not the polyline.
  [[nodiscard]] bool stepped() const { return reactive() && !track.poses.empty(); }
};

struct World {
  std::string name;
  double size_x_m = 6.0;
  double size_y_m = 6.0;
  double wall_height_m = 1.0;
  Pose2d start{};
  Eigen::Vector2d goal_m{5, 5};
  double goal_radius_m = 0.25;  // the mission succeeds inside this distance
  std::vector<Obstacle> obstacles;
  std::uint64_t seed = 0;    // texture and lighting variation
  double light_level = 1.0;  // overall brightness factor (0.5..1.5)
};

// An obstacle's part in the world frame at time t_s (moving persons advance along their
// waypoints; static obstacles ignore t_s).
struct PlacedPart {
  const Part* part = nullptr;
  int obstacle_id = 0;
  ObstacleKind kind = ObstacleKind::kBox;
  Eigen::Vector2d centre_m{0, 0};
  double yaw_rad = 0.0;
};

// Position and heading of an obstacle at time t_s. A stepped reactive walker: its track,
// linear between steps with the heading of the step's end; before t = 0 its first pose,
// after the last step its last pose (it waits until stepped further).
Pose2d obstacle_pose_at(const Obstacle& o, double t_s);

// The polyline pose alone (what a blind walker does), for any walking obstacle.
Pose2d polyline_pose_at(const Obstacle& o, double t_s);

// Appends the world-frame parts of every obstacle at t_s to `out` (cleared first).
void place_parts(const World& w, double t_s, std::vector<PlacedPart>& out);

}  // namespace parallax::sim
