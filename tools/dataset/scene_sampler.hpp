// Random worlds and poses for rendered detector frames, shared by parallax-gen-dataset and
// parallax-eval-perception: split s of seed S draws its world seeds from S·1e6 + s·1e5 + k,
// each world gives `views_per_world` frames from random collision-free poses, most of them
// facing an obstacle. The same arguments give the same sequence of (world, pose, time).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/random_world.hpp"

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

class SceneSampler {
 public:
  SceneSampler(std::uint64_t seed, int split, int views_per_world)
      : seed_(seed),
        split_(static_cast<std::uint64_t>(split)),
        views_(views_per_world < 1 ? 1 : views_per_world),
        rng_(seed * 7919 + static_cast<std::uint64_t>(split)) {}

  // Frame k (called with k = 0, 1, 2, ...): the world (replaced every views_per_world
  // frames), the pose and the scene time. False (with `error`) if no world could be made.
  bool next(int k, sim::World& world, sim::Pose2d& pose, double& t_s, std::string& error) {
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
  std::mt19937_64 rng_;
};

}  // namespace parallax::tools
