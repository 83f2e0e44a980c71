// One rectified stereo pair → detections with distances → the five camera sectors: the
// perception half of the firmware's perception/decision task (firmware/app/perception_task),
// as a class of its own so that every consumer runs the same code — the task, and the DQN
// tool's `rendered` observation (tools/dqn/rendered_observation.hpp), which measures the
// policy on exactly what the firmware would see.
//
// The stages are separate calls (rectify → detect → depth → sectors) so the task can time
// each one on its profiling clock. Storage (detector input, engine arena, depth buffers) is
// fixed at init(); the stage calls do not allocate and never throw. The object is large
// (the arena is inside it): allocate it once, statically or at init.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/state_builder.hpp"
#include "firmware/mapping/camera_readings.hpp"
#include "firmware/perception/detection_decoder.hpp"
#include "firmware/perception/detections.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/stereo/calibration.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"

namespace parallax::perception {

inline constexpr std::size_t kMaxDetectorInputPx = 640 * 512;
inline constexpr std::size_t kDetectorArenaBytes = 2U << 20;

class FramePipeline {
 public:
  struct InitError {
    std::array<char, 200> message{};
    [[nodiscard]] bool ok() const { return message[0] == '\0'; }
  };

  // Init only. `model` must outlive the pipeline; frames are `calibration`'s size, which
  // the detector's input must fit (same width, at least as tall: rows below are zero).
  InitError init(const Model& model, const StereoCalibration& calibration, DepthMode mode);
  // Init only, after init(): detect() splits the detector's large convolutions across
  // `parallel` (Engine::set_parallel; the same detections); the helpers' scratch is the
  // arena's tail beyond the model's plan and the packed weights. nullptr: one thread (the default).
  InitError set_parallel(ParallelFor* parallel,
                         std::uint64_t min_split_macs = Engine::kMinSplitMacs);

  // The stages, in this order for each frame; each returns false on failure (the caller
  // counts it). rectify() starts a frame: it clears the last frame's depth; detect() leaves
  // the last detections untouched when it fails.
  bool rectify(const GreyView& raw_left, const GreyView& raw_right);
  bool detect(const DecodeOptions& decode, KernelPath path = KernelPath::kOptimised);
  bool depth();  // depth_boxes() then depth_bands()
  // depth() in its two halves, for a second core: the dense bands need only the rectified
  // pair, so depth_bands() may run on another thread at the same time as detect() and
  // depth_boxes() (they share no state; StereoDepth::begin_rectified). Both must have
  // returned before sectors() or the next rectify().
  bool depth_boxes();
  bool depth_bands();
  // depth_boxes() with its matching shared by two threads (StereoDepth::begin_boxes):
  // begin_boxes() (false: no rectified pair, as depth_boxes()), then match_next_box(0) here
  // and match_next_box(1) on the other thread until both return false, then finish_boxes()
  // once both have stopped. The same results as depth_boxes().
  bool begin_boxes();
  bool match_next_box(int worker) { return depth_.match_next_box(worker); }
  void finish_boxes();
  // The camera sectors of the last depth(): nearest per sector (StateConfig's geometry).
  [[nodiscard]] control::SectorDistances sectors(const control::StateConfig& state) const;
  // The last depth()'s readings for the occupancy grid (perception::camera_readings: ok
  // boxes, and in fused mode the dense band's every column and the near band's obstacles);
  // `out` is cleared first. Same precondition as sectors().
  void readings(mapping::CameraReadings& out) const;

  [[nodiscard]] const Detections& detections() const { return detections_; }
  [[nodiscard]] const StereoFrameDepth& frame_depth() const { return frame_depth_; }
  [[nodiscard]] const GreyView& rectified_left() const { return rect_l_; }

 private:
  Engine engine_;
  DetectionDecoder decoder_;
  Rectifier rectifier_;
  StereoDepth depth_;
  GreyView rect_l_{};
  GreyView rect_r_{};
  int width_ = 0;
  int height_ = 0;
  int input_w_ = 0;
  int input_h_ = 0;
  std::size_t packed_bytes_ = 0;  // the arena's packed weights, after the model's plan
  Detections detections_{};
  StereoFrameDepth frame_depth_{};
  alignas(64) std::array<std::uint8_t, kMaxDetectorInputPx> input_{};
  alignas(64) std::array<std::uint8_t, kDetectorArenaBytes> arena_{};
};

}  // namespace parallax::perception
