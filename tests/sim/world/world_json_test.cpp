// World files: exact round trips, defaults, and one field-naming error for every class of
// bad input (never a crash, never an exception).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/paper_arenas.hpp"
#include "sim_hal/world/world_compare.hpp"
#include "sim_hal/world/world_json.hpp"

namespace parallax::sim {
namespace {

using nlohmann::json;

// The smallest useful file: only required fields (and a box and a pillar).
const char* kBase = R"({
  "size_x_m": 6, "size_y_m": 6,
  "start": {"x_m": 0.5, "y_m": 0.5},
  "goal_m": [5.5, 5.5],
  "obstacles": [
    {"id": 1, "kind": "box", "position_m": [2, 2],
     "parts": [{"shape": "box", "half_extent_m": [0.3, 0.2], "z_max_m": 0.8}]},
    {"id": 2, "kind": "pillar", "position_m": [4, 3],
     "parts": [{"shape": "cylinder", "radius_m": 0.15, "z_max_m": 2.5}]}
  ]
})";

void expect_round_trip(const World& w) {
  const std::string text = world_to_json(w);
  const LoadResult r = world_from_json(text);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(first_difference(w, *r.world), "") << w.name;
  EXPECT_EQ(world_to_json(*r.world), text);
}

TEST(WorldJson, RoundTripOfThePaperArenasIsExact) {
  expect_round_trip(paper6x6());
  expect_round_trip(paper7x10());
}

TEST(WorldJson, RoundTripOfARandomWorldWithWalkersIsExact) {
  const LoadResult r = make_world("random:5,size=8x8,obstacles=10,moving=3");
  ASSERT_TRUE(r.ok()) << r.error;
  expect_round_trip(*r.world);
}

TEST(WorldJson, RoundTripKeepsAwkwardDoublesBitExact) {
  World w = paper6x6();
  w.start.yaw_rad = 0.1 + 0.2;  // 0.30000000000000004
  w.obstacles[0].parts[0].z_max_m = 1.0 / 3.0;
  w.seed = 0xFFFFFFFFFFFFFFFFull;
  expect_round_trip(w);
}

TEST(WorldJson, FileRoundTrip) {
  const std::string path = testing::TempDir() + "/parallax_world_round_trip.json";
  const World w = paper7x10();
  ASSERT_EQ(save_world_file(w, path), "");
  const LoadResult r = load_world_file(path);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(first_difference(w, *r.world), "");
  // make_world accepts the same file and validates it.
  const LoadResult m = make_world(path);
  ASSERT_TRUE(m.ok()) << m.error;
  std::filesystem::remove(path);
}

TEST(WorldJson, MissingOptionalFieldsTakeTheDocumentedDefaults) {
  const LoadResult r = world_from_json(kBase);
  ASSERT_TRUE(r.ok()) << r.error;
  const World& w = *r.world;
  EXPECT_EQ(w.name, "");
  EXPECT_EQ(w.wall_height_m, 1.0);
  EXPECT_EQ(w.start.yaw_rad, 0.0);
  EXPECT_EQ(w.goal_radius_m, 0.25);
  EXPECT_EQ(w.seed, 0u);
  EXPECT_EQ(w.light_level, 1.0);
  const Part& p = w.obstacles[0].parts[0];
  EXPECT_EQ(p.centre_m, Eigen::Vector2d(0, 0));
  EXPECT_EQ(p.z_min_m, 0.0);
  EXPECT_EQ(p.yaw_rad, 0.0);
  EXPECT_EQ(p.colour.r, 128);
  EXPECT_EQ(p.texture, Texture::kNoise);
  EXPECT_EQ(w.obstacles[0].yaw_rad, 0.0);
  EXPECT_FALSE(w.obstacles[1].moving());
}

struct BadCase {
  const char* what;
  std::function<void(json&)> mutate;
  std::string error;  // the exact message expected
};

class WorldJsonErrors : public testing::TestWithParam<BadCase> {};

TEST_P(WorldJsonErrors, NameTheFieldAndTheRule) {
  json j = json::parse(kBase);
  GetParam().mutate(j);
  const LoadResult r = world_from_json(j.dump(2));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error, GetParam().error);
}

