// Crowd worlds in the manner of CrowdNav's circle crossing: "crowd:7" or
// "crowd:7,n=10,walkers=reactive".
//
// An empty square room; N walkers start on a circle about its centre and walk to the
// opposite side of it (and back), so they all cross the middle, at 0.3–1.4 m/s. The robot
// starts outside the circle and its goal is outside on the other side, so the start–goal
// line goes through the middle of the crowd. Deterministic per seed (rng.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "sim_hal/world/load_result.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

inline constexpr int kCrowdWorldAttempts = 100;

struct CrowdWorldOptions {
  std::uint64_t seed = 0;
  int walkers_n = 5;      // 1..20
  double radius_m = 3.0;  // the walkers' circle, 2..6 m
  WalkerBehaviour walkers = WalkerBehaviour::kBlind;
};

struct CrowdSpec {
  std::optional<CrowdWorldOptions> options;
  std::string error;
};

// Parses "crowd:SEED[,n=N][,radius=R][,walkers=blind|reactive]" (options in any order,
// each at most once).
CrowdSpec parse_crowd_spec(const std::string& spec);

// The canonical spec, used as the world's name (",walkers=reactive" only when reactive).
std::string crowd_spec_string(const CrowdWorldOptions& o);

// A validated world, or an error when the options are out of range or no candidate passed
// validate_world() within kCrowdWorldAttempts.
LoadResult make_crowd_world(const CrowdWorldOptions& o);

// Geometry of the crowd worlds, for tests and WORLD_FORMAT.md: the room is a square of
// side 2 R + 3 m; the robot's start and goal are R + 0.9 m from the centre, opposite each
// other; each walk's ends are on the circle, displaced by up to ±kCrowdJitter_m per axis.
inline constexpr double kCrowdEndOffset_m = 0.9;
inline constexpr double kCrowdMargin_m = 1.5;
inline constexpr double kCrowdJitter_m = 0.25;
inline constexpr double kCrowdMinSpeed_m_s = 0.3;
inline constexpr double kCrowdMaxSpeed_m_s = 1.4;

}  // namespace parallax::sim
