#include "tools/detector/detector_model.hpp"

#include <cmath>
#include <numbers>

namespace parallax::detector {

namespace F = torch::nn::functional;

ConvUnitImpl::ConvUnitImpl(int cin, int cout, int k, int s, bool act)
    : kernel(k), stride(s), bn_act(act) {
  conv = register_module(
      "conv", torch::nn::Conv2d(
                  torch::nn::Conv2dOptions(cin, cout, k).stride(s).padding(k / 2).bias(!act)));
  if (act) {
    bn = register_module(
        "bn", torch::nn::BatchNorm2d(torch::nn::BatchNormOptions(cout).eps(1e-3).momentum(0.03)));
  }
}

torch::Tensor ConvUnitImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = conv(x);
  if (bn_act) y = torch::silu(bn(y));
  return y;
}

namespace {

// Builds the node list (mirrors tests/unit/perception/synthetic_detector.cpp).
class GraphBuilder {
 public:
  GraphBuilder(DetectorImpl& d) : d_(d) {}

  int input(int h, int w) { return push({NodeOp::kInput, {}, -1, 0, 1, h, w}); }
  int conv(int src, int cout, int k, int s, bool act) {
    const Node& in = d_.nodes[static_cast<std::size_t>(src)];
    const int p = k / 2;
    const int idx = static_cast<int>(d_.convs.size());
    ConvUnit u(in.channels, cout, k, s, act);
    d_.convs.push_back(d_.register_module("conv" + std::to_string(idx), u));
    return push({NodeOp::kConv,
                 {src},
                 idx,
                 0,
                 cout,
                 (in.height + 2 * p - k) / s + 1,
                 (in.width + 2 * p - k) / s + 1});
  }
  std::array<int, 2> split2(int src) {
    const Node in = d_.nodes[static_cast<std::size_t>(src)];
    const int a = push({NodeOp::kSplit, {src}, -1, 0, in.channels / 2, in.height, in.width});
    const int b = push({NodeOp::kSplit, {src}, -1, 1, in.channels / 2, in.height, in.width});
    return {a, b};
  }
  int add(int a, int b) {
    const Node in = d_.nodes[static_cast<std::size_t>(a)];
    return push({NodeOp::kAdd, {a, b}, -1, 0, in.channels, in.height, in.width});
  }
  int concat(const std::vector<int>& srcs) {
    int c = 0;
    for (int s : srcs)
      c += d_.nodes[static_cast<std::size_t>(s)].channels;
    const Node in = d_.nodes[static_cast<std::size_t>(srcs[0])];
    return push({NodeOp::kConcat, srcs, -1, 0, c, in.height, in.width});
  }
  int upsample(int src) {
    const Node in = d_.nodes[static_cast<std::size_t>(src)];
    return push({NodeOp::kUpsample, {src}, -1, 0, in.channels, 2 * in.height, 2 * in.width});
  }
  int max_pool5(int src) {
    const Node in = d_.nodes[static_cast<std::size_t>(src)];
    return push({NodeOp::kMaxPool, {src}, -1, 0, in.channels, in.height, in.width});
  }
  int c2f(int src, int cout, int n, bool shortcut) {
    const int c = cout / 2;
    const auto y = split2(conv(src, 2 * c, 1, 1, true));
    std::vector<int> parts{y[0], y[1]};
    int last = y[1];
    for (int i = 0; i < n; ++i) {
      int m = conv(conv(last, c, 3, 1, true), c, 3, 1, true);
      if (shortcut) m = add(last, m);
      parts.push_back(m);
      last = m;
    }
    return conv(concat(parts), cout, 1, 1, true);
  }
  int sppf(int src, int cout) {
    const int x = conv(src, d_.nodes[static_cast<std::size_t>(src)].channels / 2, 1, 1, true);
    const int y1 = max_pool5(x);
    const int y2 = max_pool5(y1);
    const int y3 = max_pool5(y2);
    return conv(concat({x, y1, y2, y3}), cout, 1, 1, true);
  }

 private:
  int push(Node n) {
    d_.nodes.push_back(std::move(n));
    return static_cast<int>(d_.nodes.size()) - 1;
  }
  DetectorImpl& d_;
};

}  // namespace

