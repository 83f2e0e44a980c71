// Random worlds and poses for rendered detector frames, shared by parallax-gen-dataset and
// parallax-eval-perception: split s of seed S draws its world seeds from S·1e6 + s·1e5 + k,
// each world gives `views_per_world` frames from random collision-free poses, most of them
// facing an obstacle. The same arguments give the same sequence of (world, pose, time).
//
// The scene mix says which worlds: `random` (random worlds with up to two walkers, what the
// first detectors were trained on), `tracking` (scenes for a person tracker: random worlds
// with two to five walkers, clutter courses of posts and boxes with walkers among them, and
// crowds; the camera on a walker half the time) or `mixed` (the two alternating world by world).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/clutter_world.hpp"
#include "sim_hal/world/crowd_world.hpp"
#include "sim_hal/world/random_world.hpp"
#include "sim_hal/world/world_draw.hpp"

namespace parallax::tools {

inline sim::Pose2d random_view_pose(const sim::World& w, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(0.3, w.size_x_m - 0.3);
  std::uniform_real_distribution<double> uy(0.3, w.size_y_m - 0.3);
  std::uniform_real_distribution<double> uyaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> jitter(-0.6, 0.6);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (sim::clearance_at(w, p, 0.0).distance_m < 0.05) continue;
    double yaw = uyaw(rng);
    if (!w.obstacles.empty() && u01(rng) < 0.8) {  // mostly look at something
      const auto& o = w.obstacles[rng() % w.obstacles.size()];
      yaw = std::atan2(o.position_m.y() - p.y(), o.position_m.x() - p.x()) + jitter(rng);
    }
    return {p.x(), p.y(), yaw};
  }
  return w.start;
}

enum class SceneMix : std::uint8_t { kRandom, kTracking, kMixed };

inline const char* to_string(SceneMix m) {
  switch (m) {
    case SceneMix::kRandom:
      return "random";
    case SceneMix::kTracking:
      return "tracking";
    case SceneMix::kMixed:
      return "mixed";
  }
  return "?";
}

// "random", "tracking" or "mixed"; false (m unchanged) otherwise.
inline bool parse_scene_mix(const std::string& s, SceneMix& m) {
  for (SceneMix c : {SceneMix::kRandom, SceneMix::kTracking, SceneMix::kMixed}) {
    if (s == to_string(c)) {
      m = c;
      return true;
    }
  }
  return false;
}

// A pose for a tracking frame at time t_s: collision-free then, facing a walker (where it is
// at t_s) half of the time, another obstacle most of the rest.
inline sim::Pose2d tracking_view_pose(const sim::World& w, double t_s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(0.3, w.size_x_m - 0.3);
  std::uniform_real_distribution<double> uy(0.3, w.size_y_m - 0.3);
  std::uniform_real_distribution<double> uyaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<const sim::Obstacle*> walkers;
  for (const auto& o : w.obstacles)
    if (o.moving()) walkers.push_back(&o);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (sim::clearance_at(w, p, t_s).distance_m < 0.05) continue;
    double yaw = uyaw(rng);
    const double pick = u01(rng);
    const sim::Obstacle* target = nullptr;
    if (!walkers.empty() && pick < 0.5) {
      target = walkers[rng() % walkers.size()];
    } else if (!w.obstacles.empty() && pick < 0.9) {
      target = &w.obstacles[rng() % w.obstacles.size()];
    }
    if (target != nullptr) {
      const sim::Pose2d at = sim::obstacle_pose_at(*target, t_s);
      yaw = std::atan2(at.y_m - p.y(), at.x_m - p.x()) + jitter(rng);
    }
    return {p.x(), p.y(), yaw};
  }
  return w.start;
}

