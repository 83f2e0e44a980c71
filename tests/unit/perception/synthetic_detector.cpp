#include "tests/unit/perception/synthetic_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include "firmware/perception/kernels/reference_kernels.hpp"
#include "firmware/perception/model_writer.hpp"
#include "tests/unit/perception/test_rng.hpp"

namespace parallax::perception::testing {
namespace {

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// Quantisation of the activations (as a calibrated model would have them).
constexpr double kPreActRange = 8.0;  // pre-SiLU real values mapped to [-127, 127]
constexpr QuantParams kPreAct{static_cast<float>(kPreActRange / 127.0), 0};
constexpr double kSiluMin = -0.2785;
const QuantParams kAct{
    static_cast<float>((kPreActRange - kSiluMin) / 255.0),
    -128 + static_cast<std::int32_t>(std::lround(-kSiluMin * 255.0 / (kPreActRange - kSiluMin)))};
constexpr QuantParams kBoxLogits{0.08F, 0};
constexpr QuantParams kClassLogits{0.06F, -30};

class Builder {
 public:
  explicit Builder(const SyntheticDetectorConfig& c) : cfg_(c), rng_(c.seed) {}

  std::vector<std::uint8_t> build() {
    const std::vector<std::uint8_t> image =
        synthetic_image(cfg_.input_width, cfg_.input_height, cfg_.seed ^ 0x5A5AU);
    const std::uint16_t x = tensor({cfg_.input_height, cfg_.input_width, 1}, {1.0F / 255.0F, -128});
    for (std::size_t i = 0; i < image.size(); ++i)
      data_[x][i] = static_cast<std::int8_t>(image[i] - 128);
    w_.set_input(x);
    w_.set_head(cfg_.reg_max, cfg_.classes);
    const auto& wd = cfg_.widths;
    const auto& bd = cfg_.backbone_depth;
    const std::uint16_t p1 = conv(x, wd[0], 3, 2, true);
    const std::uint16_t p2 = c2f(conv(p1, wd[1], 3, 2, true), wd[1], bd[0], true);
    const std::uint16_t p3 = c2f(conv(p2, wd[2], 3, 2, true), wd[2], bd[1], true);
    const std::uint16_t p4 = c2f(conv(p3, wd[3], 3, 2, true), wd[3], bd[2], true);
    const std::uint16_t p5 = sppf(c2f(conv(p4, wd[4], 3, 2, true), wd[4], bd[3], true), wd[4]);
    const int nd = cfg_.neck_depth;
    const std::uint16_t n4 = c2f(concat({upsample(p5), p4}), wd[3], nd, false);
    const std::uint16_t o3 = c2f(concat({upsample(n4), p3}), wd[2], nd, false);
    const std::uint16_t o4 = c2f(concat({conv(o3, wd[2], 3, 2, true), n4}), wd[3], nd, false);
    const std::uint16_t o5 = c2f(concat({conv(o4, wd[3], 3, 2, true), p5}), wd[4], nd, false);
    const int c2 = std::max({16, wd[2] / 4, 4 * cfg_.reg_max});
    const int c3 = std::max(wd[2], std::min(cfg_.classes, 100));
    const std::array<std::uint16_t, 3> outs{o3, o4, o5};
    for (std::size_t i = 0; i < outs.size(); ++i) {
      const std::uint16_t b = conv(conv(outs[i], c2, 3, 1, true), c2, 3, 1, true);
      const std::uint16_t box = conv(b, 4 * cfg_.reg_max, 1, 1, false, kBoxLogits);
      const std::uint16_t c = conv(conv(outs[i], c3, 3, 1, true), c3, 3, 1, true);
      const std::uint16_t cls = conv(c, cfg_.classes, 1, 1, false, kClassLogits);
      w_.add_level(box, cls, 8 << i);
    }
    return w_.serialize();
  }

