// Grid traversal of one ray (Amanatides & Woo's DDA): every cell a segment passes through,
// in order, 4-connected, each with the segment parameter t ∈ [0, 1] at which the segment
// enters it. Exact for any direction (no step-size error, no cell skipped at a corner).
//
// Coordinates are continuous cell units: cell (i, j) spans [i, i+1) × [j, j+1). The walk
// stops at the end cell, when it leaves [0, side)², or after max_steps cells, whichever
// comes first, so its work is bounded by the caller.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace parallax::mapping {

// Calls visit(i, j, t_enter, is_end) for each cell of the segment (x0, y0) → (x1, y1)
// inside [0, side)²; is_end is true for the cell that holds (x1, y1). visit returns false
// to stop early. Returns the number of cells visited. Non-finite input visits nothing.
template <class Visit>
int traverse_ray(double x0, double y0, double x1, double y1, int side, int max_steps,
                 Visit&& visit) {
  if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1))) return 0;
  // Cell indices far outside int range cannot be walked; callers keep segments short.
  const double lim = 1.0e8;
  if (std::fabs(x0) > lim || std::fabs(y0) > lim || std::fabs(x1) > lim || std::fabs(y1) > lim)
    return 0;
  int i = static_cast<int>(std::floor(x0));
  int j = static_cast<int>(std::floor(y0));
  const int i_end = static_cast<int>(std::floor(x1));
  const int j_end = static_cast<int>(std::floor(y1));
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  const int step_i = dx > 0.0 ? 1 : -1;
  const int step_j = dy > 0.0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double t_delta_x = dx != 0.0 ? 1.0 / std::fabs(dx) : kInf;
  const double t_delta_y = dy != 0.0 ? 1.0 / std::fabs(dy) : kInf;
  double t_max_x = dx > 0.0   ? (static_cast<double>(i) + 1.0 - x0) / dx
                   : dx < 0.0 ? (x0 - static_cast<double>(i)) / -dx
                              : kInf;
  double t_max_y = dy > 0.0   ? (static_cast<double>(j) + 1.0 - y0) / dy
                   : dy < 0.0 ? (y0 - static_cast<double>(j)) / -dy
                              : kInf;
  // The exact number of cells between start and end cell (4-connected), bounded.
  const long long cells = static_cast<long long>(std::abs(static_cast<long long>(i_end) - i)) +
                          std::abs(static_cast<long long>(j_end) - j) + 1;
  const int n = static_cast<int>(std::min<long long>(cells, std::max(max_steps, 0)));
  double t = 0.0;
  int visited = 0;
  for (int k = 0; k < n; ++k) {
    if (i < 0 || j < 0 || i >= side || j >= side) break;
    const bool is_end = (i == i_end && j == j_end) || k == static_cast<int>(cells) - 1;
    ++visited;
    if (!visit(i, j, t, is_end) || is_end) break;
    if (t_max_x < t_max_y) {
      t = t_max_x;
      t_max_x += t_delta_x;
      i += step_i;
    } else {
      t = t_max_y;
      t_max_y += t_delta_y;
      j += step_j;
    }
  }
  return visited;
}

}  // namespace parallax::mapping
