// Random worlds: 200 seeds all feasible and deterministic; options honoured; bad specs
// refused with a message.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/random_world.hpp"
#include "sim_hal/world/validate.hpp"
#include "sim_hal/world/world_compare.hpp"
#include "sim_hal/world/world_json.hpp"

namespace parallax::sim {
namespace {

TEST(RandomWorld, TwoHundredSeedsAreFeasibleAndDeterministic) {
  const auto t0 = std::chrono::steady_clock::now();
  std::set<std::string> distinct;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const std::string spec = "random:" + std::to_string(seed);
    const LoadResult a = make_world(spec);
    ASSERT_TRUE(a.ok()) << spec << ": " << a.error;
    const LoadResult b = make_world(spec);
    ASSERT_TRUE(b.ok());
    ASSERT_EQ(first_difference(*a.world, *b.world), "") << spec;
    EXPECT_EQ(a.world->obstacles.size(), 8u);
    EXPECT_EQ(a.world->seed, seed);
    // Independently re-validated (make_world validated it already).
    const Validation v = validate_world(*a.world);
    ASSERT_TRUE(v.ok) << spec << ": " << v.error;
    // The first obstacle stands on the start-to-goal line, so the robot must turn.
    const Eigen::Vector2d start(a.world->start.x_m, a.world->start.y_m);
    EXPECT_GT(v.plan.length_m, (a.world->goal_m - start).norm() + 1e-3) << spec;
    distinct.insert(a.world->name + std::to_string(a.world->obstacles[0].position_m.x()));
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("200 random worlds generated twice and validated three times in %.2f s\n", s);
  EXPECT_EQ(distinct.size(), 200u);  // different seeds, different worlds
}

// FNV-1a of the world file: a fingerprint of everything the generator decides.
std::uint64_t fingerprint(const World& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : world_to_json(w))
    h = (h ^ c) * 0x100000001b3ull;
  return h;
}

TEST(RandomWorld, SeedsGiveTheSameWorldsAsWhenThisTestWasWritten) {
  // Same spec, same world, across builds and machines (rng.hpp defines every draw; sin,
  // cos and atan2 come from libm, which could differ by an ulp on another C library). If
  // the generator is changed on purpose, old seeds name new worlds: update these values
  // and say so, since recorded experiments refer to worlds by spec.
  const LoadResult a = make_world("random:42");
  const LoadResult b = make_world("random:7,size=8x8,obstacles=12,moving=2");
  ASSERT_TRUE(a.ok() && b.ok());
  std::printf("fingerprints: %#llx %#llx\n", static_cast<unsigned long long>(fingerprint(*a.world)),
              static_cast<unsigned long long>(fingerprint(*b.world)));
  EXPECT_EQ(fingerprint(*a.world), 0x926a853b232adbeeull);
  EXPECT_EQ(fingerprint(*b.world), 0xa3b64b5289e9792dull);
}

TEST(RandomWorld, OptionsAreHonoured) {
  const LoadResult r = make_world("random:42,size=8x9,obstacles=12,moving=2");
  ASSERT_TRUE(r.ok()) << r.error;
  const World& w = *r.world;
  EXPECT_EQ(w.size_x_m, 8.0);
  EXPECT_EQ(w.size_y_m, 9.0);
  EXPECT_EQ(w.obstacles.size(), 12u);
  int walkers = 0;
  for (const Obstacle& o : w.obstacles) {
    if (!o.moving()) continue;
    ++walkers;
    EXPECT_EQ(o.kind, ObstacleKind::kPerson);
    EXPECT_GE(o.speed_m_s, 0.3);
    EXPECT_LE(o.speed_m_s, 1.2);
    EXPECT_EQ(o.position_m, o.waypoints_m[0]);
  }
  EXPECT_EQ(walkers, 2);
  EXPECT_EQ(w.name, "random:42,size=8x9,obstacles=12,moving=2");
}

TEST(RandomWorld, MostObstaclesArePersons) {
  int persons = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const LoadResult r = make_world("random:" + std::to_string(seed));
    ASSERT_TRUE(r.ok());
    for (const Obstacle& o : r.world->obstacles) {
      persons += o.kind == ObstacleKind::kPerson;
      ++total;
    }
  }
  EXPECT_GT(persons, total / 2);
  EXPECT_LT(persons, total);  // but boxes and pillars too
}

TEST(RandomWorld, WalkersWithManySeedsAreFeasible) {
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const std::string spec = "random:" + std::to_string(seed) + ",size=8x8,obstacles=12,moving=3";
    const LoadResult r = make_world(spec);
    ASSERT_TRUE(r.ok()) << spec << ": " << r.error;
  }
}

TEST(RandomWorld, SpecParsing) {
  const RandomSpec ok = parse_random_spec("random:7,moving=1,size=10x6.5,obstacles=3");
  ASSERT_TRUE(ok.options) << ok.error;
  EXPECT_EQ(ok.options->seed, 7u);
  EXPECT_EQ(ok.options->size_x_m, 10.0);
  EXPECT_EQ(ok.options->size_y_m, 6.5);
  EXPECT_EQ(ok.options->obstacles, 3);
  EXPECT_EQ(ok.options->moving, 1);
  const auto defaults = parse_random_spec("random:1").options;
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->size_x_m, 6.0);
  EXPECT_EQ(defaults->obstacles, 8);
  EXPECT_EQ(defaults->moving, 0);
}

TEST(RandomWorld, BadSpecsAreRefusedWithAMessage) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"random:", "random:: seed must be a non-negative integer, got \"\""},
      {"random:-3", "random:-3: seed must be a non-negative integer, got \"-3\""},
      {"random:1,size=8", "random:1,size=8: size must be WxH in metres, e.g. size=8x8, got \"8\""},
      {"random:1,size=1x8", "random:1,size=1x8: size must be 2..30 m on each side"},
      {"random:1,obstacles=x", "random:1,obstacles=x: obstacles must be an integer, got \"x\""},
      {"random:1,obstacles=3,moving=4",
       "random:1,obstacles=3,moving=4: moving must be 0..obstacles (walkers count among the "
       "obstacles)"},
      {"random:1,colour=red",
       "random:1,colour=red: unknown option \"colour\" (expected size=WxH, obstacles=N, moving=M, "
       "walkers=blind|reactive, walks=apart|cross)"},
  };
  for (const auto& [spec, error] : cases) {
    const LoadResult r = make_world(spec);
    EXPECT_FALSE(r.ok()) << spec;
    EXPECT_EQ(r.error, error);
  }
}

TEST(RandomWorld, ImpossibleDensityGivesUpWithAMessage) {
  const LoadResult r = make_world("random:1,size=2x2,obstacles=40");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("no feasible world in 100 attempts"), std::string::npos) << r.error;
}

TEST(RandomWorld, UnknownSpecIsRefused) {
  const LoadResult r = make_world("paper5x5");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("unknown world \"paper5x5\""), std::string::npos) << r.error;
}

}  // namespace
}  // namespace parallax::sim
