#include "tools/dqn/observation_gap.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::dqn {
namespace {

constexpr std::array<double, 7> kEdges{0.0, 0.25, 0.5, 1.0, 2.0, 3.5, 5.0};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

ObservationGap measure_gap(const std::vector<sim::World>& worlds, Controller& c,
                           const EnvConfig& cfg_in, std::uint64_t seed,
                           const SourceFactory& make_source) {
  EnvConfig cfg = cfg_in;
  cfg.track_clearance = true;
  AnalyticObsConfig exact = cfg.obs;
  exact.disparity_noise_px = 0.0;
  exact.dropout = 0.0;
  exact.wall_dropout = 0.0;
  exact.half_occlusion = false;  // the truth sees the whole left strip
  const double free_m = cfg.state.max_range_m;
  const std::size_t nb = kEdges.size();  // kEdges.size() − 1 distance buckets + "free"
  std::vector<std::vector<double>> err(nb);
  std::vector<GapBucket> b(nb);
  for (std::size_t k = 0; k + 1 < nb; ++k) {
    b[k].lo_m = kEdges[k];
    b[k].hi_m = kEdges[k + 1];
  }
  b[nb - 1].lo_m = b[nb - 1].hi_m = free_m;
  ObservationGap gap;
  for (std::size_t i = 0; i < worlds.size(); ++i) {
    NavEnv env(worlds[i], cfg, seed + i, make_source ? make_source() : nullptr);
    AnalyticObservation truth(cfg.robot, cfg.state, exact, cfg.dynamic);
    env.reset();
    truth.reset(worlds[i], seed + i);
    while (!env.done()) {
      const auto& p = env.pose();
      const auto t = truth.observe(env.world(), {p.x_m, p.y_m, p.yaw_rad}, env.time_s()).nearest_m;
      const auto& r = env.camera_sectors().nearest_m;
      for (std::size_t s = 0; s < t.size(); ++s) {
        if (t[s] >= free_m) {
          ++b[nb - 1].readings;
          b[nb - 1].phantom += r[s] < free_m ? 1 : 0;
          continue;
        }
        std::size_t k = 0;
        while (k + 2 < nb && t[s] >= kEdges[k + 1])
          ++k;
        ++b[k].readings;
        ++b[k].readings_by_sector[s];
        if (r[s] >= free_m || r[s] >= 1.5 * t[s]) {
          ++b[k].missed;
          ++b[k].missed_by_sector[s];
        } else {
          err[k].push_back((r[s] - t[s]) / t[s]);
        }
      }
      ++gap.steps;
      env.step_velocity(c.act(env));
    }
  }
  for (std::size_t k = 0; k + 1 < nb; ++k) {
    if (err[k].empty()) continue;
    std::vector<double> a = err[k];
    for (double& x : a)
      x = std::abs(x);
    double sum = 0.0;
    for (double x : err[k])
      sum += x;
    b[k].rel_err_median = quantile(err[k], 0.5);
    b[k].rel_err_p95 = quantile(a, 0.95);
    b[k].rel_err_mean = sum / static_cast<double>(err[k].size());
  }
  gap.buckets = std::move(b);
  return gap;
}

}  // namespace parallax::dqn
