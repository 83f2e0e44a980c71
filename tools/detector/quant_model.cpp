#include "tools/detector/quant_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace parallax::detector {

namespace pp = parallax::perception;
using std::size_t;

namespace {
size_t z(int v) {
  return static_cast<size_t>(v);
}

torch::Tensor upsample2(const torch::Tensor& x) {
  return x.repeat_interleave(2, 2).repeat_interleave(2, 3);
}

pp::QuantParams range_quant(double lo, double hi) {
  lo = std::min(lo, 0.0);
  hi = std::max(hi, 0.0);
  if (hi - lo < 1e-6) hi = lo + 1e-6;
  const double scale = static_cast<float>((hi - lo) / 255.0);
  const long zp = std::lround(-128.0 - lo / scale);
  return {static_cast<float>(scale), static_cast<std::int32_t>(std::clamp(zp, -128L, 127L))};
}
double qmin(const pp::QuantParams& q) {
  return q.scale * (-128.0 - q.zero_point);
}
double qmax(const pp::QuantParams& q) {
  return q.scale * (127.0 - q.zero_point);
}

torch::Tensor i64(const std::vector<std::int64_t>& v, int64_t co) {
  return torch::tensor(v, torch::kLong).view({1, co, 1, 1});
}

// rshift(p, t) + zr, saturated; p, t int64 broadcastable.
torch::Tensor requant(const torch::Tensor& p, const torch::Tensor& half, const torch::Tensor& t,
                      std::int64_t zr) {
  auto r = at::__rshift__(p + half - (p < 0).to(torch::kLong), t);
  return (r + zr).clamp(-128, 127);
}
}  // namespace

FoldedModel fold(Detector& model) {
  torch::NoGradGuard ng;
  FoldedModel f;
  f.cfg = model->cfg;
  f.nodes = model->nodes;
  f.head = model->head;
  for (auto& u : model->convs) {
    FoldedConv c;
    c.kernel = u->kernel;
    c.stride = u->stride;
    c.pad = u->kernel / 2;
    c.act = u->bn_act;
    auto w = u->conv->weight.detach().to(torch::kFloat64).clone();
    if (u->bn_act) {
      auto bn = u->bn;
      auto sigma = torch::sqrt(bn->running_var.to(torch::kFloat64) + bn->options.eps());
      auto g = bn->weight.detach().to(torch::kFloat64) / sigma;
      c.weight = w * g.view({-1, 1, 1, 1});
      c.bias = bn->bias.detach().to(torch::kFloat64) - bn->running_mean.to(torch::kFloat64) * g;
    } else {
      c.weight = w;
      c.bias = u->conv->bias.detach().to(torch::kFloat64).clone();
    }
    f.convs.push_back(c);
  }
  return f;
}

void run_folded(const FoldedModel& m, const torch::Tensor& x, std::vector<torch::Tensor>& v,
                std::vector<torch::Tensor>* pre, torch::ScalarType dt) {
  v.assign(m.nodes.size(), {});
  if (pre) pre->assign(m.nodes.size(), {});
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const Node& n = m.nodes[i];
    auto in = [&](size_t k) -> const torch::Tensor& { return v[z(n.inputs[k])]; };
    switch (n.op) {
      case NodeOp::kInput:
        v[i] = x.to(dt);
        break;
      case NodeOp::kConv: {
        const FoldedConv& c = m.convs[z(n.conv)];
        auto y = torch::conv2d(in(0), c.weight.to(dt), c.bias.to(dt), c.stride, c.pad);
        if (c.act) {
          if (pre) (*pre)[i] = y;
          y = torch::silu(y);
        }
        v[i] = y;
        break;
      }
      case NodeOp::kSplit:
        v[i] = in(0).chunk(2, 1)[z(n.split_part)];
        break;
      case NodeOp::kAdd:
        v[i] = in(0) + in(1);
        break;
      case NodeOp::kConcat: {
        std::vector<torch::Tensor> xs;
        for (size_t k = 0; k < n.inputs.size(); ++k)
          xs.push_back(in(k));
        v[i] = torch::cat(xs, 1);
        break;
      }
      case NodeOp::kUpsample:
        v[i] = upsample2(in(0));
        break;
      case NodeOp::kMaxPool:
        v[i] = torch::max_pool2d(in(0), {5, 5}, {1, 1}, {2, 2});
        break;
    }
  }
}