std::string case_name(const testing::TestParamInfo<BadCase>& i) {
  return i.param.what;
}

INSTANTIATE_TEST_SUITE_P(
    EveryClass, WorldJsonErrors,
    testing::Values(
        BadCase{"MissingTopLevelField", [](json& j) { j.erase("goal_m"); }, "goal_m: missing"},
        BadCase{"MissingNestedField",
                [](json& j) { j["obstacles"][1]["parts"][0].erase("radius_m"); },
                "obstacles[1].parts[0].radius_m: missing"},
        BadCase{"MissingStartCoordinate", [](json& j) { j["start"].erase("x_m"); },
                "start.x_m: missing"},
        BadCase{"WrongTypeString", [](json& j) { j["size_x_m"] = "6"; },
                "size_x_m: expected a number, got string"},
        BadCase{"WrongTypeVector", [](json& j) { j["obstacles"][1]["position_m"] = 3; },
                "obstacles[1].position_m: expected [x, y] (two numbers), got number 3"},
        BadCase{"VectorOfThree",
                [](json& j) {
                  j["goal_m"] = {1, 2, 3};
                },
                "goal_m: expected [x, y] (two numbers), got an array of 3 values"},
        BadCase{"WrongTypeObstacles", [](json& j) { j["obstacles"] = json::object(); },
                "obstacles: expected an array, got object"},
        BadCase{"NonIntegerId", [](json& j) { j["obstacles"][0]["id"] = 1.5; },
                "obstacles[0].id: expected an integer, got number 1.5"},
        BadCase{"NegativeRadius", [](json& j) { j["obstacles"][1]["parts"][0]["radius_m"] = -0.1; },
                "obstacles[1].parts[0].radius_m: must be > 0, got -0.1"},
        BadCase{"ZeroHalfExtent",
                [](json& j) {
                  j["obstacles"][0]["parts"][0]["half_extent_m"] = {0.3, 0};
                },
                "obstacles[0].parts[0].half_extent_m[1]: must be > 0, got 0"},
        BadCase{"UpsideDownPart", [](json& j) { j["obstacles"][0]["parts"][0]["z_min_m"] = 0.9; },
                "obstacles[0].parts[0].z_max_m: must be > z_min_m (0.9), got 0.8"},
        BadCase{"ObstacleOutsideArena",
                [](json& j) {
                  j["obstacles"][1]["position_m"] = {7.5, 3};
                },
                "obstacles[1].position_m: (7.5,3) is outside the arena [0, 6] x [0, 6] m"},
        BadCase{"PartThroughTheWall",
                [](json& j) {
                  j["obstacles"][1]["position_m"] = {5.95, 3};
                },
                "obstacles[1].parts[0]: footprint reaches outside the arena [0, 6] x [0, 6] m "
                "(spans x 5.8..6.1, y 2.85..3.15)"},
        BadCase{"GoalOutsideArena",
                [](json& j) {
                  j["goal_m"] = {5.5, 6.5};
                },
                "goal_m: (5.5,6.5) is outside the arena [0, 6] x [0, 6] m"},
        BadCase{"DuplicateId", [](json& j) { j["obstacles"][1]["id"] = 1; },
                "obstacles[1].id: 1 is already used by obstacles[0]"},
        BadCase{"ZeroId", [](json& j) { j["obstacles"][0]["id"] = 0; },
                "obstacles[0].id: must be > 0, got 0"},
        BadCase{"UnknownField",
                [](json& j) {
                  j["goal"] = {5, 5};
                },
                "goal: unknown field"},
        BadCase{"FieldOfTheOtherShape",
                [](json& j) {
                  j["obstacles"][1]["parts"][0]["half_extent_m"] = {0.1, 0.1};
                },
                "obstacles[1].parts[0].half_extent_m: not a field of a cylinder part"},
        BadCase{
            "UnknownKind", [](json& j) { j["obstacles"][0]["kind"] = "chair"; },
            "obstacles[0].kind: unknown value \"chair\" (expected one of: person, box, pillar)"},
        BadCase{
            "UnknownShape", [](json& j) { j["obstacles"][0]["parts"][0]["shape"] = "cone"; },
            "obstacles[0].parts[0].shape: unknown value \"cone\" (expected one of: cylinder, box)"},
        BadCase{"ColourOutOfRange",
                [](json& j) {
                  j["obstacles"][0]["parts"][0]["colour"] = {1, 300, 2};
                },
                "obstacles[0].parts[0].colour[1]: expected an integer 0..255, got number 300"},
        BadCase{"NegativeSeed", [](json& j) { j["seed"] = -1; },
                "seed: expected a non-negative integer, got number -1"},
        BadCase{"LightOutOfRange", [](json& j) { j["light_level"] = 3; },
                "light_level: must be in [0.5, 1.5], got 3"},
        BadCase{"WalkerWithOneWaypoint",
                [](json& j) {
                  j["obstacles"][1]["speed_m_s"] = 0.5;
                  j["obstacles"][1]["waypoints_m"] = {{4, 3}};
                },
                "obstacles[1].waypoints_m: a moving obstacle needs at least 2 waypoints"},
        BadCase{"WaypointOutsideArena",
                [](json& j) {
                  j["obstacles"][1]["speed_m_s"] = 0.5;
                  j["obstacles"][1]["waypoints_m"] = {{4, 3}, {4, 9}};
                },
                "obstacles[1].waypoints_m[1]: (4,9) is outside the arena [0, 6] x [0, 6] m"},
        BadCase{"WrongFormat", [](json& j) { j["format"] = "other/2"; },
                "format: unsupported \"other/2\" (this build reads \"parallax-world/1\")"},
        BadCase{"TopLevelArray",
                [](json& j) {
                  j = json::array({1, 2});
                },
                "(top level): expected an object, got array"},
        BadCase{"HugeArena", [](json& j) { j["size_y_m"] = 1e9; },
                "size_y_m: must be in [0.5, 50], got 1000000000"}),
    case_name);

