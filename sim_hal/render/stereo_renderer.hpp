// Renders the simulated stereo camera: a rectified 8-bit grey pair of the room and its
// obstacles, plus ground truth for the left view (depth, instance ids, per-obstacle boxes,
// classes and visible fractions; conventions in render_target.hpp).
//
// What is drawn: a tiled, speckled floor; plaster walls with a skirting board on the arena
// border, wall_height_m high; above them a plain "sky" (depth +inf); each obstacle part as
// a vertical cylinder or box with its colour's luma, its Texture pattern, Lambert shading
// from a seeded light direction and World::light_level; then seeded Gaussian read noise.
//
// Speed: at pitch 0 (the default mount) a column caster renders a 320×240 pair with ground
// truth in about 1.35 ms on one core (render_bench.cpp: 6×6 m room, 8 obstacles, 60
// parts). Pitched cameras use a per-pixel ray caster, exact as well, about 15 ms.
// RenderPath can force either (tests compare them). After the first frame nothing
// allocates, as long as the world does not grow more parts or obstacles. README.md has
// the whole picture.
//
// The camera must be inside the room; parts must not pierce the walls.
#pragma once

#include <cstdint>
#include <vector>

#include "sim_hal/render/caster.hpp"
#include "sim_hal/render/prepared_scene.hpp"
#include "sim_hal/render/render_target.hpp"
#include "sim_hal/render/sensor_noise.hpp"
#include "sim_hal/render/stereo_rig.hpp"
#include "sim_hal/render/texture_bank.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

enum class RenderPath : std::uint8_t {
  kAuto,     // columns at pitch 0, pixels otherwise
  kColumns,  // pitch 0 only: a pitched rig always uses kPixels
  kPixels,
};

struct RenderOptions {
  double noise_sigma_grey = 2.0;  // Gaussian read noise σ in grey levels; 0 disables it
  RenderPath path = RenderPath::kAuto;
};

class StereoRenderer {
 public:
  // Throws std::invalid_argument for an unusable rig (size, focal length, height, pitch).
  explicit StereoRenderer(const StereoRig& rig = StereoRig::from_config(config::StereoCamera{}),
                          const RenderOptions& options = {});

  [[nodiscard]] const StereoRig& rig() const { return rig_; }
  [[nodiscard]] const RenderOptions& options() const { return options_; }

  // Renders the view from `robot` of world `w` at time t_s. The noise depends on
  // (w.seed, frame_index). `out` is resized if it does not match the rig.
  void render(const World& w, const Pose2d& robot, double t_s, std::uint64_t frame_index,
              RenderTarget& out);

 private:
  void cast(Eye eye, const Pose2d& robot, EyeTarget target);

  StereoRig rig_;
  RenderOptions options_;
  TextureBank bank_;
  SensorNoise noise_;
  PreparedScene scene_;
  CasterScratch scratch_;
  std::vector<SlotStats> stats_;
};

}  // namespace parallax::sim
