#include "sim_hal/world/obstacles.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "sim_hal/world/rng.hpp"

namespace parallax::sim {
namespace {

// Palettes chosen to look like ordinary clothes and rooms; each pick is jittered a little
// so two persons with the same palette entry still differ.
constexpr std::array<Rgb, 11> kShirts{{{200, 40, 40},
                                       {30, 50, 120},
                                       {40, 130, 70},
                                       {230, 190, 40},
                                       {230, 230, 225},
                                       {35, 35, 35},
                                       {230, 120, 30},
                                       {110, 50, 140},
                                       {30, 140, 150},
                                       {230, 130, 160},
                                       {130, 130, 130}}};
constexpr std::array<Rgb, 6> kTrousers{
    {{50, 70, 120}, {35, 35, 40}, {170, 150, 100}, {100, 100, 105}, {100, 70, 45}, {25, 40, 80}}};
constexpr std::array<Rgb, 5> kSkin{
    {{255, 220, 185}, {235, 190, 150}, {200, 150, 110}, {160, 110, 75}, {110, 75, 50}}};
constexpr std::array<Rgb, 4> kBoxes{
    {{180, 140, 90}, {150, 110, 60}, {40, 90, 170}, {120, 120, 120}}};
constexpr std::array<Texture, 4> kBoxTextures{
    {Texture::kNoise, Texture::kStripes, Texture::kChecker, Texture::kNoise}};
constexpr std::array<Rgb, 3> kPillars{{{170, 170, 165}, {225, 225, 220}, {150, 60, 50}}};
constexpr std::array<Texture, 4> kShirtTextures{
    {Texture::kStripes, Texture::kChecker, Texture::kCloth, Texture::kNoise}};

template <std::size_t N>
Rgb pick(Rng& rng, const std::array<Rgb, N>& palette, int jitter) {
  Rgb c = palette[rng.below(N)];
  auto j = [&](std::uint8_t v) {
    const double x = v + rng.uniform(-jitter, jitter);
    return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
  };
  return {j(c.r), j(c.g), j(c.b)};
}

Part cylinder(const char* name, Eigen::Vector2d centre_m, double radius_m, double z_min_m,
              double z_max_m, Rgb colour, Texture texture) {
  Part p;
  p.shape = Part::Shape::kCylinder;
  p.name = name;
  p.centre_m = centre_m;
  p.radius_m = radius_m;
  p.z_min_m = z_min_m;
  p.z_max_m = z_max_m;
  p.colour = colour;
  p.texture = texture;
  return p;
}

}  // namespace

Obstacle make_person(int id, const Eigen::Vector2d& position_m, double yaw_rad,
                     std::uint64_t style_seed) {
  Rng rng(Rng::mix(style_seed, 0x5045'5253'4f4eull));  // "PERSON"
  // Proportions are fractions of the height H, from ordinary anthropometry: legs to the
  // hip at 0.47 H, shoulders at 0.82 H, head from 0.87 H to H.
  const double h = rng.uniform(1.55, 1.90);
  const double leg_r = rng.uniform(0.055, 0.075);
  const double hip_half = rng.uniform(0.085, 0.11);
  const double torso_hx = rng.uniform(0.10, 0.13);  // chest depth / 2
  const double torso_hy = rng.uniform(0.16, 0.21);  // shoulder width / 2
  const double arm_r = rng.uniform(0.035, 0.045);
  const double head_r = rng.uniform(0.085, 0.10);
  const Rgb shirt = pick(rng, kShirts, 15);
  const Rgb trousers = pick(rng, kTrousers, 12);
  const Rgb skin = pick(rng, kSkin, 8);
  const Texture shirt_tex = kShirtTextures[rng.below(kShirtTextures.size())];
  const bool long_sleeves = rng.chance(0.6);

  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kPerson;
  o.position_m = position_m;
  o.yaw_rad = yaw_rad;
  o.parts.push_back(
      cylinder("leg_l", {0.0, hip_half}, leg_r, 0.0, 0.47 * h, trousers, Texture::kCloth));
  o.parts.push_back(
      cylinder("leg_r", {0.0, -hip_half}, leg_r, 0.0, 0.47 * h, trousers, Texture::kCloth));
  Part torso;
  torso.shape = Part::Shape::kBox;
  torso.name = "torso";
  torso.half_extent_m = {torso_hx, torso_hy};
  torso.z_min_m = 0.47 * h;
  torso.z_max_m = 0.82 * h;
  torso.colour = shirt;
  torso.texture = shirt_tex;
  o.parts.push_back(torso);
  // Arms hang beside the torso from the shoulder to the wrist (about 0.45 H).
  const double arm_y = torso_hy + arm_r + 0.005;
  const Rgb arm_colour = long_sleeves ? shirt : skin;
  const Texture arm_tex = long_sleeves ? shirt_tex : Texture::kNoise;
  o.parts.push_back(
      cylinder("arm_l", {0.0, arm_y}, arm_r, 0.45 * h, 0.81 * h, arm_colour, arm_tex));
  o.parts.push_back(
      cylinder("arm_r", {0.0, -arm_y}, arm_r, 0.45 * h, 0.81 * h, arm_colour, arm_tex));
  o.parts.push_back(cylinder("head", {0.01, 0.0}, head_r, 0.87 * h, h, skin, Texture::kNoise));
  return o;
}

Obstacle make_walking_person(int id, const std::vector<Eigen::Vector2d>& waypoints_m,
                             double speed_m_s, std::uint64_t style_seed) {
  const Eigen::Vector2d p0 = waypoints_m.empty() ? Eigen::Vector2d(0, 0) : waypoints_m[0];
  double yaw = 0.0;
  if (waypoints_m.size() >= 2) {
    const Eigen::Vector2d d = waypoints_m[1] - waypoints_m[0];
    yaw = std::atan2(d.y(), d.x());
  }
  Obstacle o = make_person(id, p0, yaw, style_seed);
  o.waypoints_m = waypoints_m;
  o.speed_m_s = speed_m_s;
  return o;
}

Obstacle make_box(int id, const Eigen::Vector2d& position_m, double yaw_rad,
                  const Eigen::Vector2d& half_extent_m, double height_m, std::uint64_t style_seed) {
  Rng rng(Rng::mix(style_seed, 0x424f58ull));  // "BOX"
  const std::size_t style = rng.below(kBoxes.size());
  Part body;
  body.shape = Part::Shape::kBox;
  body.name = "body";
  body.half_extent_m = half_extent_m;
  body.z_min_m = 0.0;
  body.z_max_m = height_m;
  body.colour = kBoxes[style];
  body.texture = kBoxTextures[style];
  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kBox;
  o.position_m = position_m;
  o.yaw_rad = yaw_rad;
  o.parts.push_back(body);
  return o;
}

Obstacle make_pillar(int id, const Eigen::Vector2d& position_m, double radius_m, double height_m,
                     std::uint64_t style_seed) {
  Rng rng(Rng::mix(style_seed, 0x50494c4cull));  // "PILL"
  const Texture tex = rng.chance(0.7) ? Texture::kNoise : Texture::kStripes;
  Obstacle o;
  o.id = id;
  o.kind = ObstacleKind::kPillar;
  o.position_m = position_m;
  o.parts.push_back(
      cylinder("body", {0.0, 0.0}, radius_m, 0.0, height_m, pick(rng, kPillars, 10), tex));
  return o;
}

double bounding_radius_m(const Obstacle& o) {
  double r = 0.0;
  for (const Part& p : o.parts) {
    const double reach = p.shape == Part::Shape::kCylinder ? p.radius_m : p.half_extent_m.norm();
    r = std::max(r, p.centre_m.norm() + reach);
  }
  return r;
}

int next_obstacle_id(const World& w) {
  int id = 0;
  for (const Obstacle& o : w.obstacles)
    id = std::max(id, o.id);
  return id + 1;
}

}  // namespace parallax::sim
