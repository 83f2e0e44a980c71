// Consistency of a World's fields: the checks a loaded file and a built world share.
//
// Errors name the field the way the JSON file spells it, e.g.
// "obstacles[3].parts[1].radius_m: must be > 0, got -0.1", so a user can find the line.
// Feasibility (a path exists, start and goal are collision-free) is validate_world's job.
#pragma once

#include <string>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// Limits on the arena: beyond 50 m the 5 cm planning grid gets large for no use here.
inline constexpr double kMaxArenaSide_m = 50.0;

// Empty if consistent, else the first problem found as "field.path: what is wrong".
std::string check_world(const World& w);

}  // namespace parallax::sim