std::vector<std::array<torch::Tensor, 2>> folded_heads(const FoldedModel& m,
                                                       const std::vector<torch::Tensor>& v) {
  std::vector<std::array<torch::Tensor, 2>> out;
  for (const HeadOutput& h : m.head)
    out.push_back({v[z(h.box_node)], v[z(h.cls_node)]});
  return out;
}

void Calibration::observe(const std::vector<torch::Tensor>& vals,
                          const std::vector<torch::Tensor>& pre) {
  if (lo.empty()) {
    lo.assign(vals.size(), 1e300);
    hi.assign(vals.size(), -1e300);
    pre_lo.assign(vals.size(), 1e300);
    pre_hi.assign(vals.size(), -1e300);
  }
  for (size_t i = 0; i < vals.size(); ++i) {
    lo[i] = std::min(lo[i], vals[i].min().item<double>());
    hi[i] = std::max(hi[i], vals[i].max().item<double>());
    if (pre[i].defined()) {
      pre_lo[i] = std::min(pre_lo[i], pre[i].min().item<double>());
      pre_hi[i] = std::max(pre_hi[i], pre[i].max().item<double>());
    }
  }
}

QuantModel quantise(const FoldedModel& f, const Calibration& cal) {
  QuantModel m;
  m.f = f;
  m.q.resize(f.nodes.size());
  for (size_t i = 0; i < f.nodes.size(); ++i) {
    const Node& n = f.nodes[i];
    QNode& qn = m.q[i];
    auto inq = [&](size_t k) -> const pp::QuantParams& { return m.q[z(n.inputs[k])].q; };
    switch (n.op) {
      case NodeOp::kInput:
        qn.q = {1.0F / 255.0F, -128};
        break;
      case NodeOp::kSplit:
      case NodeOp::kMaxPool:
      case NodeOp::kUpsample:
        qn.q = inq(0);
        break;
      case NodeOp::kAdd: {
        qn.q = range_quant(cal.lo[i], cal.hi[i]);
        qn.add_shift = 1;
        const auto mm = pp::quantize_multiplier_pair(
            inq(0).scale / double{qn.q.scale}, inq(1).scale / double{qn.q.scale}, qn.add_shift);
        qn.add_ma = mm[0];
        qn.add_mb = mm[1];
        break;
      }
      case NodeOp::kConcat: {
        bool same = true;
        double lo = 1e300, hi = -1e300;
        for (size_t k = 0; k < n.inputs.size(); ++k) {
          same = same && inq(k).scale == inq(0).scale && inq(k).zero_point == inq(0).zero_point;
          lo = std::min(lo, qmin(inq(k)));
          hi = std::max(hi, qmax(inq(k)));
        }
        qn.q = same ? inq(0) : range_quant(lo, hi);
        for (size_t k = 0; k < n.inputs.size(); ++k) {
          const bool ident = inq(k).scale == qn.q.scale && inq(k).zero_point == qn.q.zero_point;
          qn.concat_rq.push_back(ident
                                     ? pp::FixedMultiplier{1 << 30, 30}
                                     : pp::quantize_multiplier(inq(k).scale / double{qn.q.scale}));
        }
        break;
      }
      case NodeOp::kConv: {
        const FoldedConv& c = f.convs[z(n.conv)];
        qn.q = range_quant(cal.lo[i], cal.hi[i]);
        const pp::QuantParams pre = c.act ? range_quant(cal.pre_lo[i], cal.pre_hi[i]) : qn.q;
        const double s_in = inq(0).scale;
        const int co = static_cast<int>(c.weight.size(0));
        const int ci = static_cast<int>(c.weight.size(1));
        const int k = c.kernel;
        auto w = c.weight.contiguous();
        auto wa = w.accessor<double, 4>();
        auto ba = c.bias.contiguous();
        const double* bp = ba.data_ptr<double>();
        QConv& q = qn.conv;
        q.weights.resize(z(co) * z(k * k * ci));
        q.bias.resize(z(co));
        q.requant.resize(z(co));
        std::vector<double> wq_nchw(z(co) * z(ci) * z(k * k));
        std::vector<std::int64_t> b64(z(co)), m64(z(co)), h64(z(co)), t64(z(co));
        for (int o = 0; o < co; ++o) {
          double amax = 0;
          for (int a = 0; a < ci; ++a)
            for (int y = 0; y < k; ++y)
              for (int x = 0; x < k; ++x)
                amax = std::max(amax, std::abs(wa[o][a][y][x]));
          const double sw = amax > 0 ? amax / 127.0 : 1.0;
          for (int a = 0; a < ci; ++a)
            for (int y = 0; y < k; ++y)
              for (int x = 0; x < k; ++x) {
                const double r = std::clamp(std::round(wa[o][a][y][x] / sw), -127.0, 127.0);
                q.weights[((z(o) * z(k) + z(y)) * z(k) + z(x)) * z(ci) + z(a)] =
                    static_cast<std::int8_t>(r);
                wq_nchw[((z(o) * z(ci) + z(a)) * z(k) + z(y)) * z(k) + z(x)] = r;
              }
          const double bq =
              std::clamp(std::round(bp[o] / (s_in * sw)), -1073741824.0, 1073741824.0);
          q.bias[z(o)] = static_cast<std::int32_t>(bq);
          q.requant[z(o)] = pp::quantize_multiplier(s_in * sw / double{pre.scale});
          b64[z(o)] = q.bias[z(o)];
          m64[z(o)] = q.requant[z(o)].multiplier;
          t64[z(o)] = q.requant[z(o)].shift;
          h64[z(o)] = std::int64_t{1} << (q.requant[z(o)].shift - 1);
        }
        q.zr = pre.zero_point;
        if (c.act) {
          const auto t = pp::make_activation_table(pp::silu, pre, qn.q);
          q.table.assign(t.begin(), t.end());
          std::vector<std::int64_t> t64v(t.begin(), t.end());
          q.table_t = torch::tensor(t64v, torch::kLong);
        }
        q.w = torch::tensor(wq_nchw, torch::kFloat64).view({co, ci, k, k});
        q.b = i64(b64, co);
        q.mult = i64(m64, co);
        q.half = i64(h64, co);
        q.shift = i64(t64, co);
        break;
      }
    }
  }
  return m;
}

