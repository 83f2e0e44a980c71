// World files: JSON load and save (format in WORLD_FORMAT.md).
//
// Loading checks syntax, field names and types, then the world's consistency
// (world_check.hpp); every problem comes back as LoadResult::error naming the field,
// e.g. "obstacles[3].parts[1].radius_m: must be > 0, got -0.1" or "goal_m: missing".
// Loading does not plan a path; make_world() validates feasibility as well.
#pragma once

#include <string>

#include "sim_hal/world/load_result.hpp"

namespace parallax::sim {

inline constexpr const char* kWorldFormat = "parallax-world/1";

LoadResult world_from_json(const std::string& text);
LoadResult load_world_file(const std::string& path);

// Readable JSON: one field a line, short number arrays on one line. Doubles are written
// with enough digits to read back bit-exactly.
std::string world_to_json(const World& w);

// Writes world_to_json(w) to `path`; returns an error message, empty on success.
std::string save_world_file(const World& w, const std::string& path);

}  // namespace parallax::sim
