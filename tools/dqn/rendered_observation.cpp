#include "tools/dqn/rendered_observation.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace parallax::dqn {

std::string RenderedModels::load(const std::string& models_dir) {
  const std::string det = models_dir + "/detector_int8.pxq8";
  std::ifstream f(det, std::ios::binary);
  if (!f) return "cannot read " + det;
  detector_file.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (const perception::Status s = detector.load(detector_file); !s.ok())
    return det + ": " + s.what();
  const std::string cal = models_dir + "/camera_sim.yaml";
  std::array<char, 128> err{};
  if (perception::load_calibration(cal.c_str(), calibration, &err) != perception::StereoStatus::kOk)
    return cal + ": " + err.data();
  return {};
}

RenderedObservation::RenderedObservation(const RenderedModels& models,
                                         const config::RobotParams& robot,
                                         const control::StateConfig& state,
                                         perception::DepthMode mode, bool dynamic)
    : state_(state),
      dynamic_(dynamic),
      renderer_(sim::StereoRig::from_config(robot.camera)),
      pipeline_(std::make_unique<perception::FramePipeline>()) {
  if (const auto e = pipeline_->init(models.detector, models.calibration, mode); !e.ok())
    throw std::runtime_error(std::string("rendered observation: ") + e.message.data());
  const sim::StereoRig& rig = renderer_.rig();
  frame_.resize(rig.width_px, rig.height_px);
}

void RenderedObservation::reset(const sim::World& /*w*/, std::uint64_t seed) {
  frame_index_ = seed << 20U;  // the sensor noise differs per episode, repeatably
}

control::SectorDistances RenderedObservation::observe(const sim::World& w, const sim::Pose2d& robot,
                                                      double t_s) {
  // Static evaluation: the world as at t = 0 (walking persons stand still), as the
  // environment's collision test sees it.
  renderer_.render(w, robot, dynamic_ ? t_s : 0.0, frame_index_++, frame_);
  const auto stride = static_cast<std::size_t>(frame_.width_px);
  const perception::GreyView l{frame_.left.data(), frame_.width_px, frame_.height_px, stride};
  const perception::GreyView r{frame_.right.data(), frame_.width_px, frame_.height_px, stride};
  if (!pipeline_->rectify(l, r) || !pipeline_->detect(decode_) || !pipeline_->depth()) {
    ++failures_;
    readings_.clear();
    control::SectorDistances none;
    none.nearest_m.fill(state_.max_range_m);
    return none;
  }
  pipeline_->readings(readings_);
  return pipeline_->sectors(state_);
}

}  // namespace parallax::dqn