std::vector<torch::Tensor> run_int(const QuantModel& m, const torch::Tensor& pixels) {
  torch::NoGradGuard ng;
  std::vector<torch::Tensor> v(m.f.nodes.size());
  for (size_t i = 0; i < m.f.nodes.size(); ++i) {
    const Node& n = m.f.nodes[i];
    const QNode& qn = m.q[i];
    auto in = [&](size_t k) -> const torch::Tensor& { return v[z(n.inputs[k])]; };
    auto zin = [&](size_t k) -> std::int64_t { return m.q[z(n.inputs[k])].q.zero_point; };
    switch (n.op) {
      case NodeOp::kInput:
        v[i] = pixels.to(torch::kLong) - 128;
        break;
      case NodeOp::kSplit:
        v[i] = in(0).chunk(2, 1)[z(n.split_part)].contiguous();
        break;
      case NodeOp::kUpsample:
        v[i] = upsample2(in(0));
        break;
      case NodeOp::kMaxPool:
        v[i] =
            torch::max_pool2d(in(0).to(torch::kFloat64), {5, 5}, {1, 1}, {2, 2}).to(torch::kLong);
        break;
      case NodeOp::kConcat: {
        std::vector<torch::Tensor> xs;
        for (size_t k = 0; k < n.inputs.size(); ++k) {
          const auto& r = qn.concat_rq[k];
          auto p = (in(k)-zin(k)) * static_cast<std::int64_t>(r.multiplier);
          auto t = torch::full({}, static_cast<std::int64_t>(r.shift), torch::kLong);
          auto h = torch::full({}, std::int64_t{1} << (r.shift - 1), torch::kLong);
          xs.push_back(requant(p, h, t, qn.q.zero_point));
        }
        v[i] = torch::cat(xs, 1);
        break;
      }
      case NodeOp::kAdd: {
        auto p = (in(0) - zin(0)) * static_cast<std::int64_t>(qn.add_ma) +
                 (in(1) - zin(1)) * static_cast<std::int64_t>(qn.add_mb);
        auto t = torch::full({}, static_cast<std::int64_t>(qn.add_shift), torch::kLong);
        auto h = torch::full({}, std::int64_t{1} << (qn.add_shift - 1), torch::kLong);
        v[i] = requant(p, h, t, qn.q.zero_point);
        break;
      }
      case NodeOp::kConv: {
        const FoldedConv& c = m.f.convs[z(n.conv)];
        const QConv& q = qn.conv;
        auto x = (in(0) - zin(0)).to(torch::kFloat64);
        auto acc = torch::conv2d(x, q.w, {}, c.stride, c.pad).to(torch::kLong) + q.b;
        auto r = requant(acc * q.mult, q.half, q.shift, q.zr);
        if (!q.table.empty()) r = q.table_t.index_select(0, (r + 128).flatten()).view(r.sizes());
        v[i] = r;
        break;
      }
    }
  }
  return v;
}

