#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim::test {

World empty_room(double size_x_m, double size_y_m, double wall_h_m, std::uint64_t seed) {
  World w;
  w.name = "test";
  w.size_x_m = size_x_m;
  w.size_y_m = size_y_m;
  w.wall_height_m = wall_h_m;
  w.seed = seed;
  return w;
}

Part cylinder(const char* name, double x_m, double y_m, double r_m, double z0_m, double z1_m,
              Rgb colour, Texture t) {
  Part p;
  p.shape = Part::Shape::kCylinder;
  p.name = name;
  p.centre_m = {x_m, y_m};
  p.radius_m = r_m;
  p.z_min_m = z0_m;
  p.z_max_m = z1_m;
  p.colour = colour;
  p.texture = t;
  return p;
}

Part box(const char* name, double x_m, double y_m, double hx_m, double hy_m, double yaw_rad,
         double z0_m, double z1_m, Rgb colour, Texture t) {
  Part p;
  p.shape = Part::Shape::kBox;
  p.name = name;
  p.centre_m = {x_m, y_m};
  p.half_extent_m = {hx_m, hy_m};
  p.yaw_rad = yaw_rad;
  p.z_min_m = z0_m;
  p.z_max_m = z1_m;
  p.colour = colour;
  p.texture = t;
  return p;
}

Obstacle person(int id, double x_m, double y_m, double yaw_rad, Rgb shirt, Rgb trousers) {
  const Rgb skin{224, 172, 140};
  const Rgb hair{50, 35, 25};
  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kPerson;
  o.position_m = {x_m, y_m};
  o.yaw_rad = yaw_rad;
  o.parts = {
      cylinder("leg_l", 0.0, 0.1, 0.065, 0.0, 0.82, trousers, Texture::kCloth),
      cylinder("leg_r", 0.0, -0.1, 0.065, 0.0, 0.82, trousers, Texture::kCloth),
      box("hips", 0.0, 0.0, 0.1, 0.17, 0.0, 0.78, 0.92, trousers, Texture::kCloth),
      box("torso", 0.0, 0.0, 0.11, 0.19, 0.0, 0.92, 1.45, shirt, Texture::kStripes),
      cylinder("arm_l", 0.0, 0.25, 0.045, 0.84, 1.43, shirt, Texture::kCloth),
      cylinder("arm_r", 0.0, -0.25, 0.045, 0.84, 1.43, shirt, Texture::kCloth),
      cylinder("neck", 0.0, 0.0, 0.05, 1.45, 1.53, skin, Texture::kPlain),
      cylinder("head", 0.01, 0.0, 0.1, 1.53, 1.74, skin, Texture::kPlain),
      cylinder("hair", -0.01, 0.0, 0.105, 1.7, 1.78, hair, Texture::kNoise),
  };
  return o;
}

Obstacle crate(int id, double x_m, double y_m, double yaw_rad, double hx_m, double hy_m,
               double height_m) {
  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kBox;
  o.position_m = {x_m, y_m};
  o.yaw_rad = yaw_rad;
  o.parts = {
      box("body", 0.0, 0.0, hx_m, hy_m, 0.0, 0.0, height_m, {176, 134, 80}, Texture::kNoise)};
  return o;
}

Obstacle pillar(int id, double x_m, double y_m, double r_m, double height_m) {
  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kPillar;
  o.position_m = {x_m, y_m};
  o.parts = {cylinder("shaft", 0.0, 0.0, r_m, 0.0, height_m, {200, 200, 205}, Texture::kChecker)};
  return o;
}

namespace {

// A pile of boxes: 6 parts.
Obstacle box_pile(int id, double x_m, double y_m, double yaw_rad) {
  Obstacle o = crate(id, x_m, y_m, yaw_rad, 0.3, 0.25, 0.4);
  o.parts.push_back(
      box("b2", 0.05, 0.02, 0.22, 0.2, 0.2, 0.4, 0.7, {120, 90, 60}, Texture::kPlain));
  o.parts.push_back(
      box("b3", -0.02, 0.0, 0.15, 0.15, -0.3, 0.7, 0.95, {210, 190, 150}, Texture::kChecker));
  o.parts.push_back(
      box("b4", 0.45, -0.1, 0.12, 0.12, 0.5, 0.0, 0.3, {90, 110, 140}, Texture::kStripes));
  o.parts.push_back(cylinder("tube", -0.4, 0.2, 0.08, 0.0, 0.6, {60, 140, 80}, Texture::kNoise));
  o.parts.push_back(
      box("lid", 0.45, -0.1, 0.14, 0.14, 0.5, 0.3, 0.34, {40, 40, 40}, Texture::kPlain));
  return o;
}

// A pillar with a base and a capital: 6 parts.
Obstacle fancy_pillar(int id, double x_m, double y_m) {
  Obstacle o = pillar(id, x_m, y_m, 0.15, 2.0);
  o.parts.push_back(
      box("base", 0.0, 0.0, 0.22, 0.22, 0.0, 0.0, 0.12, {150, 150, 150}, Texture::kNoise));
  o.parts.push_back(
      cylinder("ring1", 0.0, 0.0, 0.18, 0.12, 0.18, {110, 110, 115}, Texture::kPlain));
  o.parts.push_back(cylinder("ring2", 0.0, 0.0, 0.17, 0.9, 0.95, {90, 90, 95}, Texture::kPlain));
  o.parts.push_back(cylinder("ring3", 0.0, 0.0, 0.18, 1.8, 1.86, {110, 110, 115}, Texture::kPlain));
  o.parts.push_back(
      box("capital", 0.0, 0.0, 0.24, 0.24, 0.0, 1.86, 2.0, {170, 170, 170}, Texture::kNoise));
  return o;
}

}  // namespace

World busy_room(std::uint64_t seed) {
  World w = empty_room(6.0, 6.0, 1.0, seed);
  w.name = "busy";
  w.start = {0.5, 0.5, 0.785};
  w.obstacles = {
      person(1, 2.0, 1.6, 2.5, {180, 40, 40}, {40, 50, 90}),
      person(2, 3.1, 2.9, -1.0, {40, 150, 60}, {60, 60, 60}),
      person(3, 1.4, 3.4, 0.3, {230, 210, 60}, {30, 30, 40}),
      person(4, 4.2, 2.0, 3.0, {60, 80, 200}, {110, 90, 70}),
      box_pile(5, 2.6, 0.9, 0.3),
      box_pile(6, 0.9, 2.4, -0.4),
      fancy_pillar(7, 3.6, 4.2),
      fancy_pillar(8, 4.6, 3.3),
  };
  return w;
}

World demo_room(std::uint64_t seed) {
  World w = empty_room(6.0, 6.0, 1.0, seed);
  w.name = "demo";
  w.start = {0.4, 3.0, 0.0};
  w.obstacles = {
      person(1, 3.7, 2.2, 3.14, {190, 40, 40}, {40, 50, 100}),
      person(2, 5.0, 3.5, 2.6, {60, 160, 70}, {70, 70, 70}),
      person(3, 4.1, 4.3, -2.8, {230, 220, 80}, {30, 30, 40}),
      crate(4, 2.2, 3.1, 0.4, 0.3, 0.25, 0.5),
      pillar(5, 5.1, 1.4, 0.2, 2.5),
  };
  return w;
}

}  // namespace parallax::sim::test
