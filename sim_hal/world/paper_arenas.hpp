// The two arenas of the paper (Nguyen et al., "Optimal obstacle avoidance strategy using
// deep reinforcement learning based on stereo camera", Table 1): a 6 m x 6 m room with 8
// obstacles and the goal (5, 5) m from the start, and a 7 m x 10 m course with 12
// obstacles and the goal (7, 10) m from the start. The paper gives no coordinates; the
// layouts here are ours, mostly persons standing between start and goal (see
// WORLD_FORMAT.md, "Paper arenas", for what was chosen and why).
#pragma once

#include <optional>
#include <string>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// 6 m x 6 m arena; start (0.5, 0.5) facing the goal (5.5, 5.5); 6 persons, 1 box, 1 pillar.
World paper6x6();

// 8 m x 11 m arena, so the 7 m x 10 m start-to-goal rectangle keeps 0.5 m from the walls;
// start (0.5, 0.5), goal (7.5, 10.5); 9 persons, 2 boxes, 1 pillar.
World paper7x10();

// "paper6x6" or "paper7x10"; empty for other names.
std::optional<World> paper_arena(const std::string& name);

}  // namespace parallax::sim
