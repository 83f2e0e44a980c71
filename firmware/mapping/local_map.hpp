// The robot's local map: the rolling occupancy grid, the five sectors read from it and the
// subgoal planner on it, updated once per camera frame. The one place where a frame's depth
// readings become the policy's picture of the world when the policy file's flags say
// "occupancy grid" (control/policy.hpp, kPolicyFlagOccupancyGrid, kPolicyFlagSubgoal): the
// firmware's perception task and the DQN tool's environment both run it, so training and
// flight cannot drift apart. docs/occupancy-grid.md and docs/subgoal-planner.md describe the
// parts; this class only sequences them.
//
// Per frame (update()): the readings go into the grid, which fades, recentres and casts them
// from the pose; the sectors are read around the pose; with use_subgoal the planner snapshots
// the grid and plans toward the mission goal (every frame: its expansion budget bounds the
// work). When the robot is enclosed in the map inflated by footprint + margin (no path, or
// no unblocked start: it squeezed into a pocket whose mouth the margin closes), the planner
// plans once more on the map inflated by the footprint alone, so the robot leaves the way it
// came instead of steering at the goal through the pocket's end (counted: tight_plans).
// The target the state and the shield steer to is the planner's subgoal when the
// straight way is blocked (PlanStatus kReached or kPartial) and the mission goal otherwise,
// also when planning fails (the failure is counted per reason and the robot keeps steering
// to the goal, with the shield still in charge of contact).
//
// Frames and units: odometry frame (x forward at start, y left, yaw CCW, radians), metres,
// seconds. Fixed capacity: the grid, the planner and the person tracker are members (about 1 MB:
// construct once at init, statically or on the heap). No allocation, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/state_builder.hpp"
#include "firmware/mapping/camera_readings.hpp"
#include "firmware/mapping/occupancy_grid.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "firmware/mapping/person_tracker.hpp"
#include "firmware/mapping/subgoal_planner.hpp"
#include "firmware/mapping/walk_memory.hpp"