TEST(WorldJson, TruncatedTextIsASyntaxErrorWithItsPlace) {
  const std::string text = kBase;
  const LoadResult r = world_from_json(text.substr(0, text.size() / 2));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("JSON syntax error at line ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("unexpected end of text (file truncated?)"), std::string::npos) << r.error;
}

TEST(WorldJson, SyntaxErrorNamesLineAndColumn) {
  const LoadResult r = world_from_json("{\n  \"size_x_m\": 6,,\n}");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("JSON syntax error at line 2, column 17", 0), 0u) << r.error;
}

TEST(WorldJson, EveryPrefixOfAValidFileFailsCleanly) {
  const std::string text = world_to_json(paper6x6());
  ASSERT_EQ(text.back(), '\n');  // the prefix without it is the whole document
  for (std::size_t n = 0; n + 1 < text.size(); n += 3) {
    const LoadResult r = world_from_json(text.substr(0, n));
    ASSERT_FALSE(r.ok()) << "prefix " << n;
    ASSERT_FALSE(r.error.empty());
  }
  EXPECT_TRUE(world_from_json(text).ok());
}

TEST(WorldJson, GarbageNeverThrows) {
  for (const char* s : {"", "null", "42", "\"x\"", "{", "{\"obstacles\": [null]}", "\xff\xfe",
                        "{\"size_x_m\": 6, \"size_y_m\": 6, \"start\": [], \"goal_m\": [1,1], "
                        "\"obstacles\": []}"}) {
    const LoadResult r = world_from_json(s);
    EXPECT_FALSE(r.ok()) << s;
    EXPECT_FALSE(r.error.empty()) << s;
  }
}

TEST(WorldJson, NumberTooLargeForADoubleIsAnError) {
  const LoadResult r = world_from_json(R"({"size_x_m": 1e400})");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error, "JSON value out of range: number overflow parsing '1e400'");
}

TEST(WorldJson, DeepNestingDoesNotCrash) {
  const LoadResult r = world_from_json(std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_EQ(r.error, "(top level): expected an object, got array");
}

TEST(WorldJson, MissingFileIsAClearError) {
  const LoadResult r = load_world_file("/nonexistent/dir/world.json");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error,
            "cannot open world file \"/nonexistent/dir/world.json\": No such file or directory");
}

}  // namespace
}  // namespace parallax::sim
