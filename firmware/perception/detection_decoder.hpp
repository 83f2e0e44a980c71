// Decodes the raw int8 head outputs into boxes: per cell the best class (sigmoid of the
// dequantised logit), then for cells above the score threshold the DFL box — per side a
// softmax over reg_max bins, the expected bin index times the stride is the distance from
// the cell centre — then per-class greedy NMS down to at most kMaxDetections.
//
// Float is used here (after the int8 graph) but deterministically: logits are int8, so
// exp() and sigmoid() are tabulated per head tensor at configure() with a portable exp
// built from IEEE basic operations (compiled without FP contraction), and all sums run in
// a fixed order. The same bytes in give the same detections on x86-64 and aarch64.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/perception/capacities.hpp"
#include "firmware/perception/detections.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/status.hpp"

namespace parallax::perception {

// Cells above the threshold kept for NMS; beyond it the lowest scores are dropped
// (and counted in Detections::candidates_dropped).
inline constexpr std::size_t kMaxCandidates = 512;

class DetectionDecoder {
 public:
  // Tabulates exp/sigmoid for these head tensors' scales; levels.size() <= kMaxHeadLevels.
  Status configure(std::span<const HeadLevel> levels, int reg_max, int input_width,
                   int input_height);
  Status configure(const Engine& engine);

  // Overwrites `out`. The levels must have the scales given to configure().
  void decode(std::span<const HeadLevel> levels, const DecodeOptions& options, Detections& out);
  void decode(const Engine& engine, const DecodeOptions& options, Detections& out);

 private:
  struct Tables {
    std::array<float, 256> exp_neg{};  // exp(-box_scale * d), d = max logit - logit
    std::array<float, 256> sigmoid{};  // sigmoid(cls_scale * (q - z)), index q + 128
  };
  struct Candidate {
    float score;
    std::uint32_t anchor;  // global cell index: unique, the deterministic tie-break
    std::uint8_t class_id;
    std::array<float, 4> box;
  };

  void collect(std::size_t level, const HeadLevel& h, float threshold, std::uint32_t anchor_base,
               Detections& out);
  [[nodiscard]] std::array<float, 4> decode_box(std::size_t level, const HeadLevel& h, int y,
                                                int x) const;

  bool configured_ = false;
  std::size_t level_count_ = 0;
  int reg_max_ = 0;
  float input_width_ = 0.0F;
  float input_height_ = 0.0F;
  std::array<Tables, kMaxHeadLevels> tables_{};
  std::array<Candidate, kMaxCandidates> candidates_{};
  std::size_t candidate_count_ = 0;
};

}  // namespace parallax::perception