 private:
  std::uint16_t tensor(Shape s, QuantParams q) {
    const std::uint16_t id = w_.add_tensor(s, q);
    data_.emplace_back(s.elements());
    return id;
  }
  ConstTensor8 in(std::uint16_t t) const {
    const Shape& s = w_.shape(t);
    return {data_[t].data(), s.height, s.width, s.channels};
  }
  Tensor8 out(std::uint16_t t) {
    const Shape& s = w_.shape(t);
    return {data_[t].data(), s.height, s.width, s.channels};
  }

  // Conv (+ folded BN bias) + optional SiLU table, its multipliers calibrated on the data.
  std::uint16_t conv(std::uint16_t src, int cout, int k, int stride, bool act,
                     QuantParams out_q = {}) {
    const Shape is = w_.shape(src);
    const int pad = k / 2;
    const Shape os{(is.height + 2 * pad - k) / stride + 1, (is.width + 2 * pad - k) / stride + 1,
                   cout};
    const int kk = k * k * is.channels;
    std::vector<std::int8_t> weights(sz(cout) * sz(kk));
    for (int oc = 0; oc < cout; ++oc) {
      const int amplitude = rng_.uniform(24, 127);  // per-channel symmetric weight range
      for (int i = 0; i < kk; ++i)
        weights[sz(oc) * sz(kk) + sz(i)] =
            static_cast<std::int8_t>(rng_.uniform(-amplitude, amplitude));
    }
    // Accumulator statistics on a subsample of output pixels.
    const std::int32_t zin = w_.quant(src).zero_point;
    std::vector<double> sum(sz(cout)), sum2(sz(cout)), lo(sz(cout), 1e300), hi(sz(cout), -1e300);
    const int pixels = os.height * os.width;
    const int step = std::max(1, pixels / 384);
    int samples = 0;
    for (int px = 0; px < pixels; px += step, ++samples) {
      const int oy = px / os.width;
      const int ox = px % os.width;
      for (int oc = 0; oc < cout; ++oc) {
        std::int64_t acc = 0;
        for (int ky = 0; ky < k; ++ky) {
          const int iy = oy * stride - pad + ky;
          if (iy < 0 || iy >= is.height) continue;
          for (int kx = 0; kx < k; ++kx) {
            const int ix = ox * stride - pad + kx;
            if (ix < 0 || ix >= is.width) continue;
            const std::int8_t* xp =
                data_[src].data() + (sz(iy) * sz(is.width) + sz(ix)) * sz(is.channels);
            const std::int8_t* wp =
                weights.data() + sz(oc) * sz(kk) + sz((ky * k + kx) * is.channels);
            for (int c = 0; c < is.channels; ++c)
              acc += (xp[c] - zin) * wp[c];
          }
        }
        const auto a = static_cast<double>(acc);
        sum[sz(oc)] += a;
        sum2[sz(oc)] += a * a;
        lo[sz(oc)] = std::min(lo[sz(oc)], a);
        hi[sz(oc)] = std::max(hi[sz(oc)], a);
      }
    }
    std::vector<std::int32_t> bias(sz(cout));
    std::vector<FixedMultiplier> requant(sz(cout));
    for (int oc = 0; oc < cout; ++oc) {
      const double mean = sum[sz(oc)] / samples;
      const double sd = std::sqrt(std::max(0.0, sum2[sz(oc)] / samples - mean * mean));
      const double b = std::round((rng_.uniform01() - 0.5) * sd);
      bias[sz(oc)] = static_cast<std::int32_t>(b);
      const double range = std::max({std::abs(lo[sz(oc)] + b), std::abs(hi[sz(oc)] + b), 1.0});
      const double target = 90.0 + 50.0 * rng_.uniform01();  // > 127 in places: saturation
      requant[sz(oc)] = quantize_multiplier(target / range);
    }
    const QuantParams q = act ? kAct : out_q;
    const std::uint16_t dst = tensor(os, q);
    std::array<std::int8_t, 256> table{};
    if (act) table = make_activation_table(silu, kPreAct, kAct);
    const std::int32_t requant_zp = act ? kPreAct.zero_point : q.zero_point;
    w_.add_conv(src, dst, k, stride, pad, weights, bias, requant, requant_zp,
                act ? std::span<const std::int8_t>(table) : std::span<const std::int8_t>());
    // The writer copied the arrays into its blob; run the reference kernel on our copies.
    std::vector<std::int32_t> m(sz(cout));
    std::vector<std::uint8_t> bias_le(4 * sz(cout)), m_le(4 * sz(cout)), shifts(sz(cout));
    for (int oc = 0; oc < cout; ++oc) {
      std::memcpy(bias_le.data() + 4 * sz(oc), &bias[sz(oc)], 4);
      std::memcpy(m_le.data() + 4 * sz(oc), &requant[sz(oc)].multiplier, 4);
      shifts[sz(oc)] = static_cast<std::uint8_t>(requant[sz(oc)].shift);
    }
    const ConvParams p{k,
                       stride,
                       pad,
                       zin,
                       requant_zp,
                       weights.data(),
                       bias_le.data(),
                       m_le.data(),
                       shifts.data(),
                       act ? table.data() : nullptr};
    reference::conv2d(p, in(src), out(dst));
    return dst;
  }

