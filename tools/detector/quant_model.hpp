// Post-training static int8 quantisation of a trained Detector, and its bit-exact integer
// reference in libtorch (MODEL_FORMAT.md §7-8):
//   fold BN -> calibrate per-tensor activation ranges (min/max, 0 included) on images ->
//   per-output-channel symmetric int8 weights, int32 bias, (M, t) fixed-point requant,
//   SiLU through a 256-entry table -> export with the firmware's ModelWriter.
// run_int() computes exactly the integers the firmware engine computes: float64 conv on
// integer-valued tensors (exact), int64 multiply, rounding shift, saturation, table.
#pragma once

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/perception/model_writer.hpp"
#include "tools/detector/detector_model.hpp"

namespace parallax::detector {

struct FoldedConv {
  torch::Tensor weight;  // Co x Ci x k x k, float64, BN folded
  torch::Tensor bias;    // Co, float64
  int kernel = 1, stride = 1, pad = 0;
  bool act = true;
};

// Float model with BN folded (float64 parameters; run in float32 or float64).
struct FoldedModel {
  DetectorConfig cfg;
  std::vector<Node> nodes;
  std::vector<HeadOutput> head;
  std::vector<FoldedConv> convs;  // indexed like Detector::convs
};
FoldedModel fold(Detector& model);

// Runs the folded float graph. `x` is B x 1 x H x W in [0, 1] (pixel / 255). Fills every
// node's output and, for SiLU convs, the pre-activation (pre[n], undefined otherwise).
void run_folded(const FoldedModel& m, const torch::Tensor& x, std::vector<torch::Tensor>& vals,
                std::vector<torch::Tensor>* pre, torch::ScalarType dtype = torch::kFloat32);
std::vector<std::array<torch::Tensor, 2>> folded_heads(const FoldedModel& m,
                                                       const std::vector<torch::Tensor>& vals);

struct QConv {
  std::vector<std::int8_t> weights;  // oc, ky, kx, ic (file layout)
  std::vector<std::int32_t> bias;
  std::vector<perception::FixedMultiplier> requant;
  std::int32_t zr = 0;
  std::vector<std::int8_t> table;  // 256 or empty
  // torch copies for run_int
  torch::Tensor w;                     // Co x Ci x k x k float64 integer-valued
  torch::Tensor b, mult, half, shift;  // int64 1 x Co x 1 x 1
  torch::Tensor table_t;               // int64 256
};

struct QNode {
  perception::QuantParams q;                           // output quantisation
  QConv conv;                                          // kConv
  std::vector<perception::FixedMultiplier> concat_rq;  // kConcat
  std::int32_t add_ma = 0, add_mb = 0;                 // kAdd
  int add_shift = 1;
};

struct QuantModel {
  FoldedModel f;
  std::vector<QNode> q;
};

// Activation ranges observed by run_folded on calibration batches (min/max, float64).
struct Calibration {
  std::vector<double> lo, hi, pre_lo, pre_hi;
  void observe(const std::vector<torch::Tensor>& vals, const std::vector<torch::Tensor>& pre);
};

QuantModel quantise(const FoldedModel& f, const Calibration& cal);

// Integer reference: `pixels` B x 1 x H x W uint8 (or any integer dtype, 0..255). Returns
// every node's int8 values as int64 NCHW tensors.
std::vector<torch::Tensor> run_int(const QuantModel& m, const torch::Tensor& pixels);

// The model file (MODEL_FORMAT.md v1) via perception::ModelWriter.
std::vector<std::uint8_t> export_model(const QuantModel& m);

}  // namespace parallax::detector
