// The `rendered` observation source: what the firmware itself would see. Per step the
// simulator's stereo renderer (sim_hal/render) draws the pair from the robot's pose, and the
// firmware's own perception::FramePipeline runs it — rectification, int8 detector with
// decode and NMS, stereo depth (fused mode by default), camera sectors — so the DQN tool can
// train or evaluate a policy on the real pipeline and measure its gap to the analytic one.
//
// Cost per step: a render (~1.4 ms) plus the firmware's perception (~9 ms) on one core of the
// 2-core VM, about 100× the analytic source: right for evaluation, slow for training.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "firmware/perception/frame_pipeline.hpp"
#include "firmware/perception/model.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "tools/dqn/observation.hpp"

namespace parallax::dqn {

// The files the firmware loads: the int8 detector and the stereo calibration.
struct RenderedModels {
  std::vector<std::uint8_t> detector_file;  // Model keeps pointers into these bytes
  perception::Model detector;
  perception::StereoCalibration calibration{};
  // Loads models_dir/detector_int8.pxq8 and models_dir/camera_sim.yaml; "" or a message.
  std::string load(const std::string& models_dir);
};

class RenderedObservation final : public ObservationSource {
 public:
  // `models` must outlive the source (shared by several sources); the frames are rendered
  // through `robot`'s camera. Throws std::runtime_error with the pipeline's message when it
  // cannot be set up (tool only).
  RenderedObservation(const RenderedModels& models, const config::RobotParams& robot,
                      const control::StateConfig& state, perception::DepthMode mode, bool dynamic);
  void reset(const sim::World& w, std::uint64_t seed) override;
  control::SectorDistances observe(const sim::World& w, const sim::Pose2d& robot,
                                   double t_s) override;
  // The firmware's own readings of the frame (FramePipeline::readings()); empty after a
  // stage failure.
  [[nodiscard]] const mapping::CameraReadings& readings() const override { return readings_; }

  [[nodiscard]] const perception::FramePipeline& pipeline() const { return *pipeline_; }
  [[nodiscard]] std::uint64_t failures() const { return failures_; }  // stage errors

 private:
  control::StateConfig state_;
  bool dynamic_;
  sim::StereoRenderer renderer_;
  sim::RenderTarget frame_;
  std::unique_ptr<perception::FramePipeline> pipeline_;  // large: arena inside
  perception::DecodeOptions decode_{};
  std::uint64_t frame_index_ = 0;
  std::uint64_t failures_ = 0;
  mapping::CameraReadings readings_{};
};

}  // namespace parallax::dqn
