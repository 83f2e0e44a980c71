// YOLOv8-family detector for Parallax, scaled down (see tools/detector/README.md): the
// network is described once as a node graph whose ops are exactly the int8 engine's ops
// (conv2d, max_pool, upsample_nearest, concat, split, add), so training (float, BN), the
// folded float model, the calibrated int8 model in torch and the exported file all walk
// the same list and cannot drift apart.
#pragma once

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace parallax::detector {

inline constexpr int kRegMax = 16;
inline constexpr int kClasses = 3;
inline constexpr std::array<int, 3> kStrides{8, 16, 32};

struct DetectorConfig {
  int input_width = 320;
  int input_height = 256;                         // 240 camera rows + 16 zero rows at the bottom
  std::array<int, 5> widths{16, 32, 48, 64, 96};  // channels at strides 2, 4, 8, 16, 32
  int depth = 1;                                  // bottlenecks per C2f
  int head_box = 32;                              // box branch width (YOLOv8: max(16, w/4, 64))
  int head_cls = 32;                              // class branch width
};

enum class NodeOp : std::uint8_t { kInput, kConv, kMaxPool, kUpsample, kConcat, kSplit, kAdd };

struct Node {
  NodeOp op = NodeOp::kInput;
  std::vector<int> inputs;
  int conv = -1;       // kConv: index into Detector::convs
  int split_part = 0;  // kSplit: which half (the two halves are consecutive nodes)
  int channels = 0;
  int height = 0;
  int width = 0;
};

struct HeadOutput {
  int box_node = 0;
  int cls_node = 0;
  int stride = 8;
};

// Conv2d (+ BatchNorm + SiLU for the Conv blocks; the head's last 1x1 convs have a bias
// and no activation).
struct ConvUnitImpl : torch::nn::Module {
  ConvUnitImpl(int cin, int cout, int k, int s, bool bn_act);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
  int kernel = 1;
  int stride = 1;
  bool bn_act = true;
};
TORCH_MODULE(ConvUnit);

struct DetectorImpl : torch::nn::Module {
  explicit DetectorImpl(const DetectorConfig& cfg);
  // Float forward (training / fp32 evaluation). Returns per level {box, cls}: box is
  // B x 4*reg_max x H x W, cls B x classes x H x W.
  std::vector<std::array<torch::Tensor, 2>> forward(const torch::Tensor& x);

  DetectorConfig cfg;
  std::vector<Node> nodes;
  std::vector<ConvUnit> convs;
  std::vector<HeadOutput> head;
};
TORCH_MODULE(Detector);

// Copies parameters and buffers (for EMA / checkpoints).
void copy_state(Detector& dst, const Detector& src);
// ema = d * ema + (1 - d) * model for floating tensors.
void ema_update(Detector& ema, const Detector& model, double decay);

// ---- Loss: YOLOv8's TaskAlignedAssigner + CIoU / DFL / BCE ------------------------------

struct LossConfig {
  int topk = 10;
  double alpha = 0.5;
  double beta = 6.0;
  double box_gain = 7.5;
  double dfl_gain = 1.5;
  double cls_gain = 0.5;
};

struct Targets {
  torch::Tensor boxes;   // B x M x 4 xyxy input pixels (float)
  torch::Tensor labels;  // B x M x 1 (int64)
  torch::Tensor mask;    // B x M x 1 (float, 1 = real box)
};

struct LossParts {
  torch::Tensor total;  // gains applied (what is minimised)
  double box = 0, cls = 0, dfl = 0;
};

LossParts detection_loss(const std::vector<std::array<torch::Tensor, 2>>& out, const Targets& t,
                         const DetectorConfig& cfg, const LossConfig& lc);

}  // namespace parallax::detector
