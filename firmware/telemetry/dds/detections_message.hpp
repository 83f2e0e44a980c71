// DetectionsSample -> vision_msgs/Detection2DArray (ROS 2 Humble, vision_msgs 4.x), in
// storage sized once (kMaxPublishedDetections), so filling never allocates.
//
// Each detection carries one hypothesis: class_id is the class name ("person", "box",
// "pillar"), score the detector's; bbox is the box centre and size in left-image pixels
// (theta 0); the hypothesis pose is the stereo position of the object in base_link when
// depth was found, else zero with covariance[0] = -1 (REP 145-style "unknown"); id is empty
// (no tracking). All detections share the array's header (frame camera_left_optical_frame).
#pragma once

#include <array>

#include "firmware/telemetry/dds/telemetry_samples.hpp"
#include "vision_msgs/msg/Detection2DArray.h"

namespace parallax::telemetry::dds {

const char* detector_class_name(std::uint8_t class_id);

class DetectionsMessage {
 public:
  DetectionsMessage() = default;
  DetectionsMessage(const DetectionsMessage&) = delete;
  DetectionsMessage& operator=(const DetectionsMessage&) = delete;

  // The message points into this object: it stays valid until the next fill().
  const vision_msgs_msg_dds__Detection2DArray_& fill(const DetectionsSample& s);

 private:
  vision_msgs_msg_dds__Detection2DArray_ msg_{};
  std::array<vision_msgs_msg_dds__Detection2D_, kMaxPublishedDetections> detections_{};
  std::array<vision_msgs_msg_dds__ObjectHypothesisWithPose_, kMaxPublishedDetections> hypotheses_{};
};

}  // namespace parallax::telemetry::dds
