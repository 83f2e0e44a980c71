// Steps that the seeded world generators (random, crowd, clutter) share: placing walkers one
// by one, each on the first path that fits, and drawing whole worlds until one validates.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/rng.hpp"
#include "sim_hal/world/validate.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

using WalkPath = std::pair<Eigen::Vector2d, Eigen::Vector2d>;  // from, to

// Adds walkers_n walkers with behaviour b to w. Per walker, from rng: a style seed and a
// speed uniform in [min_speed_m_s, max_speed_m_s); then up to `tries` calls path(r), r the
// walker's bounding radius, each drawing a candidate (and recording it when it fits); the
// first that returns a path walks the walker between its ends. False when a walker found
// none.
template <typename Path>
bool add_walkers(World& w, int walkers_n, double min_speed_m_s, double max_speed_m_s,
                 WalkerBehaviour b, int tries, Rng& rng, Path&& path) {
  for (int k = 0; k < walkers_n; ++k) {
    const std::uint64_t style = rng.next_u64();
    const double speed = rng.uniform(min_speed_m_s, max_speed_m_s);
    const double r = bounding_radius_m(make_person(0, {0, 0}, 0.0, style));
    bool placed = false;
    for (int t = 0; t < tries && !placed; ++t) {
      const std::optional<WalkPath> ab = path(r);
      if (!ab) continue;
      w.obstacles.push_back(
          make_walking_person(next_obstacle_id(w), {ab->first, ab->second}, speed, style));
      w.obstacles.back().walker = b;
      placed = true;
    }
    if (!placed) return false;
  }
  return true;
}

// The first world that draw(rng) gives and validate_world(world, planner) accepts, attempt
// k drawing from Rng(Rng::mix(base_seed, k)) for k < attempts. nullopt when none does, with
// `last` the last problem (validation's, or what draw put there on a nullopt).
template <typename Draw>
std::optional<World> first_feasible_world(std::uint64_t base_seed, int attempts, std::string& last,
                                          Draw&& draw, const PlannerOptions& planner = {}) {
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Rng rng(Rng::mix(base_seed, static_cast<std::uint64_t>(attempt)));
    std::optional<World> w = draw(rng);
    if (!w) continue;
    const Validation v = validate_world(*w, planner);
    if (v.ok) return w;
    last = v.error;
  }
  return std::nullopt;
}

}  // namespace parallax::sim
