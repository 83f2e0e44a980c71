// What every world source returns: a world, or a message saying what is wrong with the
// input (the field, the value, the rule), never an exception.
#pragma once

#include <optional>
#include <string>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

struct LoadResult {
  std::optional<World> world;
  std::string error;  // empty when world is set
  [[nodiscard]] bool ok() const { return world.has_value(); }
};

}  // namespace parallax::sim
