#include "tools/dqn/space_time_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "firmware/mapping/local_map.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "sim_hal/world/footprint.hpp"

namespace parallax::dqn {
namespace {

// One sequence of the beam: where the robot is after its segments, how fast, its first
// command, the least clearance so far and the distances to the target summed.
struct Node {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double v_m_s = 0.0, w_rad_s = 0.0;
  control::BodyVelocity first{};
  double clearance_m = std::numeric_limits<double>::infinity();
  double progress = 0.0;
  double cost = 0.0;
};

double approach(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

// The primitives: v in {0, ½, 1} × the speed limit, ω in {-1, -½, 0, ½, 1} × the turn limit.
constexpr std::array<double, 3> kV{0.0, 0.5, 1.0};
constexpr std::array<double, 5> kW{-1.0, -0.5, 0.0, 0.5, 1.0};

// truth[1..]: the footprints now, each walker's moved on at its velocity of the last
// step_s (footprints come in the same order at every time: by obstacle, then part).
void truth_now_rolled_forward(const sim::World& world, double t_s, double step_s,
                              std::vector<std::vector<sim::Footprint>>& truth) {
  const auto now = sim::robot_level_footprints(world, t_s, {}, sim::Movers::kInclude);
  const auto before =
      sim::robot_level_footprints(world, std::max(0.0, t_s - step_s), {}, sim::Movers::kInclude);
  const bool paired = before.size() == now.size();
  for (std::size_t k = 1; k < truth.size(); ++k) {
    truth[k] = now;
    if (!paired) continue;
    const double ahead_s = static_cast<double>(k) * step_s;
    for (std::size_t i = 0; i < now.size(); ++i) {
      if (before[i].obstacle_id != now[i].obstacle_id || t_s < step_s) continue;
      const Eigen::Vector2d v = (now[i].centre_m - before[i].centre_m) / step_s;
      truth[k][i].centre_m += v * ahead_s;
    }
  }
}

// True when a point (world frame) is within the camera's HFOV seen from its mount (any range,
// occlusion ignored): what the st-seen ablations count as "the view holds it".
bool centre_in_view(const NavEnv& env, double x_m, double y_m) {
  const control::Pose2& pose = env.pose();
  const config::RobotParams& robot = env.config().robot;
  const double ex = pose.x_m + robot.camera.mount_forward_m * std::cos(pose.yaw_rad);
  const double ey = pose.y_m + robot.camera.mount_forward_m * std::sin(pose.yaw_rad);
  const double bearing =
      std::remainder(std::atan2(y_m - ey, x_m - ex) - pose.yaw_rad, 2.0 * std::numbers::pi);
  return std::abs(bearing) <= 0.5 * robot.camera.hfov_rad;
}

}  // namespace

void SpaceTimePlanner::note_seen(const NavEnv& env) {
  const double t = env.time_s();
  if (t < last_t_s_) last_seen_t_s_.clear();
  last_t_s_ = t;
  for (const sim::Footprint& f :
       sim::robot_level_footprints(env.world(), t, {}, sim::Movers::kInclude)) {
    if (f.kind == sim::ObstacleKind::kPerson && centre_in_view(env, f.centre_m.x(), f.centre_m.y()))
      last_seen_t_s_[f.obstacle_id] = t;
  }
}

bool SpaceTimePlanner::known(const sim::Footprint& f, double t_s) const {
  if (f.kind != sim::ObstacleKind::kPerson) return true;
  const auto it = last_seen_t_s_.find(f.obstacle_id);
  return it != last_seen_t_s_.end() && t_s - it->second <= c_.seen_for_s;
}

void SpaceTimePlanner::perfect_tracks(const NavEnv& env) {
  const double t = env.time_s();
  perfect_.clear();
  for (const sim::Obstacle& o : env.world().obstacles) {
    if (o.kind != sim::ObstacleKind::kPerson || !o.moving()) continue;
    const sim::Pose2d now = sim::obstacle_pose_at(o, t);
    if (!centre_in_view(env, now.x_m, now.y_m)) continue;
    const sim::Pose2d before = sim::obstacle_pose_at(o, std::max(0.0, t - c_.step_s));
    const double dt = t - std::max(0.0, t - c_.step_s);
    mapping::Track tr;
    tr.id = static_cast<std::uint32_t>(o.id) + 1U;
    tr.status = mapping::TrackStatus::kConfirmed;
    tr.x << now.x_m, now.y_m, dt > 0.0 ? (now.x_m - before.x_m) / dt : 0.0,
        dt > 0.0 ? (now.y_m - before.y_m) / dt : 0.0;
    tr.last_seen_t_s = t;
    tr.seen = true;
    tr.in_view = true;
    perfect_.push_back(tr);
  }
}

std::string SpaceTimePlanner::name() const {
  if (c_.knowledge == Knowledge::kTracks) return "st";
  if (c_.knowledge == Knowledge::kWalks) return c_.look_first ? "st-look" : "st-walks";
  if (c_.knowledge == Knowledge::kSeenWalks)
    return c_.look_first ? "st-seen-look" : "st-seen-walks";
  if (c_.seen_only) return c_.constant_velocity ? "st-seen-now" : "st-seen";
  return c_.constant_velocity ? "st-now" : "st-oracle";
}

void SpaceTimePlanner::truth_over_horizon(const NavEnv& env, std::size_t checks,
                                          std::vector<std::vector<sim::Footprint>>& truth) {
  const sim::World& world = env.world();
  truth.resize(checks + 1);
  if (c_.constant_velocity) {
    truth_now_rolled_forward(world, env.time_s(), c_.step_s, truth);
  } else {
    for (std::size_t k = 1; k <= checks; ++k)
      truth[k] = sim::robot_level_footprints(
          world, env.time_s() + static_cast<double>(k) * c_.step_s, {}, sim::Movers::kInclude);
  }
  if (c_.seen_only) {
    note_seen(env);
    for (auto& at_k : truth)
      std::erase_if(at_k, [&](const sim::Footprint& f) { return !known(f, env.time_s()); });
  }
}

bool SpaceTimePlanner::update_walks_and_look(const NavEnv& env, control::BodyVelocity& look) {
  if (env.time_s() < last_t_s_) going_ = false;  // a new episode
  last_t_s_ = env.time_s();
  if (c_.knowledge == Knowledge::kSeenWalks) {
    perfect_tracks(env);
    walks_.update(perfect_, env.time_s());
  } else {
    walks_.update(env.local_map()->tracker(), env.time_s());
  }
  if (!c_.look_first || going_) return false;
  bool learnt = true;
  for (const mapping::Walk& w : walks_.walks())
    if (walks_.walked(w) && !(walks_.trusted(w) && w.lo_is_end && w.hi_is_end)) learnt = false;
  going_ = env.time_s() >= c_.look_max_s || (learnt && env.time_s() >= c_.look_min_s);
  if (going_) return false;
  const double e = env.heading_error_rad();  // goal bearing − heading
  if (e < -c_.look_sweep_rad) sweep_ = -1;
  if (e > c_.look_sweep_rad) sweep_ = 1;
  look = {0.0, sweep_ * c_.look_rate_rad_s};
  return true;
}

void SpaceTimePlanner::walks_over_horizon(const NavEnv& env, std::size_t checks,
                                          std::vector<WalkerPath>& paths,
                                          std::unordered_set<std::uint32_t>& walked) const {
  for (const mapping::Walk& w : walks_.walks()) {
    if (!walks_.trusted(w)) continue;
    WalkerPath path(checks + 1);
    mapping::WalkSpan p;
    for (std::size_t k = 0; k <= checks; ++k) {
      (void)walks_.predict_span(w, env.time_s() + static_cast<double>(k) * c_.step_s, p);
      path[k] = {{p.x0_m, p.y0_m}, {p.x1_m, p.y1_m}};
    }
    paths.push_back(std::move(path));
    if (w.track_id != 0) walked.insert(w.track_id);
  }
  // st-seen-walks: the walkers in view without a trusted walk, at constant velocity.
  for (const mapping::Track& t : perfect_) {
    if (walked.contains(t.id)) continue;
    WalkerPath path(checks + 1);
    for (std::size_t k = 0; k <= checks; ++k) {
      const double ahead_s = static_cast<double>(k) * c_.step_s;
      const Eigen::Vector2d at{t.x_m() + t.vx_mps() * ahead_s, t.y_m() + t.vy_mps() * ahead_s};
      path[k] = {at, at};
    }
    paths.push_back(std::move(path));
  }
}

control::BodyVelocity SpaceTimePlanner::act(const NavEnv& env) {
  const EnvConfig& cfg = env.config();
  const mapping::LocalMap* map = env.local_map();
  const double wmax = cfg.robot.limits.max_angular_rad_s;
  if (map == nullptr) return {0.0, env.heading_error_rad() > 0 ? wmax : -wmax};
  const double radius = cfg.robot.chassis.footprint_radius_m;
  const int per_segment = std::max(1, static_cast<int>(std::lround(c_.segment_s / c_.step_s)));
  const int depth = std::max(1, c_.depth);
  const std::size_t checks =
      static_cast<std::size_t>(depth) * static_cast<std::size_t>(per_segment);
  const double horizon_s = static_cast<double>(checks) * c_.step_s;

  // Clearance at check k (time k · step_s from now) of a robot centred at (x, y).
  Clearance clearance;
  std::vector<std::vector<sim::Footprint>> truth;
  mapping::PeopleForecast people;
  // st-walks: each trusted walk's person at every check, and the tracks they stand for.
  std::vector<WalkerPath> walk_paths;
  std::unordered_set<std::uint32_t> walked;
  const double walk_reach_m = radius + map->tracker().config().person_radius_m;
  if (c_.knowledge == Knowledge::kTruth) {
    truth_over_horizon(env, checks, truth);
    const sim::World& world = env.world();
    clearance = [&](double x, double y, std::size_t k) {
      double c = std::min({x, world.size_x_m - x, y, world.size_y_m - y}) - radius;
      for (const sim::Footprint& f : truth[k])
        c = std::min(c, sim::signed_distance_m(f, {x, y}) - radius);
      return c;
    };
  } else {
    // The tracks over the whole horizon, at the forecast's capacity (st-seen-walks: none).
    if (c_.knowledge != Knowledge::kSeenWalks)
      people = forecast_tracked_people(*map, env.pose(), horizon_s, control::kMaxShieldSteps,
                                       radius, c_.max_inflation_m);
    if (c_.knowledge == Knowledge::kWalks || c_.knowledge == Knowledge::kSeenWalks) {
      control::BodyVelocity look{};
      if (update_walks_and_look(env, look)) return look;
      walks_over_horizon(env, checks, walk_paths, walked);
    }
    const double cap_m = 0.5;  // the grid is searched this far beyond the footprint
    // The grid's clearance per 5 cm cell, looked up once per decision: the beam's sequences
    // pass the same cells many times, and each search costs microseconds.
    clearance = [&, memo = std::unordered_map<std::int64_t, double>{}](double x, double y,
                                                                       std::size_t k) mutable {
      const auto key = (static_cast<std::int64_t>(std::floor(x / 0.05)) << 32) ^
                       static_cast<std::int64_t>(std::floor(y / 0.05) + (1LL << 31));
      auto [it, fresh] = memo.try_emplace(key, 0.0);
      if (fresh) it->second = map->grid().nearest_occupied_m(x, y, radius + cap_m) - radius;
      double c = it->second;
      // The forecast sample nearest check k's time.
      const auto s = std::min<std::size_t>(
          control::kMaxShieldSteps,
          static_cast<std::size_t>(std::lround(static_cast<double>(k) * control::kMaxShieldSteps /
                                               static_cast<double>(checks))));
      for (std::size_t i = 0; i < people.size(); ++i) {
        const mapping::PersonForecast& p = people.person(i);
        // The map's own walk stretches (LocalMapConfig::remember_walks) are not the tracks:
        // st-walks has its memory, st has none.
        if (p.walk || walked.contains(p.track_id)) continue;
        c = std::min(c, p.distance_m(x, y, s) - p.reach_m[s]);
      }
      for (const WalkerPath& path : walk_paths)
        c = std::min(c, mapping::distance_to_stretch_m(x, y, path[k].a.x(), path[k].a.y(),
                                                       path[k].b.x(), path[k].b.y()) -
                            walk_reach_m);
      return c;
    };
  }
  return search(env, clearance, per_segment, depth);
}

control::BodyVelocity SpaceTimePlanner::search(const NavEnv& env, Clearance& clearance,
                                               int per_segment, int depth) const {
  const EnvConfig& cfg = env.config();
  const double vmax = cfg.robot.limits.max_linear_m_s;
  const double wmax = cfg.robot.limits.max_angular_rad_s;
  const double dv = cfg.robot.limits.max_linear_accel_m_s2 * c_.step_s;
  const double dw = cfg.robot.limits.max_angular_accel_rad_s2 * c_.step_s;
  const double tx = env.local_map()->view().target_x_m;
  const double ty = env.local_map()->view().target_y_m;
  const control::Pose2& pose = env.pose();
  const control::BodyVelocity cur = env.velocity();
  Node root;
  root.x_m = pose.x_m;
  root.y_m = pose.y_m;
  root.yaw_rad = pose.yaw_rad;
  root.v_m_s = cur.v_m_s;
  root.w_rad_s = cur.omega_rad_s;
  std::vector<Node> beam{root};
  std::vector<Node> next;
  bool moved = false;  // one segment at least lived
  // When no first segment lives, the first command that lives longest (and then keeps the
  // most clearance): standing still in a blind walker's way is a collision too.
  control::BodyVelocity escape{};
  int escape_steps = -1;
  double escape_clearance_m = -std::numeric_limits<double>::infinity();
  for (int d = 0; d < depth; ++d) {
    next.clear();
    for (const Node& n : beam) {
      for (const double fv : kV) {
        for (const double fw : kW) {
          Node m = n;
          const control::BodyVelocity cmd{fv * vmax, fw * wmax};
          if (d == 0) m.first = cmd;
          bool alive = true;
          for (int s = 1; s <= per_segment && alive; ++s) {
            m.v_m_s = approach(m.v_m_s, cmd.v_m_s, dv);
            m.w_rad_s = approach(m.w_rad_s, cmd.omega_rad_s, dw);
            m.x_m += m.v_m_s * c_.step_s * std::cos(m.yaw_rad + 0.5 * m.w_rad_s * c_.step_s);
            m.y_m += m.v_m_s * c_.step_s * std::sin(m.yaw_rad + 0.5 * m.w_rad_s * c_.step_s);
            m.yaw_rad += m.w_rad_s * c_.step_s;
            const auto k = static_cast<std::size_t>(d) * static_cast<std::size_t>(per_segment) +
                           static_cast<std::size_t>(s);
            m.clearance_m = std::min(m.clearance_m, clearance(m.x_m, m.y_m, k));
            alive = m.clearance_m > c_.admit_clearance_m;
            if (d == 0 && !alive &&
                (s > escape_steps || (s == escape_steps && m.clearance_m > escape_clearance_m))) {
              escape = cmd;
              escape_steps = s;
              escape_clearance_m = m.clearance_m;
            }
          }
          if (!alive) continue;
          // Nearest the target wins; a little clearance breaks ties towards open space.
          m.progress += std::hypot(tx - m.x_m, ty - m.y_m);
          m.cost = m.progress - 0.1 * std::min(m.clearance_m, 0.5);
          next.push_back(m);
        }
      }
    }
    if (next.empty()) break;  // nothing lives a segment longer: keep the deepest beam
    moved = true;
    const auto keep = std::min(next.size(), static_cast<std::size_t>(std::max(1, c_.beam)));
    std::partial_sort(next.begin(), next.begin() + static_cast<std::ptrdiff_t>(keep), next.end(),
                      [](const Node& a, const Node& b) { return a.cost < b.cost; });
    next.resize(keep);
    beam.swap(next);
  }
  if (!moved) return escape;  // every primitive meets something within a segment
  // The beam is sorted: its first sequence is the best of the deepest that lived.
  return beam.front().first;
}

}  // namespace parallax::dqn
