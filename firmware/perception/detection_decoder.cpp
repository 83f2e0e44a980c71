// Compiled with -ffp-contract=off (CMakeLists.txt) so the float arithmetic rounds the same
// on x86-64 and aarch64.
#include "firmware/perception/detection_decoder.hpp"

#include <algorithm>

#include "firmware/perception/portable_exp.hpp"

namespace parallax::perception {
namespace {

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// Strict total order: higher score first, then lower anchor index.
template <class C>
bool better(const C& a, const C& b) {
  return a.score != b.score ? a.score > b.score : a.anchor < b.anchor;
}

float iou(const std::array<float, 4>& a, const std::array<float, 4>& b) {
  const float w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const float h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (w <= 0.0F || h <= 0.0F) return 0.0F;
  const float inter = w * h;
  const float uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return uni > 0.0F ? inter / uni : 0.0F;
}

}  // namespace

Status DetectionDecoder::configure(std::span<const HeadLevel> levels, int reg_max, int input_width,
                                   int input_height) {
  configured_ = false;
  if (levels.empty() || levels.size() > kMaxHeadLevels || reg_max < 1 || sz(reg_max) > kMaxRegMax) {
    return make_status(StatusCode::kBadOutputs, "decoder: %zu levels (1..%zu), reg_max %d (1..%zu)",
                       levels.size(), kMaxHeadLevels, reg_max, kMaxRegMax);
  }
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const HeadLevel& h = levels[i];
    if (h.box.shape.channels != 4 * reg_max || h.cls.shape.channels < 1 ||
        sz(h.cls.shape.channels) > kMaxClasses || h.box.shape.height != h.cls.shape.height ||
        h.box.shape.width != h.cls.shape.width || h.stride_px < 1) {
      return make_status(StatusCode::kBadOutputs,
                         "decoder: head level %zu shapes or stride inconsistent", i);
    }
    Tables& t = tables_[i];
    for (int d = 0; d < 256; ++d) {
      t.exp_neg[sz(d)] =
          static_cast<float>(portable_exp(-static_cast<double>(h.box.quant.scale) * d));
    }
    for (int q = -128; q < 128; ++q) {
      const double logit = static_cast<double>(h.cls.quant.scale) * (q - h.cls.quant.zero_point);
      t.sigmoid[sz(q + 128)] = static_cast<float>(1.0 / (1.0 + portable_exp(-logit)));
    }
  }
  level_count_ = levels.size();
  reg_max_ = reg_max;
  input_width_ = static_cast<float>(input_width);
  input_height_ = static_cast<float>(input_height);
  configured_ = true;
  return ok_status();
}

Status DetectionDecoder::configure(const Engine& engine) {
  if (!engine.ready()) return make_status(StatusCode::kNotReady, "decoder: engine not initialised");
  std::array<HeadLevel, kMaxHeadLevels> levels{};
  const std::size_t n = engine.level_count();
  for (std::size_t i = 0; i < n; ++i)
    levels[i] = engine.head_level(i);
  const Shape& in = engine.model().tensor(engine.model().input_tensor()).shape;
  return configure(std::span(levels.data(), n), engine.model().reg_max(), in.width, in.height);
}

std::array<float, 4> DetectionDecoder::decode_box(std::size_t level, const HeadLevel& h, int y,
                                                  int x) const {
  const Tables& t = tables_[level];
  const std::int8_t* logits =
      h.box.data + (sz(y) * sz(h.box.shape.width) + sz(x)) * sz(h.box.shape.channels);
  std::array<float, 4> dist{};
  for (int side = 0; side < 4; ++side) {
    const std::int8_t* bins = logits + side * reg_max_;
    int top = -128;
    for (int i = 0; i < reg_max_; ++i)
      top = bins[i] > top ? bins[i] : top;
    float sum = 0.0F;
    float weighted = 0.0F;
    for (int i = 0; i < reg_max_; ++i) {
      const float e = t.exp_neg[sz(top - bins[i])];
      sum += e;
      weighted += static_cast<float>(i) * e;
    }
    dist[sz(side)] = weighted / sum;  // sum >= 1: the maximum bin contributes exp(0)
  }
  const auto stride = static_cast<float>(h.stride_px);
  const float cx = (static_cast<float>(x) + 0.5F) * stride;
  const float cy = (static_cast<float>(y) + 0.5F) * stride;
  return {std::clamp(cx - dist[0] * stride, 0.0F, input_width_),
          std::clamp(cy - dist[1] * stride, 0.0F, input_height_),
          std::clamp(cx + dist[2] * stride, 0.0F, input_width_),
          std::clamp(cy + dist[3] * stride, 0.0F, input_height_)};
}

