#include "sim_hal/world/paper_arenas.hpp"

#include <cmath>
#include <vector>

#include "sim_hal/world/obstacles.hpp"

namespace parallax::sim {
namespace {

// An obstacle placed relative to the start-to-goal line: `u` is the fraction of the way
// from start to goal, `lateral_m` the offset to the left of that line. This keeps the
// intent ("between start and goal, a little off the line") visible in the table.
struct Slot {
  ObstacleKind kind;
  double u;
  double lateral_m;
  double yaw_rad;  // persons: the way they face; boxes: orientation
};

World build(const char* name, double size_x_m, double size_y_m, const Eigen::Vector2d& start_m,
            const Eigen::Vector2d& goal_m, const std::vector<Slot>& slots, std::uint64_t style_base,
            std::uint64_t seed) {
  World w;
  w.name = name;
  w.size_x_m = size_x_m;
  w.size_y_m = size_y_m;
  w.wall_height_m = 1.0;
  const Eigen::Vector2d d = goal_m - start_m;
  w.start = {start_m.x(), start_m.y(), std::atan2(d.y(), d.x())};
  w.goal_m = goal_m;
  w.goal_radius_m = 0.25;
  w.seed = seed;
  w.light_level = 1.0;
  const Eigen::Vector2d left = Eigen::Vector2d(-d.y(), d.x()).normalized();
  int boxes = 0;
  for (const Slot& s : slots) {
    const int id = next_obstacle_id(w);
    const Eigen::Vector2d p = start_m + s.u * d + s.lateral_m * left;
    const std::uint64_t style = style_base + static_cast<std::uint64_t>(id);
    switch (s.kind) {
      case ObstacleKind::kPerson:
        w.obstacles.push_back(make_person(id, p, s.yaw_rad, style));
        break;
      case ObstacleKind::kBox:
        // Two box sizes: a low wide crate and a taller narrow one.
        w.obstacles.push_back(boxes++ % 2 == 0
                                  ? make_box(id, p, s.yaw_rad, {0.35, 0.25}, 0.7, style)
                                  : make_box(id, p, s.yaw_rad, {0.25, 0.25}, 0.9, style));
        break;
      case ObstacleKind::kPillar:
        w.obstacles.push_back(make_pillar(id, p, 0.15, 2.5, style));
        break;
    }
  }
  return w;
}

constexpr ObstacleKind P = ObstacleKind::kPerson;
constexpr ObstacleKind B = ObstacleKind::kBox;
constexpr ObstacleKind C = ObstacleKind::kPillar;

}  // namespace

World paper6x6() {
  // The pillar and the box stand on the straight line, so the robot must turn; persons
  // flank it at 0.55–1.0 m. Every gap is wider than the robot, so several routes exist.
  const std::vector<Slot> slots{
      {P, 0.20, 0.65, -0.8}, {P, 0.28, -0.55, 2.2}, {C, 0.38, 0.05, 0.0}, {P, 0.50, -0.90, 1.6},
      {P, 0.55, 1.00, -2.5}, {B, 0.63, -0.05, 0.6}, {P, 0.75, 0.50, 0.3}, {P, 0.80, -0.75, -1.9},
  };
  return build("paper6x6", 6.0, 6.0, {0.5, 0.5}, {5.5, 5.5}, slots, 6000, 6);
}

World paper7x10() {
  const std::vector<Slot> slots{
      {P, 0.12, 0.60, -1.0},  {P, 0.18, -0.70, 2.8}, {B, 0.27, 0.05, 0.3},   {P, 0.35, 1.00, -2.2},
      {P, 0.40, -0.60, 0.9},  {C, 0.48, 0.20, 0.0},  {P, 0.55, -1.10, 2.0},  {P, 0.60, 0.90, -0.4},
      {B, 0.68, -0.20, -0.5}, {P, 0.76, 0.55, 1.3},  {P, 0.83, -0.80, -2.9}, {P, 0.90, 0.20, 0.1},
  };
  return build("paper7x10", 8.0, 11.0, {0.5, 0.5}, {7.5, 10.5}, slots, 7000, 7);
}

std::optional<World> paper_arena(const std::string& name) {
  if (name == "paper6x6") return paper6x6();
  if (name == "paper7x10") return paper7x10();
  return std::nullopt;
}

}  // namespace parallax::sim