std::vector<std::uint8_t> export_model(const QuantModel& m) {
  pp::ModelWriter w;
  std::vector<std::uint16_t> tid(m.f.nodes.size(), 0xFFFF);
  for (size_t i = 0; i < m.f.nodes.size(); ++i) {
    const Node& n = m.f.nodes[i];
    tid[i] = w.add_tensor({n.height, n.width, n.channels}, m.q[i].q);
  }
  w.set_head(kRegMax, kClasses);
  for (size_t i = 0; i < m.f.nodes.size(); ++i) {
    const Node& n = m.f.nodes[i];
    const QNode& qn = m.q[i];
    auto in = [&](size_t k) { return tid[z(n.inputs[k])]; };
    switch (n.op) {
      case NodeOp::kInput:
        w.set_input(tid[i]);
        break;
      case NodeOp::kSplit:
        if (n.split_part == 0) {
          const std::array<std::uint16_t, 2> outs{tid[i], tid[i + 1]};
          w.add_split(in(0), outs);
        }
        break;
      case NodeOp::kUpsample:
        w.add_upsample(in(0), tid[i], 2);
        break;
      case NodeOp::kMaxPool:
        w.add_max_pool(in(0), tid[i], 5, 1, 2);
        break;
      case NodeOp::kConcat: {
        std::vector<std::uint16_t> ins;
        for (size_t k = 0; k < n.inputs.size(); ++k)
          ins.push_back(in(k));
        w.add_concat(ins, tid[i], qn.concat_rq);
        break;
      }
      case NodeOp::kAdd:
        w.add_add(in(0), in(1), tid[i], qn.add_ma, qn.add_mb, qn.add_shift, qn.q.zero_point, {});
        break;
      case NodeOp::kConv: {
        const FoldedConv& c = m.f.convs[z(n.conv)];
        const QConv& q = qn.conv;
        w.add_conv(in(0), tid[i], c.kernel, c.stride, c.pad, q.weights, q.bias, q.requant, q.zr,
                   q.table.empty() ? std::span<const std::int8_t>()
                                   : std::span<const std::int8_t>(q.table));
        break;
      }
    }
  }
  for (const HeadOutput& h : m.f.head)
    w.add_level(tid[z(h.box_node)], tid[z(h.cls_node)], h.stride);
  return w.serialize();
}

}  // namespace parallax::detector

// ---- shared tool helpers (detector_tools.hpp) ----------------------------------------------

#include "firmware/perception/detection_decoder.hpp"
#include "tools/detector/detector_tools.hpp"

