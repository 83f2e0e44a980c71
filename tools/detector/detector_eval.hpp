// Torch-free parts of the detector tools: the YOLO-layout dataset reader, camera-style
// augmentation, the float decode that mirrors the firmware's DetectionDecoder (for the fp32
// model), mAP@0.5 and PNG plots.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "firmware/perception/detections.hpp"

namespace parallax::detector {

struct GtBox {
  int cls = 0;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // input pixels
};

struct Sample {
  std::vector<std::uint8_t> pixels;  // input_width x input_height, camera rows then zero rows
  std::vector<GtBox> boxes;
};

// Reads DIR/images/<split>/*.png (sorted by name) and the matching labels; the camera image
// (any height <= input_height, width == input_width) is placed at the top and the remaining
// rows are 0. Boxes are de-normalised with the camera image size. Empty on error (message).
std::vector<Sample> load_split(const std::string& dir, const std::string& split, int input_width,
                               int input_height, std::string& error, int limit = -1);

// Augmentation suited to a fixed, level grey camera: horizontal flip, gain/offset
// (exposure), gamma, sensor noise; only the camera rows are touched (padding stays 0).
// No vertical flip or rotation (the horizon and the floor are always in the same place).
void augment(Sample& s, int input_width, int camera_rows, std::mt19937_64& rng);

// Decode of float head outputs with the firmware's rules (MODEL_FORMAT.md §9): per level
// box logits (H*W x 4*reg_max, row-major cells, channels fastest) and class logits.
struct FloatLevel {
  const float* box = nullptr;
  const float* cls = nullptr;
  int height = 0, width = 0, stride = 0;
};
void decode_float(const std::vector<FloatLevel>& levels, int reg_max, int classes, int input_width,
                  int input_height, const perception::DecodeOptions& opt,
                  perception::Detections& out);

// mAP@0.5 accumulator: per-class AP with all-point interpolation (the precision envelope
// integrated over every recall step, VOC2010+/Ultralytics style).
class MapAccumulator {
 public:
  explicit MapAccumulator(int classes) : classes_(classes), gt_count_(classes, 0), dets_(classes) {}
  void add_image(const perception::Detections& d, const std::vector<GtBox>& gt, float iou = 0.5F);
  [[nodiscard]] std::vector<double> per_class_ap() const;
  [[nodiscard]] double map() const;
  // Precision and recall of class c counting only detections with score > score_threshold
  // (an operating point). Detections are matched greedily by decreasing score, so the
  // matches of those above the threshold are the same as if only they had been decoded.
  struct PrecisionRecall {
    int tp = 0, fp = 0, gt = 0;
    [[nodiscard]] double precision() const { return tp + fp > 0 ? double(tp) / (tp + fp) : 1.0; }
    [[nodiscard]] double recall() const { return gt > 0 ? double(tp) / gt : 1.0; }
  };
  [[nodiscard]] PrecisionRecall at_threshold(int c, float score_threshold) const;

 private:
  struct Det {
    float score;
    bool tp;
  };
  int classes_;
  std::vector<int> gt_count_;
  std::vector<std::vector<Det>> dets_;
};

// Line plot PNG (OpenCV): several series over x = 1..n, with a legend.
struct Series {
  std::string name;
  std::vector<double> y;
  std::array<int, 3> bgr{0, 0, 0};
};
bool plot_png(const std::string& path, const std::string& title, const std::vector<Series>& series);

}  // namespace parallax::detector
