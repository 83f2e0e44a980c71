#include <gtest/gtest.h>
#include <cmath>
#include <cstdio>
#include "firmware/control/policy.hpp"
#include "tools/dqn/baselines.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/evaluate.hpp"
namespace parallax::dqn {
TEST(Dbg, Track) {
  std::string err;
  const auto worlds = worlds_from_spec(getenv("DBG_WORLD") ? getenv("DBG_WORLD") : "clutter:1", err);
  EnvConfig cfg;
  cfg.use_memory = false; cfg.use_grid = true; cfg.use_subgoal = true; cfg.use_shield = true;
  cfg.shield = control::deployed_shield_config(); cfg.max_steps = 1000;
  static std::array<std::uint8_t, control::kPolicyFileBytes + 1> buf{};
  control::Policy pol; ASSERT_EQ(pol.load_file(getenv("DBG_MODEL") ? getenv("DBG_MODEL") : "/tmp/t.pxpl", buf), control::PolicyStatus::kOk);
  NavEnv env(worlds[0], cfg, 99);
  env.reset();
  DqnController dqn(pol);
  const double t0 = getenv("DBG_T0") ? atof(getenv("DBG_T0")) : 0, t1 = getenv("DBG_T1") ? atof(getenv("DBG_T1")) : 100;
  while (!env.done()) {
    const control::QValues q = pol.q_values(env.state());
    const control::ShieldResult sh = env.shield(q);
    const auto ch = control::choose_action(q, &sh, env.heading_error_rad(), cfg.actions);
    (void)env.step_velocity(ch.velocity);
    const control::Pose2& p = env.pose();
    const auto& v = env.local_map()->view();
    if (env.time_s() >= t0 && env.time_s() <= t1)
      std::printf("t=%5.1f pose %.2f %.2f %+.2f | plan %-12s tgt %.2f %.2f sub %d exp %5d len %.2f | h %+.2f a=%zu v %.2f w %+.2f shield %s\n",
                  env.time_s(), p.x_m, p.y_m, p.yaw_rad, mapping::to_string(v.plan.status), v.target_x_m, v.target_y_m, v.subgoal_active, v.plan.expansions, v.plan.path_length_m,
                  env.heading_error_rad(), ch.action, ch.velocity.v_m_s, ch.velocity.omega_rad_s, control::to_string(sh.reason));
  }
}
}
