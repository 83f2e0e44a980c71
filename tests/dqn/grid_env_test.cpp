// NavEnv with the occupancy grid as the state's source: what the world holds near the robot
// the grid holds too (the map that remembers), also beside the robot, out of the camera's
// view, and while the robot waits there.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/world/footprint.hpp"
#include "tools/dqn/baselines.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/evaluate.hpp"

namespace parallax::dqn {
namespace {

EnvConfig grid_config() {
  EnvConfig cfg;
  cfg.use_memory = false;
  cfg.use_grid = true;
  cfg.use_subgoal = true;
  cfg.use_shield = true;
  cfg.shield = control::deployed_shield_config();
  cfg.max_steps = 600;
  return cfg;
}

// True if the grid holds an occupied cell that overlaps obstacle f (its centre within half a
// cell diagonal, 0.036 m, of the footprint) and lies within 0.2 m of q, the obstacle's point
// nearest the robot: inside the post (diameter up to 0.2 m) or on its face.
bool held_near(const mapping::OccupancyGrid& grid, const sim::Footprint& f,
               const Eigen::Vector2d& q) {
  constexpr double kCell = 0.05;
  for (double dy = -0.2; dy <= 0.2 + 1e-9; dy += kCell) {
    for (double dx = -0.2; dx <= 0.2 + 1e-9; dx += kCell) {
      const Eigen::Vector2d c((std::floor((q.x() + dx) / kCell) + 0.5) * kCell,
                              (std::floor((q.y() + dy) / kCell) + 0.5) * kCell);
      if ((c - q).norm() > 0.2 || !grid.occupied_at(c.x(), c.y())) continue;
      if (sim::signed_distance_m(f, c) <= 0.036) return true;
    }
  }
  return false;
}

// Every decision, every obstacle whose surface is within the grid shield's reach (footprint +
// margin, 0.24 m) and a cell (0.05 m) of the robot centre is held by an occupied cell on it
// (held_near). Not necessarily at the near point: the side of a post facing the robot may
// have been seen only briefly, and such weak cells fade while the robot stands beside the
// post out of view (on clutter:4 the face cells, seen once 12 s before, faded while a cell on
// the post's flank 0.17 m from the near point stayed). The DWA baseline drives (it often
// stalls beside a post for tens of seconds in clutter: the case a fast decay lost).
TEST(GridEnv, ObstaclesNearTheRobotAreInTheGrid) {
  std::string err;
  const auto worlds = worlds_from_spec("clutter:1-6", err);
  ASSERT_FALSE(worlds.empty()) << err;
  int near = 0;
  int known = 0;
  for (std::size_t w = 0; w < worlds.size(); ++w) {
    NavEnv env(worlds[w], grid_config(), 5 + w);
    env.reset();
    DwaController dwa;
    while (!env.done()) {
      (void)env.step_velocity(dwa.act(env));
      const control::Pose2& p = env.pose();
      const Eigen::Vector2d c(p.x_m, p.y_m);
      for (const sim::Footprint& f :
           sim::robot_level_footprints(env.world(), env.time_s(), {}, sim::Movers::kInclude)) {
        if (sim::signed_distance_m(f, c) > 0.29) continue;
        const Eigen::Vector2d q = sim::closest_point_m(f, c);
        ++near;
        if (held_near(env.local_map()->grid(), f, q)) {
          ++known;
        } else {
          ADD_FAILURE() << worlds[w].name << " t=" << env.time_s() << " obstacle " << f.obstacle_id
                        << " near the robot is not in the grid";
        }
      }
    }
  }
  EXPECT_GT(near, 300);  // the case happens
  EXPECT_EQ(known, near);
}

}  // namespace
}  // namespace parallax::dqn
