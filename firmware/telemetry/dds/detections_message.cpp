#include "firmware/telemetry/dds/detections_message.hpp"

#include <algorithm>

#include "firmware/perception/detections.hpp"
#include "firmware/telemetry/dds/ros_conventions.hpp"
#include "firmware/telemetry/dds/ros_messages.hpp"

namespace parallax::telemetry::dds {

const char* detector_class_name(std::uint8_t class_id) {
  return perception::detector_class_name(class_id);
}

const vision_msgs_msg_dds__Detection2DArray_& DetectionsMessage::fill(const DetectionsSample& s) {
  const std::size_t n = std::min(s.count, kMaxPublishedDetections);
  msg_ = vision_msgs_msg_dds__Detection2DArray_{};
  msg_.header.stamp = ros_stamp(s.stamp_ns);
  msg_.header.frame_id = wire_string(kCameraFrame);
  for (std::size_t i = 0; i < n; ++i) {
    const DetectionSample& d = s.items[i];
    vision_msgs_msg_dds__ObjectHypothesisWithPose_& h = hypotheses_[i];
    h = vision_msgs_msg_dds__ObjectHypothesisWithPose_{};
    h.hypothesis.class_id = wire_string(detector_class_name(d.class_id));
    h.hypothesis.score = static_cast<double>(d.score);
    h.pose.pose.orientation.w = 1.0;
    if (d.has_position) {
      h.pose.pose.position.x = d.x_m;
      h.pose.pose.position.y = d.y_m;
      h.pose.pose.position.z = d.z_m;
    } else {
      h.pose.covariance[0] = -1.0;
    }
    vision_msgs_msg_dds__Detection2D_& det = detections_[i];
    det = vision_msgs_msg_dds__Detection2D_{};
    det.header = msg_.header;
    det.results._maximum = 1;
    det.results._length = 1;
    det.results._buffer = &h;
    det.results._release = false;
    det.bbox.center.position.x = 0.5 * static_cast<double>(d.x0_px + d.x1_px);
    det.bbox.center.position.y = 0.5 * static_cast<double>(d.y0_px + d.y1_px);
    det.bbox.size_x = static_cast<double>(d.x1_px - d.x0_px);
    det.bbox.size_y = static_cast<double>(d.y1_px - d.y0_px);
    det.id = wire_string("");
  }
  msg_.detections._maximum = static_cast<std::uint32_t>(n);
  msg_.detections._length = static_cast<std::uint32_t>(n);
  msg_.detections._buffer = n > 0 ? detections_.data() : nullptr;
  msg_.detections._release = false;
  return msg_;
}

}  // namespace parallax::telemetry::dds
