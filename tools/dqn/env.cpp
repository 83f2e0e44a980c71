#include "tools/dqn/env.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "firmware/control/robot_configs.hpp"
#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/walkers.hpp"

namespace parallax::dqn {
namespace {
// The memory's and the shield's robot fields from the robot description (the firmware
// wires them the same way); the memory's columns and range are the state's.
EnvConfig with_memory_geometry(EnvConfig c) {
  c.memory = control::with_robot(c.memory, c.robot);
  c.memory.image_width_px = c.state.image_width_px;
  c.memory.max_range_m = c.state.max_range_m;
  c.shield = control::with_robot(c.shield, c.robot);
  // The grid clears what the dense band sees empty: the analytic camera must emulate it.
  // On the grid the shield never creeps into contact, as the firmware runs it there
  // (control::grid_shield_config()'s two options, on top of any preset).
  if (c.use_grid) {
    c.obs.band_readings = true;
    c.shield = control::on_grid(c.shield, c.grid_margin_m, c.grid_margin_per_speed_s);
    c.shield.person_stop_distance_m = c.grid_person_stop_m;
  }
  return c;
}
}  // namespace

control::SectorMemoryConfig NavEnv::shield_memory_config(const EnvConfig& c) {
  control::SectorMemoryConfig m = c.memory;
  m.horizon_s = c.shield.memory_horizon_s;
  m.keep_within_m = c.shield.memory_keep_within_m;
  m.body_depth_m = c.shield.memory_body_depth_m;
  return m;
}

std::uint32_t NavEnv::policy_flags(const EnvConfig& c) {
  const bool people = c.use_grid && c.track_people;
  return control::policy_flags(c.use_memory, c.use_shield, c.use_grid, c.use_grid && c.use_subgoal,
                               people, people && c.motion_state);
}

bool NavEnv::shield_active() const {
  return cfg_.use_shield && (cfg_.use_memory || cfg_.use_grid);
}

control::ShieldResult NavEnv::shield(const control::QValues& q) const {
  if (!shield_active()) {
    control::ShieldResult r;
    r.allowed.fill(true);
    r.any_safe = true;
    return r;
  }
  if (cfg_.use_grid) {
    const control::Pose2& p = plant_.pose();
    return mapping::shield_actions(
        map_->grid(), p, goal_.heading_error_rad, plant_.velocity().v_m_s, cfg_.actions,
        cfg_.shield, q, nullptr, plant_.velocity().omega_rad_s,
        map_->forecast_people({p.x_m, p.y_m, p.yaw_rad}, cfg_.shield), &people_);
  }
  return control::shield_actions(shield_memory_, plant_.pose(), goal_.heading_error_rad,
                                 plant_.velocity().v_m_s, cfg_.actions, cfg_.shield, q,
                                 cfg_.shield.avoid_unseen ? &views_ : nullptr,
                                 plant_.velocity().omega_rad_s, &people_);
}

NavEnv::NavEnv(sim::World world, const EnvConfig& cfg, std::uint64_t seed,
               std::unique_ptr<ObservationSource> source)
    : world_(std::move(world)),
      cfg_(with_memory_geometry(cfg)),
      seed_(seed),
      source_(std::move(source)),
      plant_(control::kinematic_limits(cfg.robot)),
      memory_(cfg_.memory),
      shield_memory_(shield_memory_config(cfg_)),
      views_(shield_memory_config(cfg_)),
      people_(shield_memory_config(cfg_), cfg_.shield.person_hold_s,
              cfg_.shield.person_moving_min_m_s) {
  if (cfg_.use_grid) {
    mapping::LocalMapConfig m =
        mapping::local_map_config_for(cfg_.robot, cfg_.use_subgoal, cfg_.shield.margin_m);
    m.track_people = cfg_.track_people;
    m.remember_walks = cfg_.remember_walks;
    map_ = std::make_unique<mapping::LocalMap>(m);
  }
  if (!source_)
    source_ = std::make_unique<AnalyticObservation>(cfg_.robot, cfg_.state, cfg_.obs, cfg_.dynamic);
  set_world(world_);
}

void NavEnv::set_world(sim::World w) {
  world_ = std::move(w);
  static_footprints_ = sim::robot_level_footprints(world_, 0.0, {}, sim::Movers::kInclude);
}

void NavEnv::observe() {
  const control::Pose2& p = plant_.pose();
  camera_ = source_->observe(world_, {p.x_m, p.y_m, p.yaw_rad}, time_s_);
  mission_ = control::goal_relative(p, world_.goal_m.x(), world_.goal_m.y());
  if (cfg_.use_grid) {
    const mapping::LocalMapView& v = map_->update(source_->readings(), {p.x_m, p.y_m, p.yaw_rad},
                                                  time_s_, world_.goal_m.x(), world_.goal_m.y());
    if (cfg_.use_shield && cfg_.shield.person_stop_distance_m > 0.0) {
      people_.begin_frame(p, time_s_);
      mapping::add_person_boxes(source_->readings(), people_);
    }
    sectors_ = mapping::sector_distances(v);
    goal_ = v.subgoal_active ? control::goal_relative(p, v.target_x_m, v.target_y_m) : mission_;
    state_ = control::build_state(sectors_, goal_, cfg_.state);
    if (cfg_.motion_state && cfg_.track_people)
      control::set_closing_speeds(state_, mapping::sector_closing(v));
    return;
  }
  if (cfg_.use_memory) {
    memory_.update(camera_, p, time_s_);
    if (cfg_.use_shield) shield_memory_.update(camera_, p, time_s_);
    if (cfg_.use_shield && cfg_.shield.avoid_unseen) views_.update(camera_, p, time_s_);
    if (cfg_.use_shield && cfg_.shield.person_stop_distance_m > 0.0) {
      people_.begin_frame(p, time_s_);
      mapping::add_person_boxes(source_->readings(), people_);
    }
    sectors_ = memory_.sectors(p);
  } else {
    sectors_ = camera_;
  }
  goal_ = mission_;
  state_ = control::build_state(sectors_, goal_, cfg_.state);
}

control::PolicyState NavEnv::reset() {
  // Per-episode noise stream from (seed, episode): episodes are reproducible one by one.
  const std::uint64_t s = seed_ * 0x9E3779B97F4A7C15ULL + (++episode_) * 0xBF58476D1CE4E5B9ULL;
  source_->reset(world_, s);
  plant_.reset({world_.start.x_m, world_.start.y_m, world_.start.yaw_rad});
  memory_.clear();
  shield_memory_.clear();
  views_.clear();
  people_.clear();
  sim::reset_walkers(world_);
  if (map_) map_->reset();
  time_s_ = 0.0;
  done_ = false;
  stats_ = {};
  initial_goal_m_ = std::max(
      std::hypot(world_.goal_m.x() - world_.start.x_m, world_.goal_m.y() - world_.start.y_m), 1e-3);
  observe();
  return state_;
}

StepResult NavEnv::step(std::size_t action) {
  if (shield_active())  // the governed speed (independent of Q)
    return step_velocity(control::shielded_velocity(action, shield({}), cfg_.actions));
  return step_velocity(control::action_velocity(action, goal_.heading_error_rad, cfg_.actions));
}

StepResult NavEnv::step_velocity(const control::BodyVelocity& target) {
  StepResult r;
  if (done_) {
    r.state = state_;
    r.done = true;
    return r;
  }
  const double period = cfg_.actions.decision_period_s;
  const int n = std::clamp(cfg_.control_substeps, 1, 16);
  // Reactive walkers move over the step seeing the robot as it is at its start.
  if (const control::Pose2& p = plant_.pose(); cfg_.dynamic)
    sim::advance_walkers(
        world_, time_s_ + period,
        {{p.x_m, p.y_m},
         plant_.velocity().v_m_s * Eigen::Vector2d(std::cos(p.yaw_rad), std::sin(p.yaw_rad)),
         cfg_.robot.chassis.footprint_radius_m});
  const KinematicStep ks = plant_.step(target, n, period / n);
  // Collision: straight sweeps through every (n / chords)-th waypoint.
  const int chords = std::clamp(cfg_.collision_chords, 1, n);
  const double radius = cfg_.robot.chassis.footprint_radius_m;
  bool collided = false;
  int prev = 0;
  for (int c = 1; c <= chords && !collided; ++c) {
    const int idx = c == chords ? n : (c * n) / chords;
    const control::Pose2& a = ks.waypoints[static_cast<std::size_t>(prev)];
    const control::Pose2& b = ks.waypoints[static_cast<std::size_t>(idx)];
    const Eigen::Vector2d pa(a.x_m, a.y_m);
    const Eigen::Vector2d pb(b.x_m, b.y_m);
    const double ta = time_s_ + period * prev / n;
    const double tb = time_s_ + period * idx / n;
    const sim::Contact hit =
        cfg_.dynamic
            ? sim::first_contact(world_, pa, pb, ta, tb, {radius, cfg_.robot.chassis.height_m})
            : sim::first_contact_among(static_footprints_, world_.size_x_m, world_.size_y_m, pa, pb,
                                       ta, tb, radius);
    if (hit.hit) {
      collided = true;
      stats_.collision_at_fault = sim::robot_at_fault(hit, (pb - pa) / std::max(tb - ta, 1e-9));
      plant_.set_pose({hit.robot_centre_m.x(), hit.robot_centre_m.y(), b.yaw_rad});
      plant_.stop();
    }
    prev = idx;
  }
  time_s_ += period;
  stats_.path_length_m += ks.distance_m;
  observe();
  if (cfg_.track_clearance) {
    const control::Pose2& p = plant_.pose();
    const Eigen::Vector2d c(p.x_m, p.y_m);
    const double cl =
        cfg_.dynamic
            ? sim::clearance_at(world_, c, time_s_, {radius, cfg_.robot.chassis.height_m})
                  .distance_m
            : sim::clearance_among(static_footprints_, world_.size_x_m, world_.size_y_m, c, radius)
                  .distance_m;
    stats_.min_clearance_m = std::min(stats_.min_clearance_m, cl);
  }
  control::RewardResult rr = control::step_reward(
      {mission_.distance_m, initial_goal_m_, goal_.heading_error_rad, collided}, cfg_.reward);
  if (rr.outcome == control::StepOutcome::kRunning && cfg_.shaping.proximity_gain > 0.0) {
    double dmin = cfg_.state.max_range_m;
    for (double d : sectors_.nearest_m)
      dmin = std::min(dmin, d);
    const double r0 = cfg_.robot.chassis.footprint_radius_m;
    const double span = std::max(cfg_.shaping.proximity_range_m - r0, 1e-3);
    rr.reward -= cfg_.shaping.proximity_gain *
                 std::clamp((cfg_.shaping.proximity_range_m - dmin) / span, 0.0, 1.0);
  }
  ++stats_.steps;
  stats_.total_reward += rr.reward;
  r.state = state_;
  r.reward = rr.reward;
  r.outcome = rr.outcome;
  r.done = rr.outcome != control::StepOutcome::kRunning;
  if (!r.done && stats_.steps >= cfg_.max_steps) {
    r.done = true;
    r.timeout = true;
  }
  stats_.outcome = rr.outcome;
  stats_.timeout = r.timeout;
  done_ = r.done;
  return r;
}

VecEnv::VecEnv(std::vector<std::unique_ptr<NavEnv>> envs, int threads)
    : envs_(std::move(envs)), threads_(std::max(threads, 1)) {}

void VecEnv::step(const std::vector<std::size_t>& actions, std::vector<StepResult>& out) {
  out.resize(envs_.size());
  const std::size_t n = envs_.size();
  const std::size_t t = std::min<std::size_t>(static_cast<std::size_t>(threads_), n);
  auto run = [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i)
      out[i] = envs_[i]->step(actions[i]);
  };
  if (t <= 1) {
    run(0, n);
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(t - 1);
  const std::size_t chunk = (n + t - 1) / t;
  for (std::size_t k = 1; k < t; ++k)
    pool.emplace_back(run, std::min(k * chunk, n), std::min((k + 1) * chunk, n));
  run(0, std::min(chunk, n));
}

}  // namespace parallax::dqn