DetectorImpl::DetectorImpl(const DetectorConfig& c) : cfg(c) {
  GraphBuilder g(*this);
  const auto& wd = cfg.widths;
  const int n = cfg.depth;
  const int x = g.input(cfg.input_height, cfg.input_width);
  const int p1 = g.conv(x, wd[0], 3, 2, true);
  const int p2 = g.c2f(g.conv(p1, wd[1], 3, 2, true), wd[1], n, true);
  const int p3 = g.c2f(g.conv(p2, wd[2], 3, 2, true), wd[2], n, true);
  const int p4 = g.c2f(g.conv(p3, wd[3], 3, 2, true), wd[3], n, true);
  const int p5 = g.sppf(g.c2f(g.conv(p4, wd[4], 3, 2, true), wd[4], n, true), wd[4]);
  const int n4 = g.c2f(g.concat({g.upsample(p5), p4}), wd[3], n, false);
  const int o3 = g.c2f(g.concat({g.upsample(n4), p3}), wd[2], n, false);
  const int o4 = g.c2f(g.concat({g.conv(o3, wd[2], 3, 2, true), n4}), wd[3], n, false);
  const int o5 = g.c2f(g.concat({g.conv(o4, wd[3], 3, 2, true), p5}), wd[4], n, false);
  const std::array<int, 3> outs{o3, o4, o5};
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const int b = g.conv(g.conv(outs[i], cfg.head_box, 3, 1, true), cfg.head_box, 3, 1, true);
    const int box = g.conv(b, 4 * kRegMax, 1, 1, false);
    const int c = g.conv(g.conv(outs[i], cfg.head_cls, 3, 1, true), cfg.head_cls, 3, 1, true);
    const int cls = g.conv(c, kClasses, 1, 1, false);
    head.push_back({box, cls, kStrides[i]});
    // Ultralytics Detect.bias_init: box logits 1, class prior ~5 objects per image.
    torch::NoGradGuard ng;
    convs[static_cast<std::size_t>(nodes[static_cast<std::size_t>(box)].conv)]->conv->bias.fill_(
        1.0);
    const double cells = (cfg.input_width / kStrides[i]) * (cfg.input_height / kStrides[i]);
    convs[static_cast<std::size_t>(nodes[static_cast<std::size_t>(cls)].conv)]->conv->bias.fill_(
        std::log(5.0 / kClasses / cells));
  }
}

std::vector<std::array<torch::Tensor, 2>> DetectorImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> v(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    auto in = [&](std::size_t k) -> const torch::Tensor& {
      return v[static_cast<std::size_t>(n.inputs[k])];
    };
    switch (n.op) {
      case NodeOp::kInput:
        v[i] = x;
        break;
      case NodeOp::kConv:
        v[i] = convs[static_cast<std::size_t>(n.conv)]->forward(in(0));
        break;
      case NodeOp::kSplit:
        v[i] = in(0).chunk(2, 1)[static_cast<std::size_t>(n.split_part)];
        break;
      case NodeOp::kAdd:
        v[i] = in(0) + in(1);
        break;
      case NodeOp::kConcat: {
        std::vector<torch::Tensor> xs;
        for (std::size_t k = 0; k < n.inputs.size(); ++k)
          xs.push_back(in(k));
        v[i] = torch::cat(xs, 1);
        break;
      }
      case NodeOp::kUpsample:
        v[i] = in(0).repeat_interleave(2, 2).repeat_interleave(2, 3);
        break;
      case NodeOp::kMaxPool:
        v[i] = torch::max_pool2d(in(0), {5, 5}, {1, 1}, {2, 2});
        break;
    }
  }
  std::vector<std::array<torch::Tensor, 2>> out;
  for (const HeadOutput& h : head)
    out.push_back(
        {v[static_cast<std::size_t>(h.box_node)], v[static_cast<std::size_t>(h.cls_node)]});
  return out;
}

void copy_state(Detector& dst, const Detector& src) {
  torch::NoGradGuard ng;
  auto dp = dst->named_parameters(true);
  auto sp = src->named_parameters(true);
  for (auto& kv : sp)
    dp[kv.key()].copy_(kv.value());
  auto db = dst->named_buffers(true);
  auto sb = src->named_buffers(true);
  for (auto& kv : sb)
    db[kv.key()].copy_(kv.value());
}

void ema_update(Detector& ema, const Detector& model, double d) {
  torch::NoGradGuard ng;
  auto ep = ema->named_parameters(true);
  for (auto& kv : model->named_parameters(true))
    ep[kv.key()].mul_(d).add_(kv.value(), 1.0 - d);
  auto eb = ema->named_buffers(true);
  for (auto& kv : model->named_buffers(true)) {
    if (kv.value().is_floating_point()) {
      eb[kv.key()].mul_(d).add_(kv.value(), 1.0 - d);
    } else {
      eb[kv.key()].copy_(kv.value());
    }
  }
}

// ---- loss ---------------------------------------------------------------------------------

