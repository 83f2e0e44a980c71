#include "firmware/perception/frame_pipeline.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <span>

#include "firmware/perception/stereo/camera_readings.hpp"

namespace parallax::perception {
namespace {

template <class... Args>
FramePipeline::InitError init_error(const char* format, Args... args) {
  FramePipeline::InitError e;
  std::snprintf(e.message.data(), e.message.size(), format, args...);
  if (e.message[0] == '\0') e.message[0] = '?';
  return e;
}

}  // namespace

FramePipeline::InitError FramePipeline::init(const Model& model,
                                             const StereoCalibration& calibration, DepthMode mode) {
  if (!model.loaded()) return init_error("detector model not loaded");
  width_ = calibration.width_px;
  height_ = calibration.height_px;
  const Shape in = model.tensor(model.input_tensor()).shape;
  input_w_ = in.width;
  input_h_ = in.height;
  if (in.channels != 1 || input_w_ != width_ || input_h_ < height_ ||
      in.elements() > input_.size()) {
    return init_error("detector input %dx%dx%d does not fit %dx%d grey frames", in.height, in.width,
                      in.channels, width_, height_);
  }
  if (const Status s = engine_.init(model, arena_); !s.ok()) {
    return init_error("detector engine: %s", s.what());
  }
  // The convolutions' repacked weights once, here, in the arena's tail after the model's
  // plan (the detector workers' scratch follows them).
  const std::size_t plan_bytes = model.arena_bytes_required();
  packed_bytes_ = Engine::packed_weights_bytes(model);
  if (plan_bytes + packed_bytes_ > arena_.size()) {
    return init_error("detector arena: %zu bytes, the plan and the packed weights need %zu",
                      arena_.size(), plan_bytes + packed_bytes_);
  }
  if (const Status s =
          engine_.set_packed_weights(std::span(arena_).subspan(plan_bytes, packed_bytes_));
      !s.ok()) {
    return init_error("detector packed weights: %s", s.what());
  }
  if (const Status s = decoder_.configure(engine_); !s.ok()) {
    return init_error("detector decoder: %s", s.what());
  }
  if (rectifier_.init(calibration) != StereoStatus::kOk) {
    return init_error("rectification maps could not be built from the calibration");
  }
  StereoDepthConfig dc;
  dc.mode = mode;
  // Already rectified once, before the detector: depth runs on that pair
  // (begin_rectified), so StereoDepth's own rectifier (the identity here) is never used.
  if (depth_.init(calibration.rectified(), dc) != StereoStatus::kOk) {
    return init_error("stereo depth could not be initialised from the calibration");
  }
  return {};
}

FramePipeline::InitError FramePipeline::set_parallel(ParallelFor* parallel,
                                                     std::uint64_t min_split_macs) {
  if (!engine_.ready()) return init_error("detector workers before the pipeline's init");
  const std::size_t used = engine_.model().arena_bytes_required() + packed_bytes_;
  const std::span<std::uint8_t> tail = std::span(arena_).subspan(std::min(used, arena_.size()));
  if (const Status s = engine_.set_parallel(parallel, tail, min_split_macs); !s.ok()) {
    return init_error("detector workers: %s", s.what());
  }
  return {};
}

bool FramePipeline::rectify(const GreyView& raw_left, const GreyView& raw_right) {
  if (rectifier_.rectify(raw_left, raw_right, rect_l_, rect_r_) != StereoStatus::kOk) {
    rect_l_ = GreyView{};
    rect_r_ = GreyView{};
    depth_.begin_rectified(rect_l_, rect_r_, frame_depth_);  // no depth for this frame
    return false;
  }
  return depth_.begin_rectified(rect_l_, rect_r_, frame_depth_) == StereoStatus::kOk;
}

bool FramePipeline::detect(const DecodeOptions& decode, KernelPath path) {
  if (rect_l_.data == nullptr) return false;
  // Detector input: the frame in the top rows, the rows below it zero (the model's input
  // is taller than the camera frame; the training data were padded the same way).
  for (int y = 0; y < height_; ++y) {
    std::memcpy(input_.data() + static_cast<std::size_t>(y) * input_w_, rect_l_.row(y),
                static_cast<std::size_t>(width_));
  }
  const std::size_t input_px = static_cast<std::size_t>(input_w_) * input_h_;
  std::fill(
      input_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(height_) * input_w_),
      input_.begin() + static_cast<std::ptrdiff_t>(input_px), std::uint8_t{0});
  if (!engine_
           .set_input(std::span<const std::uint8_t>(input_.data(), input_px), input_w_, input_h_,
                      static_cast<std::size_t>(input_w_))
           .ok() ||
      !engine_.invoke(path)) {
    return false;
  }
  decoder_.decode(engine_, decode, detections_);
  return true;
}

bool FramePipeline::depth() {
  return depth_boxes() && depth_bands();
}

bool FramePipeline::depth_boxes() {
  if (frame_depth_.status != StereoStatus::kOk) return false;
  depth_.measure_boxes(detections_, frame_depth_);
  return true;
}

bool FramePipeline::begin_boxes() {
  if (frame_depth_.status != StereoStatus::kOk) return false;
  (void)depth_.begin_boxes(detections_, frame_depth_);
  return true;
}

void FramePipeline::finish_boxes() {
  depth_.finish_boxes(frame_depth_);
}

bool FramePipeline::depth_bands() {
  if (frame_depth_.status != StereoStatus::kOk) return false;
  depth_.measure_bands(frame_depth_);
  return true;
}

control::SectorDistances FramePipeline::sectors(const control::StateConfig& state) const {
  control::StateConfig s = state;
  s.image_width_px = width_;
  control::SectorAccumulator acc(s);
  accumulate_sectors(frame_depth_, detections_, acc);
  return acc.distances();
}

void FramePipeline::readings(mapping::CameraReadings& out) const {
  camera_readings(frame_depth_, detections_, out);
}

}  // namespace parallax::perception
