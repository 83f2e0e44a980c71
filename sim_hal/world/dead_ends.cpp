#include "sim_hal/world/dead_ends.hpp"

#include <algorithm>
#include <limits>
#include <queue>

#include "sim_hal/world/occupancy_grid.hpp"

namespace parallax::sim {
namespace {

constexpr double kUnreached = -std::numeric_limits<double>::infinity();

template <typename F>
void for_neighbours(const OccupancyGrid& g, const Cell& c, F&& f) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Cell nb{c.ix + dx, c.iy + dy};
      if ((dx != 0 || dy != 0) && !g.blocked(nb)) f(nb);
    }
  }
}

Cell cell_at(const OccupancyGrid& g, std::size_t i) {
  const auto nx = static_cast<std::size_t>(g.nx());
  return {static_cast<int>(i % nx), static_cast<int>(i / nx)};
}

// best[i]: over grid paths from cell i to the goal, the highest lowest progress.
std::vector<double> bottleneck_to_goal(const OccupancyGrid& g, const Cell& goal,
                                       const std::vector<double>& progress) {
  std::vector<double> best(progress.size(), kUnreached);
  if (g.blocked(goal)) return best;
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry> open;  // highest bottleneck first
  best[g.index(goal)] = progress[g.index(goal)];
  open.emplace(best[g.index(goal)], g.index(goal));
  while (!open.empty()) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in the lambda.
    const double b = open.top().first;
    const std::size_t i = open.top().second;
    open.pop();
    if (b < best[i]) continue;
    for_neighbours(g, cell_at(g, i), [&](const Cell& nb) {
      const std::size_t j = g.index(nb);
      const double cand = std::min(b, progress[j]);
      if (cand > best[j]) {
        best[j] = cand;
        open.emplace(cand, j);
      }
    });
  }
  return best;
}

}  // namespace

DeadEnds find_dead_ends(const World& w, double min_retreat_m, const PlannerOptions& options) {
  const OccupancyGrid g(robot_level_footprints(w, options.t_s, options.robot, options.movers),
                        w.size_x_m, w.size_y_m, options.cell_m, options.robot.radius_m);
  const Eigen::Vector2d start(w.start.x_m, w.start.y_m);
  const Eigen::Vector2d axis = (w.goal_m - start).normalized();
  const std::size_t n = static_cast<std::size_t>(g.nx()) * static_cast<std::size_t>(g.ny());
  std::vector<double> progress(n);
  // Capped at the goal's: cells beyond the goal are not behind it.
  const double goal_progress = (w.goal_m - start).dot(axis);
  for (std::size_t i = 0; i < n; ++i)
    progress[i] = std::min((g.centre_m(cell_at(g, i)) - start).dot(axis), goal_progress);
  const std::vector<double> best = bottleneck_to_goal(g, g.cell_of(w.goal_m), progress);
  DeadEnds out;
  std::vector<std::uint8_t> deep(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (best[i] == kUnreached) continue;
    const double retreat = progress[i] - best[i];
    out.max_retreat_m = std::max(out.max_retreat_m, retreat);
    deep[i] = retreat >= min_retreat_m ? 1 : 0;
  }
  // Connected regions of deep cells, each one dead end.
  for (std::size_t i = 0; i < n; ++i) {
    if (deep[i] != 1) continue;
    DeadEnd d;
    std::vector<std::size_t> stack{i};
    deep[i] = 2;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      ++d.cells;
      const double retreat = progress[k] - best[k];
      if (retreat > d.retreat_m) {
        d.retreat_m = retreat;
        d.deepest_m = g.centre_m(cell_at(g, k));
      }
      for_neighbours(g, cell_at(g, k), [&](const Cell& nb) {
        const std::size_t j = g.index(nb);
        if (deep[j] == 1) {
          deep[j] = 2;
          stack.push_back(j);
        }
      });
    }
    out.pockets.push_back(d);
  }
  return out;
}

}  // namespace parallax::sim