namespace {

using torch::indexing::Ellipsis;
using torch::indexing::None;
using torch::indexing::Slice;

// CIoU of boxes (..., 4) xyxy, broadcasting.
torch::Tensor ciou(const torch::Tensor& b1, const torch::Tensor& b2) {
  constexpr double eps = 1e-7;
  auto b1x1 = b1.select(-1, 0), b1y1 = b1.select(-1, 1), b1x2 = b1.select(-1, 2),
       b1y2 = b1.select(-1, 3);
  auto b2x1 = b2.select(-1, 0), b2y1 = b2.select(-1, 1), b2x2 = b2.select(-1, 2),
       b2y2 = b2.select(-1, 3);
  auto w1 = b1x2 - b1x1, h1 = b1y2 - b1y1 + eps;
  auto w2 = b2x2 - b2x1, h2 = b2y2 - b2y1 + eps;
  auto inter = (torch::minimum(b1x2, b2x2) - torch::maximum(b1x1, b2x1)).clamp_min(0) *
               (torch::minimum(b1y2, b2y2) - torch::maximum(b1y1, b2y1)).clamp_min(0);
  auto uni = w1 * h1 + w2 * h2 - inter + eps;
  auto iou = inter / uni;
  auto cw = torch::maximum(b1x2, b2x2) - torch::minimum(b1x1, b2x1);
  auto ch = torch::maximum(b1y2, b2y2) - torch::minimum(b1y1, b2y1);
  auto c2 = cw * cw + ch * ch + eps;
  auto rho2 = ((b2x1 + b2x2 - b1x1 - b1x2).pow(2) + (b2y1 + b2y2 - b1y1 - b1y2).pow(2)) / 4;
  const double k = 4.0 / (std::numbers::pi * std::numbers::pi);
  auto v = k * (torch::atan(w2 / h2) - torch::atan(w1 / h1)).pow(2);
  torch::Tensor alpha;
  {
    torch::NoGradGuard ng;
    alpha = v / (v - iou + (1 + eps));
  }
  return iou - (rho2 / c2 + v * alpha);
}

struct Assigned {
  torch::Tensor bboxes;  // B x A x 4 (pixels)
  torch::Tensor scores;  // B x A x C
  torch::Tensor fg;      // B x A bool
};

// Ultralytics TaskAlignedAssigner.
Assigned assign(const torch::Tensor& pd_scores, const torch::Tensor& pd_bboxes,
                const torch::Tensor& anc, const Targets& t, const LossConfig& lc) {
  constexpr double eps = 1e-9;
  const int64_t B = pd_scores.size(0), A = pd_scores.size(1), C = pd_scores.size(2);
  const int64_t M = t.boxes.size(1);
  if (M == 0) {
    return {torch::zeros({B, A, 4}), torch::zeros({B, A, C}), torch::zeros({B, A}, torch::kBool)};
  }
  // anchors inside gt boxes: B x M x A
  auto lt = anc.view({1, 1, A, 2}) - t.boxes.index({Slice(), Slice(), None, Slice(None, 2)});
  auto rb = t.boxes.index({Slice(), Slice(), None, Slice(2, None)}) - anc.view({1, 1, A, 2});
  auto mask_in = (torch::cat({lt, rb}, -1).amin(-1) > eps).to(torch::kFloat);
  auto mask_gt = t.mask;  // B x M x 1
  auto mask = (mask_in * mask_gt).to(torch::kBool);
  // metrics
  auto lab = t.labels.clamp_min(0).expand({B, M, A});                     // B x M x A
  auto bbox_scores = pd_scores.permute({0, 2, 1}).gather(1, lab) * mask;  // B x M x A
  auto ov = ciou(t.boxes.unsqueeze(2), pd_bboxes.unsqueeze(1)).clamp_min(0) * mask;
  auto align = bbox_scores.pow(lc.alpha) * ov.pow(lc.beta);
  // top-k
  const int64_t k = std::min<int64_t>(lc.topk, A);
  auto topk_idx = std::get<1>(align.topk(k, -1, true));  // B x M x k
  auto topk_mask = mask_gt.expand({B, M, k}).to(torch::kBool);
  topk_idx = topk_idx.masked_fill(~topk_mask, 0);
  auto count = torch::zeros({B, M, A}, torch::kFloat);
  count.scatter_add_(-1, topk_idx, torch::ones_like(topk_idx, torch::kFloat));
  count.masked_fill_(count > 1, 0);
  auto mask_pos = count * mask_in * mask_gt;
  // highest overlaps
  auto fg = mask_pos.sum(-2);  // B x A
  if (fg.max().item<float>() > 1) {
    auto multi = (fg.unsqueeze(1) > 1).expand({B, M, A});
    auto maxi = ov.argmax(1);  // B x A
    auto is_max = torch::one_hot(maxi, M).permute({0, 2, 1}).to(mask_pos.scalar_type());
    mask_pos = torch::where(multi, is_max, mask_pos);
    fg = mask_pos.sum(-2);
  }
  auto gt_idx = mask_pos.argmax(-2);  // B x A
  auto batch = torch::arange(B, torch::kLong).unsqueeze(-1);
  auto flat = gt_idx + batch * M;
  auto tl = t.labels.flatten().index({flat});     // B x A
  auto tb = t.boxes.view({-1, 4}).index({flat});  // B x A x 4
  auto ts = torch::one_hot(tl.clamp_min(0), C).to(torch::kFloat) * (fg.unsqueeze(-1) > 0);
  // normalise
  align = align * mask_pos;
  auto pos_align = align.amax(-1, true);
  auto pos_ov = (ov * mask_pos).amax(-1, true);
  auto norm = (align * pos_ov / (pos_align + eps)).amax(-2).unsqueeze(-1);
  ts = ts * norm;
  return {tb, ts, fg > 0};
}

}  // namespace