// Blind walkers added to a clutter course: straight walks of 1-4 m that keep clear of the
// course's posts and boxes (they walk in the aisles and through the openings).
inline void add_clutter_walkers(sim::World& w, int n, std::uint64_t seed) {
  sim::Rng rng(seed);
  std::vector<std::pair<Eigen::Vector2d, double>> statics;
  for (const auto& o : w.obstacles)
    statics.emplace_back(o.position_m, sim::bounding_radius_m(o));
  const auto clear = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r) {
    const Eigen::Vector2d ab = b - a;
    for (const auto& [c, rc] : statics) {
      const double t = std::clamp((c - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
      if ((a + t * ab - c).norm() < r + rc + 0.05) return false;
    }
    return true;
  };
  const auto inside = [&](const Eigen::Vector2d& q, double r) {
    return q.x() > r + 0.1 && q.y() > r + 0.1 && q.x() < w.size_x_m - r - 0.1 &&
           q.y() < w.size_y_m - r - 0.1;
  };
  const auto walk = [&](double r) -> std::optional<sim::WalkPath> {
    const Eigen::Vector2d from(rng.uniform(0.0, w.size_x_m), rng.uniform(0.0, w.size_y_m));
    const double yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double len = rng.uniform(1.0, 4.0);
    const Eigen::Vector2d to = from + len * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    if (!inside(from, r) || !inside(to, r) || !clear(from, to, r)) return std::nullopt;
    statics.emplace_back(0.5 * (from + to), 0.5 * len + r);  // later walks keep off this one
    return sim::WalkPath{from, to};
  };
  // One walker at a time, so that one finding no walk does not stop the others.
  for (int k = 0; k < n; ++k)
    (void)sim::add_walkers(w, 1, 0.3, 1.4, sim::WalkerBehaviour::kBlind, 60, rng, walk);
}

// A tracking world of world seed `ws` and kind 0 (random with walkers), 1 (clutter with
// walkers) or 2 (crowd), options from rng. nullopt with `error` if none could be made.
inline std::optional<sim::World> make_tracking_world(std::uint64_t ws, std::uint64_t kind,
                                                     std::mt19937_64& rng, std::string& error) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  sim::LoadResult made;
  switch (kind % 3) {
    case 0: {
      sim::RandomWorldOptions wo;
      wo.seed = ws;
      wo.size_x_m = std::round(uni(5.0, 9.0) * 2) / 2;
      wo.size_y_m = std::round(uni(5.0, 9.0) * 2) / 2;
      wo.moving = 2 + static_cast<int>(rng() % 4);
      wo.obstacles = wo.moving + 2 + static_cast<int>(rng() % 9);
      wo.walks_cross = true;
      made = sim::make_random_world(wo);
      if (!made.ok()) {
        wo.size_x_m = wo.size_y_m = 9.0;
        made = sim::make_random_world(wo);
      }
      break;
    }
    case 1: {
      sim::ClutterOptions co;
      co.seed = ws;
      co.density = uni(0.7, 1.6);
      co.length_m = std::round(uni(6.0, 14.0));
      co.width_m = std::round(uni(3.5, 7.0) * 2) / 2;
      const int walkers = 1 + static_cast<int>(rng() % 4);
      made = sim::make_clutter_world(co);
      if (made.ok()) add_clutter_walkers(*made.world, walkers, sim::Rng::mix(ws, 0xC1u));
      break;
    }
    default: {
      sim::CrowdWorldOptions cw;
      cw.seed = ws;
      cw.walkers_n = 3 + static_cast<int>(rng() % 8);
      cw.radius_m = uni(2.0, 4.0);
      made = sim::make_crowd_world(cw);
      break;
    }
  }
  if (!made.ok()) {
    error = made.error;
    return std::nullopt;
  }
  return std::move(*made.world);
}

class SceneSampler {
 public:
  SceneSampler(std::uint64_t seed, int split, int views_per_world, SceneMix mix = SceneMix::kRandom)
      : seed_(seed),
        split_(static_cast<std::uint64_t>(split)),
        views_(views_per_world < 1 ? 1 : views_per_world),
        mix_(mix),
        rng_(seed * 7919 + static_cast<std::uint64_t>(split)) {}

  // Frame k (called with k = 0, 1, 2, ...): the world (replaced every views_per_world
  // frames), the pose and the scene time. False (with `error`) if no world could be made.
  bool next(int k, sim::World& world, sim::Pose2d& pose, double& t_s, std::string& error) {
    const std::uint64_t world_k = static_cast<std::uint64_t>(k / views_);
    const bool tracking =
        mix_ == SceneMix::kTracking || (mix_ == SceneMix::kMixed && world_k % 2 == 1);
    if (tracking) {
      if (k % views_ == 0) {
        // Each kind in turn: world k of a tracking split is kind k % 3 (mixed: the odd
        // worlds, kind (k / 2) % 3).
        const std::uint64_t kind_k = mix_ == SceneMix::kMixed ? world_k / 2 : world_k;
        const std::uint64_t ws = seed_ * 1000000 + split_ * 100000 + world_k;
        auto made = make_tracking_world(ws, kind_k % 3, rng_, error);
        if (!made) return false;
        world = std::move(*made);
        world.light_level = std::uniform_real_distribution<double>(0.6, 1.4)(rng_);
      }
      t_s = std::uniform_real_distribution<double>(0.0, 20.0)(rng_);
      pose = tracking_view_pose(world, t_s, rng_);
      return true;
    }
    if (k % views_ == 0) {
      std::uniform_int_distribution<int> obstacles(3, 14);
      std::uniform_real_distribution<double> size(4.0, 9.0);
      sim::RandomWorldOptions wo;
      wo.seed = seed_ * 1000000 + split_ * 100000 + static_cast<std::uint64_t>(k / views_);
      wo.size_x_m = std::round(size(rng_) * 2) / 2;
      wo.size_y_m = std::round(size(rng_) * 2) / 2;
      wo.obstacles = obstacles(rng_);
      wo.moving = static_cast<int>(rng_() % 3);
      auto made = sim::make_random_world(wo);
      if (!made.ok()) {
        wo.size_x_m = wo.size_y_m = 8.0;
        made = sim::make_random_world(wo);
      }
      if (!made.ok()) {
        error = made.error;
        return false;
      }
      world = std::move(*made.world);
      world.light_level = std::uniform_real_distribution<double>(0.6, 1.4)(rng_);
    }
    pose = random_view_pose(world, rng_);
    t_s = std::uniform_real_distribution<double>(0.0, 20.0)(rng_);
    return true;
  }

 private:
  std::uint64_t seed_;
  std::uint64_t split_;
  int views_;
  SceneMix mix_;
  std::mt19937_64 rng_;
};

}  // namespace parallax::tools
