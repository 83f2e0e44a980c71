// Writes a rendered frame as PNGs for people to look at: left and right images, the left
// depth colourised, the left instance ids colourised, and the left image (scaled ×2 so the
// labels are legible) with every ground-truth box, its class, id and visible fraction.
#pragma once

#include <filesystem>
#include <string>

#include "sim_hal/render/render_target.hpp"

namespace parallax::sim {

struct DumpOptions {
  double max_depth_m = 8.0;  // depth colour scale: red near … blue at this range
};

// Writes <dir>/<stem>_{left,right,depth,instance,boxes}.png, creating `dir` if needed.
// Returns false if any file could not be written.
bool dump_frame(const RenderTarget& frame, const std::filesystem::path& dir,
                const std::string& stem = "frame", const DumpOptions& options = {});

}  // namespace parallax::sim