LossParts detection_loss(const std::vector<std::array<torch::Tensor, 2>>& out, const Targets& t,
                         const DetectorConfig& cfg, const LossConfig& lc) {
  (void)cfg;
  std::vector<torch::Tensor> boxes, clss, anchors, strides;
  for (std::size_t l = 0; l < out.size(); ++l) {
    const auto& b = out[l][0];
    const int64_t B = b.size(0), H = b.size(2), W = b.size(3);
    boxes.push_back(b.permute({0, 2, 3, 1}).reshape({B, H * W, 4 * kRegMax}));
    clss.push_back(out[l][1].permute({0, 2, 3, 1}).reshape({B, H * W, kClasses}));
    auto ys = torch::arange(H, torch::kFloat) + 0.5;
    auto xs = torch::arange(W, torch::kFloat) + 0.5;
    auto grid = torch::meshgrid({ys, xs}, "ij");
    anchors.push_back(torch::stack({grid[1].flatten(), grid[0].flatten()}, -1));
    strides.push_back(torch::full({H * W, 1}, static_cast<float>(kStrides[l])));
  }
  auto pd = torch::cat(boxes, 1);     // B x A x 64
  auto ps = torch::cat(clss, 1);      // B x A x C
  auto anc = torch::cat(anchors, 0);  // A x 2 (grid units)
  auto st = torch::cat(strides, 0);   // A x 1
  const int64_t B = pd.size(0), A = pd.size(1);
  auto proj = torch::arange(kRegMax, torch::kFloat);
  auto dist = pd.view({B, A, 4, kRegMax}).softmax(-1).matmul(proj);  // B x A x 4 (ltrb)
  auto a2 = anc.unsqueeze(0);
  auto pb = torch::cat(
      {a2 - dist.index({Ellipsis, Slice(None, 2)}), a2 + dist.index({Ellipsis, Slice(2, None)})},
      -1);  // grid units
  Assigned as;
  {
    torch::NoGradGuard ng;
    as = assign(ps.detach().sigmoid(), (pb.detach() * st), anc * st, t, lc);
  }
  auto tb = as.bboxes / st;  // grid units
  auto tss = torch::clamp_min(as.scores.sum(), 1.0);
  auto loss_cls =
      torch::binary_cross_entropy_with_logits(ps, as.scores, {}, {}, at::Reduction::None).sum() /
      tss;
  torch::Tensor loss_box = torch::zeros({}), loss_dfl = torch::zeros({});
  if (as.fg.any().item<bool>()) {
    auto weight = as.scores.sum(-1).index({as.fg}).unsqueeze(-1);  // N x 1
    auto iou = ciou(pb.index({as.fg}), tb.index({as.fg}));
    loss_box = ((1.0 - iou).unsqueeze(-1) * weight).sum() / tss;
    auto ltrb = torch::cat({a2 - tb.index({Ellipsis, Slice(None, 2)}),
                            tb.index({Ellipsis, Slice(2, None)}) - a2},
                           -1)
                    .clamp(0, kRegMax - 1 - 0.01);
    auto target = ltrb.index({as.fg});                  // N x 4
    auto pred = pd.index({as.fg}).view({-1, kRegMax});  // N*4 x 16
    auto tl = target.to(torch::kLong);
    auto tr = tl + 1;
    auto wl = tr.to(torch::kFloat) - target;
    auto wr = 1 - wl;
    auto ce_l =
        F::cross_entropy(pred, tl.view(-1), F::CrossEntropyFuncOptions().reduction(torch::kNone))
            .view(tl.sizes());
    auto ce_r =
        F::cross_entropy(pred, tr.view(-1), F::CrossEntropyFuncOptions().reduction(torch::kNone))
            .view(tl.sizes());
    auto dfl = (ce_l * wl + ce_r * wr).mean(-1, true);
    loss_dfl = (dfl * weight).sum() / tss;
  }
  LossParts r;
  r.total = lc.box_gain * loss_box + lc.cls_gain * loss_cls + lc.dfl_gain * loss_dfl;
  r.box = loss_box.item<double>();
  r.cls = loss_cls.item<double>();
  r.dfl = loss_dfl.item<double>();
  return r;
}

}  // namespace parallax::detector
