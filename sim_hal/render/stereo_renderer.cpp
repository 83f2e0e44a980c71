#include "sim_hal/render/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace parallax::sim {

namespace {

const StereoRig& checked(const StereoRig& rig) {
  const auto max_line = static_cast<int>(SensorNoise::kMaxLine);
  if (rig.width_px < 1 || rig.height_px < 1 || rig.width_px > max_line ||
      rig.height_px > max_line) {
    throw std::invalid_argument("StereoRenderer: image size out of range");
  }
  if (!(rig.fx_px > 0.0) || !(rig.fy_px > 0.0) || !(rig.mount_height_m > 0.0) ||
      !(std::abs(rig.mount_pitch_rad) < 1.5)) {
    throw std::invalid_argument("StereoRenderer: focal length, mount height or pitch invalid");
  }
  return rig;
}

}  // namespace

StereoRenderer::StereoRenderer(const StereoRig& rig, const RenderOptions& options)
    : rig_(checked(rig)), options_(options), noise_(options.noise_sigma_grey) {}

void StereoRenderer::cast(Eye eye, const Pose2d& robot, EyeTarget target) {
  CastInputs in;
  in.rig = &rig_;
  in.scene = &scene_;
  in.bank = &bank_;
  in.eye = eye_pose(rig_, robot, eye);
  in.noise = noise_.enabled() ? &noise_ : nullptr;
  const bool columns = rig_.mount_pitch_rad == 0.0 && options_.path != RenderPath::kPixels;
  if (columns) {
    cast_columns(in, scratch_, target);
  } else {
    cast_pixels(in, scratch_, target);
  }
}

void StereoRenderer::render(const World& w, const Pose2d& robot, double t_s,
                            std::uint64_t frame_index, RenderTarget& out) {
  if (out.width_px != rig_.width_px || out.height_px != rig_.height_px) {
    out.resize(rig_.width_px, rig_.height_px, std::max<std::size_t>(64, w.obstacles.size()));
  }
  bank_.generate(w.seed);
  scene_.prepare(w, t_s);
  stats_.assign(scene_.slots.size(), SlotStats{});

  if (noise_.enabled()) noise_.start(w.seed, frame_index, Eye::kLeft);
  cast(Eye::kLeft, robot,
       {out.left.data(), out.depth_m.data(), out.instance.data(), stats_.data()});
  if (noise_.enabled()) noise_.start(w.seed, frame_index, Eye::kRight);
  cast(Eye::kRight, robot, {out.right.data(), nullptr, nullptr, nullptr});

  out.obstacles.clear();
  for (std::size_t i = 0; i < stats_.size(); ++i) {
    const SlotStats& st = stats_[i];
    if (st.visible_px == 0) continue;
    ObstacleTruth t;
    t.id = scene_.slots[i].id;
    t.kind = scene_.slots[i].kind;
    t.box = {st.x_min, st.y_min, st.x_max, st.y_max};
    t.visible_px = st.visible_px;
    t.unoccluded_px = st.unoccluded_px;
    t.visible_fraction =
        st.unoccluded_px > 0 ? static_cast<double>(st.visible_px) / st.unoccluded_px : 0.0;
    t.nearest_depth_m = st.nearest_depth_m;
    t.touches_border = st.x_min == 0 || st.y_min == 0 || st.x_max == rig_.width_px - 1 ||
                       st.y_max == rig_.height_px - 1;
    out.obstacles.push_back(t);
  }
}

}  // namespace parallax::sim