namespace parallax::detector {

torch::Tensor pixels_batch(const std::vector<Sample>& s, const std::vector<std::size_t>& idx,
                           int iw, int ih) {
  auto t = torch::empty({static_cast<int64_t>(idx.size()), 1, ih, iw}, torch::kUInt8);
  std::uint8_t* p = t.data_ptr<std::uint8_t>();
  const std::size_t n = static_cast<std::size_t>(iw) * static_cast<std::size_t>(ih);
  for (std::size_t i = 0; i < idx.size(); ++i)
    std::copy_n(s[idx[i]].pixels.data(), n, p + i * n);
  return t;
}

Targets targets_batch(const std::vector<Sample>& s, const std::vector<std::size_t>& idx) {
  std::size_t m = 0;
  for (std::size_t i : idx)
    m = std::max(m, s[i].boxes.size());
  const auto B = static_cast<int64_t>(idx.size());
  const auto M = static_cast<int64_t>(m);
  Targets t;
  t.boxes = torch::zeros({B, M, 4});
  t.labels = torch::zeros({B, M, 1}, torch::kLong);
  t.mask = torch::zeros({B, M, 1});
  auto ba = t.boxes.accessor<float, 3>();
  auto la = t.labels.accessor<int64_t, 3>();
  auto ma = t.mask.accessor<float, 3>();
  for (int64_t b = 0; b < B; ++b) {
    const auto& bx = s[idx[static_cast<std::size_t>(b)]].boxes;
    for (std::size_t j = 0; j < bx.size(); ++j) {
      const auto jj = static_cast<int64_t>(j);
      ba[b][jj][0] = bx[j].x0;
      ba[b][jj][1] = bx[j].y0;
      ba[b][jj][2] = bx[j].x1;
      ba[b][jj][3] = bx[j].y1;
      la[b][jj][0] = bx[j].cls;
      ma[b][jj][0] = 1.0F;
    }
  }
  return t;
}

perception::DecodeOptions map_decode_options() {
  perception::DecodeOptions o;
  o.score_threshold = 0.001F;
  return o;
}

void decode_float_heads(const std::vector<std::array<torch::Tensor, 2>>& heads, int b,
                        const DetectorConfig& cfg, const perception::DecodeOptions& opt,
                        perception::Detections& out) {
  std::vector<torch::Tensor> keep;
  std::vector<FloatLevel> lv;
  for (std::size_t l = 0; l < heads.size(); ++l) {
    auto bx = heads[l][0][b].permute({1, 2, 0}).to(torch::kFloat).contiguous();
    auto cl = heads[l][1][b].permute({1, 2, 0}).to(torch::kFloat).contiguous();
    keep.push_back(bx);
    keep.push_back(cl);
    lv.push_back({bx.data_ptr<float>(), cl.data_ptr<float>(), static_cast<int>(bx.size(0)),
                  static_cast<int>(bx.size(1)), kStrides[l]});
  }
  decode_float(lv, kRegMax, kClasses, cfg.input_width, cfg.input_height, opt, out);
}

bool EngineRunner::init(std::vector<std::uint8_t> bytes) {
  file = std::move(bytes);
  const perception::Status s = model.load(file);
  if (!s.ok()) {
    error = std::string("model load: ") + s.what();
    return false;
  }
  arena.assign(model.arena_bytes_required(), 0);
  const perception::Status e = engine.init(model, arena);
  if (!e.ok()) {
    error = std::string("engine init: ") + e.what();
    return false;
  }
  return true;
}

bool EngineRunner::run(const std::uint8_t* pixels, int w, int h, perception::KernelPath path) {
  const perception::Status s =
      engine.set_input(std::span<const std::uint8_t>(
                           pixels, static_cast<std::size_t>(w) * static_cast<std::size_t>(h)),
                       w, h, static_cast<std::size_t>(w));
  if (!s.ok()) {
    error = std::string("set_input: ") + s.what();
    return false;
  }
  return engine.invoke(path);
}

std::size_t head_mismatches(const EngineRunner& e, const QuantModel& q,
                            const std::vector<torch::Tensor>& vals, int b) {
  std::size_t bad = 0;
  for (std::size_t l = 0; l < q.f.head.size(); ++l) {
    const perception::HeadLevel h = e.engine.head_level(l);
    const std::array<std::pair<const perception::TensorView*, int>, 2> parts{
        std::pair{&h.box, q.f.head[l].box_node}, std::pair{&h.cls, q.f.head[l].cls_node}};
    for (const auto& [view, node] : parts) {
      auto t = vals[static_cast<std::size_t>(node)][b].permute({1, 2, 0}).contiguous();
      const int64_t* p = t.data_ptr<int64_t>();
      const std::size_t n = view->shape.elements();
      if (static_cast<std::size_t>(t.numel()) != n) return n + 1;
      for (std::size_t i = 0; i < n; ++i)
        bad += (view->data[i] != p[i]) ? 1 : 0;
    }
  }
  return bad;
}

}  // namespace parallax::detector
