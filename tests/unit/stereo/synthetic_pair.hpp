// Synthetic stereo pairs for the firmware-only tests: a smooth random texture (bilinear
// interpolation of a seeded random grid) seen at a known, possibly sub-pixel disparity.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace parallax::perception::test {

class Texture {
 public:
  explicit Texture(std::uint32_t seed, int cells_x = 400, int cells_y = 200, double cell_px = 2.0)
      : nx_(cells_x),
        ny_(cells_y),
        cell_(cell_px),
        grid_(static_cast<std::size_t>(cells_x * cells_y)) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(20.0, 235.0);
    for (auto& g : grid_)
      g = u(rng);
  }
  // Grey value at continuous image position (x, y) (wraps around the grid).
  [[nodiscard]] double at(double x, double y) const {
    const double gx = x / cell_;
    const double gy = y / cell_;
    const double fx = std::floor(gx);
    const double fy = std::floor(gy);
    const double ax = gx - fx;
    const double ay = gy - fy;
    auto g = [&](long i, long j) {
      const long ii = ((i % nx_) + nx_) % nx_;
      const long jj = ((j % ny_) + ny_) % ny_;
      return grid_[static_cast<std::size_t>(jj * nx_ + ii)];
    };
    const long i = static_cast<long>(fx);
    const long j = static_cast<long>(fy);
    return (1 - ax) * (1 - ay) * g(i, j) + ax * (1 - ay) * g(i + 1, j) +
           (1 - ax) * ay * g(i, j + 1) + ax * ay * g(i + 1, j + 1);
  }

 private:
  long nx_, ny_;
  double cell_;
  std::vector<double> grid_;
};

inline std::uint8_t grey(double v) {
  return static_cast<std::uint8_t>(std::lround(std::fmin(255.0, std::fmax(0.0, v))));
}

// A w×h pair: the right image sees texture point (x + d, y) at pixel (x, y) — i.e. left
// pixel u appears at u − d in the right image — with d = disparity(x, y) of the left pixel.
// For a constant disparity that is exact; `disparity` may vary per left pixel.
template <typename DisparityFn>
void make_pair(const Texture& t, int w, int h, DisparityFn disparity,
               std::vector<std::uint8_t>& left, std::vector<std::uint8_t>& right) {
  left.assign(static_cast<std::size_t>(w * h), 0);
  right.assign(static_cast<std::size_t>(w * h), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      left[static_cast<std::size_t>(y * w + x)] = grey(t.at(x + 100.0, y));
    }
  }
  // Right pixel xr sees the surface point whose left column xl satisfies xl − d(xl) = xr;
  // with piecewise-constant disparities choose the nearest (largest d) layer covering xr.
  for (int y = 0; y < h; ++y) {
    for (int xr = 0; xr < w; ++xr) {
      double best_d = -1.0;
      for (int xl = xr; xl < w && xl <= xr + 130; ++xl) {
        const double d = disparity(xl, y);
        if (std::fabs((xl - d) - xr) <= 0.5 && d > best_d) best_d = d;
      }
      if (best_d < 0.0) best_d = disparity(xr, y);
      right[static_cast<std::size_t>(y * w + xr)] = grey(t.at(xr + best_d + 100.0, y));
    }
  }
}

}  // namespace parallax::perception::test
