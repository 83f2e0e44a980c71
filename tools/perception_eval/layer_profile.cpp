#include "tools/perception_eval/layer_profile.hpp"

#include <algorithm>
#include <chrono>

namespace parallax::perception_eval {

namespace pp = parallax::perception;

std::vector<OpTime> time_by_op(pp::Engine& engine, const pp::Model& model,
                               std::span<const std::uint8_t> input, int width, int height,
                               int reps) {
  const std::size_t n = model.layer_count();
  std::vector<double> best_ref(n, 1e30);
  std::vector<double> best_opt(n, 1e30);
  for (int r = 0; r < std::max(reps, 1); ++r) {
    for (const pp::KernelPath path : {pp::KernelPath::kReference, pp::KernelPath::kOptimised}) {
      std::vector<double>& best = path == pp::KernelPath::kReference ? best_ref : best_opt;
      (void)engine.set_input(input, width, height, width);
      for (std::size_t i = 0; i < n; ++i) {  // in order: each layer reads its predecessors
        const auto t0 = std::chrono::steady_clock::now();
        engine.run_layer(i, path);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        best[i] = std::min(best[i], ms);
      }
    }
  }
  std::vector<OpTime> out;
  for (std::size_t i = 0; i < n; ++i) {
    const pp::LayerInfo& l = model.layer(i);
    std::string op = pp::op_name(l.op);
    if (l.op == pp::Op::kConv2d) op += l.kernel == 3 ? (l.stride == 2 ? " 3x3/2" : " 3x3") : " 1x1";
    auto it = std::find_if(out.begin(), out.end(), [&](const OpTime& t) { return t.op == op; });
    if (it == out.end()) it = out.insert(out.end(), OpTime{op});
    ++it->layers;
    it->ref_ms += best_ref[i];
    it->opt_ms += best_opt[i];
  }
  std::sort(out.begin(), out.end(),
            [](const OpTime& a, const OpTime& b) { return a.opt_ms > b.opt_ms; });
  return out;
}

}  // namespace parallax::perception_eval
