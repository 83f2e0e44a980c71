// The space-time planner (eval-policy --controller st|st-oracle|st-walks|...): with a blind
// walker timed to cross the robot's straight way to the goal, driving straight collides; the
// oracle, which knows where the walker will be, and the planners on the tracks, which see it
// coming, reach the goal without touching it.
#include "tools/dqn/space_time_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "sim_hal/world/obstacles.hpp"
#include "tools/dqn/env.hpp"

namespace parallax::dqn {
namespace {

// The robot at (1, 5) facing its goal (9, 5); a walker from (5, 9) southwards at 0.5 m/s
// reaches y = 5 after 8 s, when a robot at full speed (0.5 m/s) reaches x = 5.
sim::World crossing() {
  sim::World w;
  w.name = "crossing";
  w.size_x_m = 10;
  w.size_y_m = 10;
  w.start = {1, 5, 0};
  w.goal_m = {9, 5};
  w.obstacles.push_back(sim::make_walking_person(1, {{5, 9}, {5, 0.5}}, 0.5, 3));
  w.obstacles.back().walker = sim::WalkerBehaviour::kBlind;
  return w;
}

EnvConfig tracked_people_env() {
  EnvConfig c;
  c.dynamic = true;
  c.use_memory = false;
  c.use_grid = true;
  c.use_subgoal = true;
  c.track_people = true;
  c.obs.disparity_noise_px = 0;
  c.obs.dropout = 0;
  c.max_steps = 400;
  return c;
}

template <class Act>
StepResult drive(NavEnv& env, Act&& act) {
  StepResult r;
  while (!(r = env.step_velocity(act(env))).done) {
  }
  return r;
}

TEST(SpaceTimePlanner, ReachesTheGoalWhereDrivingStraightMeetsTheWalker) {
  NavEnv straight(crossing(), tracked_people_env(), 1);
  straight.reset();
  const StepResult s = drive(straight, [](const NavEnv& e) {
    return control::BodyVelocity{0.5, std::clamp(2.0 * e.heading_error_rad(), -2.0, 2.0)};
  });
  EXPECT_EQ(s.outcome, control::StepOutcome::kCollision);  // the scene is a threat

  NavEnv env(crossing(), tracked_people_env(), 1);
  env.reset();
  SpaceTimePlanner oracle(SpaceTimeConfig{.knowledge = Knowledge::kTruth});
  const StepResult r = drive(env, [&](const NavEnv& e) { return oracle.act(e); });
  EXPECT_EQ(r.outcome, control::StepOutcome::kGoal);
  EXPECT_FALSE(r.timeout);

  NavEnv tracked(crossing(), tracked_people_env(), 1);
  tracked.reset();
  SpaceTimePlanner planner;
  const StepResult t = drive(tracked, [&](const NavEnv& e) { return planner.act(e); });
  EXPECT_EQ(t.outcome, control::StepOutcome::kGoal);
  EXPECT_FALSE(t.timeout);

  NavEnv now_env(crossing(), tracked_people_env(), 1);
  now_env.reset();
  SpaceTimePlanner now(SpaceTimeConfig{.knowledge = Knowledge::kTruth, .constant_velocity = true});
  EXPECT_EQ(now.name(), "st-now");
  const StepResult n = drive(now_env, [&](const NavEnv& e) { return now.act(e); });
  EXPECT_EQ(n.outcome, control::StepOutcome::kGoal);
  EXPECT_FALSE(n.timeout);

  // The walk memory, fed by the tracks. (Perfect tracks of the walkers in view, st-seen-walks,
  // never hold this walker: it keeps a constant bearing of 45°, outside the 70° view, all the
  // way to the contact, and only its arms and shoulder reach into the view.)
  NavEnv walks_env(crossing(), tracked_people_env(), 1);
  walks_env.reset();
  SpaceTimePlanner walks(SpaceTimeConfig{.knowledge = Knowledge::kWalks});
  EXPECT_EQ(walks.name(), "st-walks");
  const StepResult w = drive(walks_env, [&](const NavEnv& e) { return walks.act(e); });
  EXPECT_EQ(w.outcome, control::StepOutcome::kGoal);
  EXPECT_FALSE(w.timeout);
}

}  // namespace
}  // namespace parallax::dqn
