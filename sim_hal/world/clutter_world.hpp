// Clutter courses from a seed: "clutter:7" or "clutter:7,density=1.5,length=12,width=5".
//
// A long, narrow course of thin posts (cylinders) and a few boxes: rows across the course
// with narrow openings, dead-end pockets behind some openings, clumps and single posts
// in between. The robot starts at the west end and the goal is at the east end, farther
// than the camera sees. Gaps between obstacles are either closed to the robot (narrower
// than its footprint's diameter by a margin) or open (at least its diameter + 0.1 m), never
// in between, so a passage is clearly one or the other. A candidate that breaks the gap
// rule or that validate_world() refuses (no path for the robot's footprint) is thrown
// away and the next one is drawn from a stream derived from (seed, attempt), at most
// kClutterAttempts times. WORLD_FORMAT.md ("Clutter courses") has the details.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/load_result.hpp"

namespace parallax::sim {

inline constexpr int kClutterAttempts = 50;

struct ClutterOptions {
  std::uint64_t seed = 0;
  double density = 1.0;    // clutter multiplier: row pitch, clumps and posts scale with it
  double length_m = 10.0;  // along x, start to goal; 4..30 m
  double width_m = 4.5;    // along y; 3..10 m
};

struct ClutterSpec {
  std::optional<ClutterOptions> options;
  std::string error;
};

// Parses "clutter:SEED[,density=D][,length=L][,width=W]" (options in any order, each at
// most once; an unknown key or an out-of-range value is refused with the key named).
ClutterSpec parse_clutter_spec(const std::string& spec);

// The canonical spec of the options, used as the world's name.
std::string clutter_spec_string(const ClutterOptions& o);

// The gap rule for a robot of footprint radius r: a gap between two obstacles (or an
// obstacle and a wall) is closed when it is at most closed_max_m, open when it is at least
// open_min_m; nothing is generated in between.
struct GapRule {
  double closed_max_m = 0.0;  // 2 r - 0.15 m
  double open_min_m = 0.0;    // 2 r + 0.10 m
  double open_max_m = 0.0;    // 2 r + 0.60 m: widest opening drawn in a row
};
GapRule clutter_gap_rule(const RobotDisc& robot = {});

// Surface gap between two one-part obstacles (all this generator makes), < 0 if they
// overlap; and between an obstacle and the nearest wall of w.
double obstacle_gap_m(const Obstacle& a, const Obstacle& b);
double wall_gap_m(const World& w, const Obstacle& o);

// The first pair of obstacles (or obstacle and wall) whose surface gap lies strictly
// between rule.closed_max_m and rule.open_min_m and is a passage of its own, as a message;
// empty when none does. A gap is no passage of its own when a third obstacle reaches into
// the circle whose diameter joins the two nearest points (a post between two others in a
// fence): the robot then meets the gaps on either side of it, which are checked themselves.
std::string first_gap_violation(const World& w, const GapRule& rule);

// A course validated for `robot` (its gap rule and the planner use the robot's
// footprint), or an error if the options are out of range or no candidate passed within
// kClutterAttempts.
LoadResult make_clutter_world(const ClutterOptions& o, const RobotDisc& robot = {});

}  // namespace parallax::sim
