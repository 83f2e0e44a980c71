// Detector output after decode + NMS: a fixed-capacity list, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace parallax::perception {

inline constexpr std::size_t kMaxDetections = 32;

// Class order of the Parallax detector's class tensor (channel index = class id); the
// exporter must emit the classes in this order.
enum class DetectorClass : std::uint8_t { kPerson = 0, kBox = 1, kPillar = 2 };
inline constexpr int kDetectorClassCount = 3;

// The class's name ("person", "box", "pillar"), or "unknown" for an id out of range; the one
// place telemetry, DDS and the tools take it from.
constexpr const char* detector_class_name(int class_id) {
  switch (class_id) {
    case static_cast<int>(DetectorClass::kPerson):
      return "person";
    case static_cast<int>(DetectorClass::kBox):
      return "box";
    case static_cast<int>(DetectorClass::kPillar):
      return "pillar";
    default:
      return "unknown";
  }
}

struct Detection {
  // Box corners in input-image pixels, x0 <= x1, y0 <= y1, clipped to the image.
  float x0 = 0.0F;
  float y0 = 0.0F;
  float x1 = 0.0F;
  float y1 = 0.0F;
  float score = 0.0F;  // sigmoid of the class logit, (0, 1)
  std::uint8_t class_id = 0;
};

struct Detections {
  std::array<Detection, kMaxDetections> items{};
  std::size_t count = 0;               // items[0, count), by decreasing score
  std::size_t candidates = 0;          // cells above the score threshold
  std::size_t candidates_dropped = 0;  // above threshold but beyond the candidate capacity
};

struct DecodeOptions {
  float score_threshold = 0.25F;  // keep cells whose best class score is > this
  float iou_threshold = 0.45F;    // suppress a same-class box whose IoU with a kept one is > this
  std::size_t max_detections = kMaxDetections;
};

}  // namespace parallax::perception