namespace parallax::mapping {

struct LocalMapConfig {
  GridConfig grid{};
  PlannerConfig planner{};
  // Plan a subgoal (the policy file's kPolicyFlagSubgoal); off: the target is the goal.
  bool use_subgoal = true;
  // Track people (docs/person-tracker.md): the person tracker runs on the frame's person
  // boxes; person boxes are not added to the grid, and the band columns inside a confirmed
  // person's columns whose depth is within person_depth_tolerance_m of the person's only
  // clear the cells up to the person (no hit), so a walker leaves no trail of occupied
  // cells; the sectors hold the tracked people where they are now (people_sectors.hpp), and
  // forecast_people() gives the shield where they will be (people_forecast.hpp). Off (the
  // default): every reading goes into the grid as it is and the tracker does not run, as the
  // shipped policies were trained.
  bool track_people = false;
  double person_depth_tolerance_m = 0.5;
  // Only walking people are kept out of the grid: a confirmed track at least this fast. A
  // person standing still is an obstacle like any other, and the grid remembers it after the
  // tracker has let it go (a track unseen for max_coast_s is deleted).
  double walking_min_speed_mps = 0.3;
  PeopleForecastConfig people{};
  PersonTrackerConfig tracker{};  // its camera fields are ignored: the grid's are used
  // With track_people: remember the people who pace a line (walk_memory.hpp) and give the
  // shield each trusted walk's stretch instead of its track's constant-velocity forecast,
  // also after the tracker has let the person go (people_forecast.hpp). Off by default: with
  // the shipped DQN it halved the at-fault collisions with blind walkers but made the robot
  // wait for reactive ones (docs/experiments/walk-shield-2026-12-25.md; parallax-fw
  // --walks, eval-policy --walks).
  bool remember_walks = false;
  WalkMemoryConfig walks{};
};

// The grid's camera and the planner's footprint from `robot`, the rest at the defaults; the
// planner inflates by the footprint plus `clearance_margin_m`, the shield's margin, so that a
// planned way is one the shield lets the robot drive (a planner inflating by the footprint
// alone led the robot into gaps the shield then refused, where it turned to and fro).
LocalMapConfig local_map_config_for(const config::RobotParams& robot, bool use_subgoal,
                                    double clearance_margin_m);

// What one frame leaves for the state and the shield.
struct LocalMapView {
  SectorRanges sectors{};  // around the pose, sector 0 left; never NaN
  // With track_people: per sector, the walking people's fastest closing speed (m/s, ≥ 0;
  // people_sectors.hpp), for the motion state; all 0 without.
  std::array<double, kGridSectors> closing_mps{};
  PlanResult plan{};        // this frame's plan (status kNoMap when use_subgoal is off)
  double target_x_m = 0.0;  // the subgoal or the mission goal (odometry frame)
  double target_y_m = 0.0;
  bool subgoal_active = false;  // target is the subgoal, not the goal
};

// The view's sectors as the state builder takes them (same order and units).
inline control::SectorDistances sector_distances(const LocalMapView& v) {
  control::SectorDistances d;
  for (std::size_t k = 0; k < kGridSectors; ++k)
    d.nearest_m[k] = v.sectors.nearest_m[k];
  return d;
}

// The view's closing speeds as the state builder takes them (same order and units).
inline control::SectorClosing sector_closing(const LocalMapView& v) {
  control::SectorClosing c;
  for (std::size_t k = 0; k < kGridSectors; ++k)
    c.closing_mps[k] = v.closing_mps[k];
  return c;
}

struct LocalMapCounters {
  std::uint32_t frames = 0;
  std::uint32_t subgoal_frames = 0;  // frames whose target was a subgoal
  std::uint32_t plan_failures = 0;   // frames whose plan gave no subgoal (per reason: planner)
  std::uint32_t tight_plans = 0;     // frames planned again with the footprint alone
  // track_people: person boxes kept out of the grid, and band columns that only cleared
  // up to a confirmed person.
  std::uint32_t person_boxes_excluded = 0;
  std::uint32_t person_columns_cleared = 0;
};

class LocalMap {
 public:
  explicit LocalMap(const LocalMapConfig& c = {});

  // Forgets the map (a new mission).
  void reset();
  // One camera frame: `readings` seen from `robot` at t_s, the mission goal (goal_x_m,
  // goal_y_m). Returns this frame's view (also view()).
  const LocalMapView& update(const CameraReadings& readings, const GridPose& robot, double t_s,
                             double goal_x_m, double goal_y_m);

  [[nodiscard]] const LocalMapView& view() const { return view_; }
  [[nodiscard]] const OccupancyGrid& grid() const { return grid_; }
  [[nodiscard]] const SubgoalPlanner& planner() const { return planner_; }
  // The person tracker (runs only with track_people).
  [[nodiscard]] const PersonTracker& tracker() const { return tracker_; }
  // The walks remembered (fed only with track_people and remember_walks).
  [[nodiscard]] const WalkMemory& walks() const { return walks_; }
  // With track_people: the tracked people rolled forward over the shield `c`'s horizon and
  // steps, seen from `robot` (for mapping::shield_actions); nullptr without track_people.
  const PeopleForecast* forecast_people(const GridPose& robot, const control::ShieldConfig& c);
  [[nodiscard]] const PeopleForecast& people_forecast() const { return forecast_; }
  [[nodiscard]] const LocalMapCounters& counters() const { return counters_; }
  [[nodiscard]] const LocalMapConfig& config() const { return cfg_; }

 private:
  LocalMapConfig cfg_;
  OccupancyGrid grid_;
  SubgoalPlanner planner_;
  PersonTracker tracker_;
  WalkMemory walks_;
  PeopleForecast forecast_;
  double frame_t_s_ = 0.0;  // the last frame's time
  void add_readings_without_people(const CameraReadings& readings);
  [[nodiscard]] bool walking(const PersonSpan& p) const;

  LocalMapView view_{};
  LocalMapCounters counters_{};
};

}  // namespace parallax::mapping