  std::array<std::uint16_t, 2> split2(std::uint16_t src) {
    const Shape s = w_.shape(src);
    const Shape half{s.height, s.width, s.channels / 2};
    const std::array<std::uint16_t, 2> o{tensor(half, w_.quant(src)), tensor(half, w_.quant(src))};
    w_.add_split(src, o);
    SplitParams p{};
    p.output_count = 2;
    p.outputs[0] = out(o[0]);
    p.outputs[1] = out(o[1]);
    reference::split(in(src), p);
    return o;
  }

  std::uint16_t add(std::uint16_t a, std::uint16_t b) {
    const QuantParams qa = w_.quant(a);
    const QuantParams qb = w_.quant(b);
    const double lo = qa.scale * (-128.0 - qa.zero_point) + qb.scale * (-128.0 - qb.zero_point);
    const double hi = qa.scale * (127.0 - qa.zero_point) + qb.scale * (127.0 - qb.zero_point);
    const double scale = (hi - lo) / 255.0 * 0.75;  // sums rarely reach both extremes
    const QuantParams q{
        static_cast<float>(scale),
        std::clamp(-128 - static_cast<int>(std::lround(lo * 0.75 / scale)), -128, 127)};
    const std::uint16_t dst = tensor(w_.shape(a), q);
    int shift = 1;
    const auto m = quantize_multiplier_pair(qa.scale / static_cast<double>(q.scale),
                                            qb.scale / static_cast<double>(q.scale), shift);
    w_.add_add(a, b, dst, m[0], m[1], shift, q.zero_point, {});
    const AddParams p{qa.zero_point, qb.zero_point, m[0], m[1], shift, q.zero_point, nullptr};
    reference::add(p, in(a), in(b), out(dst));
    return dst;
  }

