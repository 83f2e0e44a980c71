// Shared helpers of parallax-train-detector's modes (train / export / eval / bench) and the
// tests: batching, fp32 and int8 evaluation, engine head comparison.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "tools/detector/detector_eval.hpp"
#include "tools/detector/detector_model.hpp"
#include "tools/detector/quant_model.hpp"

namespace parallax::detector {

// B x 1 x H x W uint8 tensor of samples [begin, end) in `order`.
torch::Tensor pixels_batch(const std::vector<Sample>& s, const std::vector<std::size_t>& idx,
                           int iw, int ih);
Targets targets_batch(const std::vector<Sample>& s, const std::vector<std::size_t>& idx);

// Decode options used for mAP (low threshold, firmware NMS and capacities otherwise).
perception::DecodeOptions map_decode_options();

// Float heads (B x C x H x W per level) -> detections of image b (the firmware's decode).
void decode_float_heads(const std::vector<std::array<torch::Tensor, 2>>& heads, int b,
                        const DetectorConfig& cfg, const perception::DecodeOptions& opt,
                        perception::Detections& out);

// A loaded model file and an engine on it.
struct EngineRunner {
  std::vector<std::uint8_t> file;
  perception::Model model;
  std::vector<std::uint8_t> arena;
  perception::Engine engine;
  std::string error;
  bool init(std::vector<std::uint8_t> bytes);
  bool run(const std::uint8_t* pixels, int w, int h, perception::KernelPath path);
};

// Number of head bytes that differ between the engine (after run) and run_int's outputs
// for image b of the batch (NCHW int64 -> NHWC int8).
std::size_t head_mismatches(const EngineRunner& e, const QuantModel& q,
                            const std::vector<torch::Tensor>& vals, int b);

}  // namespace parallax::detector