void DetectionDecoder::collect(std::size_t level, const HeadLevel& h, float threshold,
                               std::uint32_t anchor_base, Detections& out) {
  const Tables& t = tables_[level];
  // sigmoid is increasing in q: compare int8 logits against the first passing value.
  int q_min = 128;
  for (int q = -128; q < 128; ++q) {
    if (t.sigmoid[sz(q + 128)] > threshold) {
      q_min = q;
      break;
    }
  }
  if (q_min == 128) return;
  const int classes = h.cls.shape.channels;
  auto worse_on_top = [](const Candidate& a, const Candidate& b) { return better(a, b); };
  for (int y = 0; y < h.cls.shape.height; ++y) {
    for (int x = 0; x < h.cls.shape.width; ++x) {
      const std::int8_t* c = h.cls.data + (sz(y) * sz(h.cls.shape.width) + sz(x)) * sz(classes);
      int best = 0;
      for (int k = 1; k < classes; ++k)
        best = c[k] > c[best] ? k : best;
      if (c[best] < q_min) continue;
      ++out.candidates;
      Candidate cand{t.sigmoid[sz(c[best] + 128)],
                     anchor_base + static_cast<std::uint32_t>(y * h.cls.shape.width + x),
                     static_cast<std::uint8_t>(best),
                     {}};
      // A min-heap (worst on top) keeps the best kMaxCandidates.
      Candidate* heap = candidates_.data();
      if (candidate_count_ == kMaxCandidates) {
        ++out.candidates_dropped;
        if (!better(cand, heap[0])) continue;
        std::pop_heap(heap, heap + candidate_count_, worse_on_top);
        --candidate_count_;
      }
      cand.box = decode_box(level, h, y, x);
      heap[candidate_count_++] = cand;
      std::push_heap(heap, heap + candidate_count_, worse_on_top);
    }
  }
}

void DetectionDecoder::decode(std::span<const HeadLevel> levels, const DecodeOptions& options,
                              Detections& out) {
  out = Detections{};
  if (!configured_ || levels.size() != level_count_) return;
  candidate_count_ = 0;
  std::uint32_t anchor_base = 0;
  for (std::size_t i = 0; i < level_count_; ++i) {
    collect(i, levels[i], options.score_threshold, anchor_base, out);
    anchor_base +=
        static_cast<std::uint32_t>(levels[i].cls.shape.height * levels[i].cls.shape.width);
  }
  Candidate* c = candidates_.data();
  std::sort(c, c + candidate_count_,
            [](const Candidate& a, const Candidate& b) { return better(a, b); });
  const std::size_t max_out = std::min(options.max_detections, kMaxDetections);
  for (std::size_t i = 0; i < candidate_count_ && out.count < max_out; ++i) {
    bool suppressed = false;
    for (std::size_t k = 0; k < out.count && !suppressed; ++k) {
      const Detection& d = out.items[k];
      suppressed = d.class_id == c[i].class_id &&
                   iou({d.x0, d.y0, d.x1, d.y1}, c[i].box) > options.iou_threshold;
    }
    if (suppressed) continue;
    out.items[out.count++] = {c[i].box[0], c[i].box[1], c[i].box[2],
                              c[i].box[3], c[i].score,  c[i].class_id};
  }
}

void DetectionDecoder::decode(const Engine& engine, const DecodeOptions& options, Detections& out) {
  std::array<HeadLevel, kMaxHeadLevels> levels{};
  const std::size_t n = engine.ready() ? engine.level_count() : 0;
  for (std::size_t i = 0; i < n; ++i)
    levels[i] = engine.head_level(i);
  decode(std::span(levels.data(), n), options, out);
}

}  // namespace parallax::perception
