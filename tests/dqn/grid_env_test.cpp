// NavEnv with the occupancy grid as the state's source: what the world holds near the robot
// the grid holds too (the map that remembers), also beside the robot, out of the camera's
// view, and while the robot waits there.
#include <gtest/gtest.h>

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

// Every decision, every obstacle whose surface is within the grid shield's reach (footprint +
// margin, 0.24 m) and a cell (0.05 m) of the robot centre: an occupied cell within 0.15 m of
// the obstacle's point nearest the robot, i.e. inside the post (radius up to 0.1 m) or on its
// face. Not nearer: the side of a post facing the robot may never have been seen, and rays
// grazing a post clear the cells it only partly covers, so the cells held can lie on the far
// side (0.124 m off the near point was measured on clutter:5). The DWA baseline
// drives (it often stalls beside a post for tens of seconds in clutter: the case a fast
// decay lost).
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
        if (env.local_map()->grid().nearest_occupied_m(q.x(), q.y(), 0.2) < 0.15) {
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