  std::uint16_t concat(const std::vector<std::uint16_t>& srcs) {
    bool same = true;
    double lo = 1e300;
    double hi = -1e300;
    int channels = 0;
    for (const std::uint16_t s : srcs) {
      const QuantParams q = w_.quant(s);
      same = same && q.scale == w_.quant(srcs[0]).scale &&
             q.zero_point == w_.quant(srcs[0]).zero_point;
      lo = std::min(lo, q.scale * (-128.0 - q.zero_point));
      hi = std::max(hi, q.scale * (127.0 - q.zero_point));
      channels += w_.shape(s).channels;
    }
    QuantParams q = w_.quant(srcs[0]);
    if (!same) {
      q.scale = static_cast<float>((hi - lo) / 255.0);
      q.zero_point = std::clamp(-128 - static_cast<int>(std::lround(lo / q.scale)), -128, 127);
    }
    const Shape s0 = w_.shape(srcs[0]);
    const std::uint16_t dst = tensor({s0.height, s0.width, channels}, q);
    std::vector<FixedMultiplier> requant;
    ConcatParams p{};
    p.input_count = static_cast<int>(srcs.size());
    for (std::size_t i = 0; i < srcs.size(); ++i) {
      requant.push_back(
          quantize_multiplier(w_.quant(srcs[i]).scale / static_cast<double>(q.scale)));
      p.inputs[i] = in(srcs[i]);
      p.zero_point[i] = w_.quant(srcs[i]).zero_point;
      p.multiplier[i] = requant[i].multiplier;
      p.shift[i] = requant[i].shift;
    }
    p.output_zero_point = q.zero_point;
    w_.add_concat(srcs, dst, requant);
    reference::concat(p, out(dst));
    return dst;
  }

  std::uint16_t upsample(std::uint16_t src) {
    const Shape s = w_.shape(src);
    const std::uint16_t dst = tensor({2 * s.height, 2 * s.width, s.channels}, w_.quant(src));
    w_.add_upsample(src, dst, 2);
    reference::upsample_nearest(2, in(src), out(dst));
    return dst;
  }

  std::uint16_t max_pool5(std::uint16_t src) {
    const std::uint16_t dst = tensor(w_.shape(src), w_.quant(src));
    w_.add_max_pool(src, dst, 5, 1, 2);
    reference::max_pool({5, 1, 2}, in(src), out(dst));
    return dst;
  }

  std::uint16_t c2f(std::uint16_t src, int cout, int n, bool shortcut) {
    const int c = cout / 2;
    const std::array<std::uint16_t, 2> y = split2(conv(src, 2 * c, 1, 1, true));
    std::vector<std::uint16_t> parts{y[0], y[1]};
    std::uint16_t last = y[1];
    for (int i = 0; i < n; ++i) {
      std::uint16_t m = conv(conv(last, c, 3, 1, true), c, 3, 1, true);
      if (shortcut) m = add(last, m);
      parts.push_back(m);
      last = m;
    }
    return conv(concat(parts), cout, 1, 1, true);
  }

  std::uint16_t sppf(std::uint16_t src, int cout) {
    const std::uint16_t x = conv(src, w_.shape(src).channels / 2, 1, 1, true);
    const std::uint16_t y1 = max_pool5(x);
    const std::uint16_t y2 = max_pool5(y1);
    const std::uint16_t y3 = max_pool5(y2);
    return conv(concat({x, y1, y2, y3}), cout, 1, 1, true);
  }

  SyntheticDetectorConfig cfg_;
  Rng rng_;
  ModelWriter w_;
  std::vector<std::vector<std::int8_t>> data_;  // calibration activations per tensor
};

}  // namespace

std::vector<std::uint8_t> build_synthetic_detector(const SyntheticDetectorConfig& config) {
  return Builder(config).build();
}

std::vector<std::uint8_t> synthetic_image(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint8_t> img(sz(width) * sz(height));
  struct Block {
    int x0, y0, x1, y1, v;
  };
  std::vector<Block> blocks;
  for (int i = 0; i < 6; ++i) {
    const int x0 = rng.uniform(0, width - 1);
    const int y0 = rng.uniform(0, height - 1);
    blocks.push_back({x0, y0, x0 + rng.uniform(4, std::max(4, width / 3)),
                      y0 + rng.uniform(4, std::max(4, height / 3)), rng.uniform(0, 255)});
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      int v = (x * 160) / std::max(1, width) + (y * 64) / std::max(1, height);
      for (const Block& b : blocks) {
        if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) v = b.v;
      }
      v += rng.uniform(-12, 12);
      img[sz(y) * sz(width) + sz(x)] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
  }
  return img;
}

}  // namespace parallax::perception::testing
