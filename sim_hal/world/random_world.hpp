// Random feasible worlds from a seed: "random:42" or "random:42,size=8x8,obstacles=12,moving=2"
// (",walkers=reactive": the walking persons avoid the robot, walkers.hpp).
//
// Start and goal sit near opposite corners (which pair is random); obstacles are mostly
// persons, placed mostly in a band around the start-to-goal line, kept apart from each
// other and from start and goal. Walking persons cross that line back and forth at
// 0.3–1.2 m/s. A candidate that validate_world() refuses is thrown away and the next is
// drawn, at most kRandomWorldAttempts times; attempt k uses its own stream derived from
// (seed, k), so the same options always give the same world.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "sim_hal/world/load_result.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

inline constexpr int kRandomWorldAttempts = 100;

struct RandomWorldOptions {
  std::uint64_t seed = 0;
  double size_x_m = 6.0;  // 2..30 m
  double size_y_m = 6.0;
  int obstacles = 8;  // in total, walking persons included; 0..60
  int moving = 0;     // how many of the obstacles are walking persons; 0..obstacles
  WalkerBehaviour walkers = WalkerBehaviour::kBlind;  // how the walking persons react
  // Whether walking paths may cross each other (blind walkers then pass through one another,
  // reactive ones avoid each other); false keeps them apart, as random worlds always were.
  bool walks_cross = false;
};

struct RandomSpec {
  std::optional<RandomWorldOptions> options;
  std::string error;
};

// Parses "random:SEED[,size=WxH][,obstacles=N][,moving=M][,walkers=blind|reactive]
// [,walks=apart|cross]" (options in any order).
RandomSpec parse_random_spec(const std::string& spec);

// The canonical spec of the options, used as the world's name (",walkers=reactive" and
// ",walks=cross" only when set, so older worlds keep the names they always had).
std::string random_spec_string(const RandomWorldOptions& o);

// A validated world, or an error if the options are out of range or no feasible world
// was found within kRandomWorldAttempts.
LoadResult make_random_world(const RandomWorldOptions& o);

}  // namespace parallax::sim
