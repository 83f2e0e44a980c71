// One entry point for every world source; the result is always validated.
#pragma once

#include <string>

#include "sim_hal/world/load_result.hpp"

namespace parallax::sim {

// spec is one of:
//   "paper6x6", "paper7x10"                    the paper's arenas (paper_arenas.hpp)
//   "random:SEED[,size=WxH][,obstacles=N][,moving=M]"   random_world.hpp
//   a path to a .json world file               world_json.hpp, WORLD_FORMAT.md
// The world is then checked by validate_world(); an infeasible world is an error.
LoadResult make_world(const std::string& spec);

}  // namespace parallax::sim
