// parallax-fw's command line: required poses, finite numbers only, clear messages.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "firmware/main/fw_options.hpp"

namespace parallax::fw {
namespace {

ParseResult parse(std::vector<std::string> args, Options& o, std::string& err) {
  args.insert(args.begin(), "parallax-fw");
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  return parse_options(static_cast<int>(argv.size()), argv.data(), o, err);
}

TEST(FwOptions, ParsesTheHilCommandLine) {
  Options o;
  std::string err;
  ASSERT_EQ(
      parse({"--can",  "udp:x",       "--clock", "lockstep:x",   "--camera", "shm:x",    "--start",
             "0.5",    "0.5",         "0.785",   "--goal",       "5.5",      "5.5",      "--report",
             "r.json", "--telemetry", "t.jsonl", "--duration-s", "30",       "--models", "/m"},
            o, err),
      ParseResult::kOk)
      << err;
  EXPECT_EQ(o.board.can, "udp:x");
  EXPECT_EQ(o.board.clock, "lockstep:x");
  EXPECT_EQ(o.board.camera, "shm:x");
  EXPECT_DOUBLE_EQ(o.start_yaw_rad, 0.785);
  EXPECT_DOUBLE_EQ(o.goal_y_m, 5.5);
  EXPECT_EQ(o.detector, "/m/detector_int8.pxq8");
  EXPECT_EQ(o.policy, "/m/policy_dqn.pxpl");
  EXPECT_EQ(o.calibration, "/m/camera_sim.yaml");
  EXPECT_DOUBLE_EQ(o.duration_s, 30.0);
}

TEST(FwOptions, NonFiniteNumbersAreRefusedByName) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999", "abc", ""}) {
    Options o;
    std::string err;
    EXPECT_EQ(parse({"--start", "0", bad, "0", "--goal", "1", "1"}, o, err), ParseResult::kError)
        << bad;
    EXPECT_NE(err.find("--start"), std::string::npos) << err;
  }
  Options o;
  std::string err;
  EXPECT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "NaN"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("--goal"), std::string::npos);
}

TEST(FwOptions, PosesAreRequiredAndRangesChecked) {
  Options o;
  std::string err;
  EXPECT_EQ(parse({"--goal", "1", "1"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("--start"), std::string::npos);
  EXPECT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--duration-s", "-1"}, o, err),
            ParseResult::kError);
  EXPECT_EQ(parse({"--start", "0", "0", "--goal", "1", "1"}, o, err), ParseResult::kError);
  EXPECT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--bogus"}, o, err),
            ParseResult::kError);
  EXPECT_NE(err.find("--bogus"), std::string::npos);
  EXPECT_EQ(parse({"--help"}, o, err), ParseResult::kHelp);
}

TEST(FwOptions, ClockReattachIsOffByDefaultAndRangeChecked) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1"}, o, err), ParseResult::kOk);
  EXPECT_DOUBLE_EQ(o.clock_reattach_s, 0.0);  // a lost clock ends the run
  ASSERT_EQ(
      parse({"--start", "0", "0", "0", "--goal", "1", "1", "--clock-reattach-s", "12.5"}, o, err),
      ParseResult::kOk)
      << err;
  EXPECT_DOUBLE_EQ(o.clock_reattach_s, 12.5);
  for (const char* bad : {"-1", "3601", "nan"}) {
    Options b;
    EXPECT_EQ(
        parse({"--start", "0", "0", "0", "--goal", "1", "1", "--clock-reattach-s", bad}, b, err),
        ParseResult::kError)
        << bad;
    EXPECT_NE(err.find("--clock-reattach-s"), std::string::npos) << err;
  }
}

TEST(FwOptions, ShieldGovernorIsOnByDefaultAndCanBeTurnedOff) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1"}, o, err), ParseResult::kOk);
  EXPECT_TRUE(o.shield_governor);
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--no-shield-governor"}, o, err),
            ParseResult::kOk)
      << err;
  EXPECT_FALSE(o.shield_governor);
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--shield-governor"}, o, err),
            ParseResult::kOk)
      << err;
  EXPECT_TRUE(o.shield_governor);
}

TEST(FwOptions, ShieldUnseenSpaceOptionsAreOnByDefaultAndCanBeTurnedOff) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1"}, o, err), ParseResult::kOk);
  EXPECT_TRUE(o.shield_unseen);
  EXPECT_TRUE(o.shield_turn_in_place);
  EXPECT_DOUBLE_EQ(o.shield_memory_keep_m, 0.6);
  EXPECT_TRUE(o.shield_keep_turn);
  EXPECT_DOUBLE_EQ(o.shield_memory_body_m, 0.2);
  // The defaults are the one deployed shield, the one eval-policy measures by default.
  constexpr control::ShieldConfig d = control::deployed_shield_config();
  EXPECT_EQ(o.shield_unseen, d.avoid_unseen);
  EXPECT_EQ(o.shield_turn_in_place, d.turn_in_place_when_blocked);
  EXPECT_EQ(o.shield_keep_turn, d.keep_turn_direction_when_blocked);
  EXPECT_EQ(o.shield_memory_keep_m, d.memory_keep_within_m);
  EXPECT_EQ(o.shield_memory_body_m, d.memory_body_depth_m);
  EXPECT_EQ(o.shield_margin_m, d.margin_m);
  EXPECT_TRUE(o.band_helper);
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--no-shield-keep-turn",
                   "--no-band-helper"},
                  o, err),
            ParseResult::kOk)
      << err;
  EXPECT_FALSE(o.shield_keep_turn);
  EXPECT_FALSE(o.band_helper);
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--shield-memory-body-m", "0.2"},
                  o, err),
            ParseResult::kOk)
      << err;
  EXPECT_DOUBLE_EQ(o.shield_memory_body_m, 0.2);
  EXPECT_EQ(
      parse({"--start", "0", "0", "0", "--goal", "1", "1", "--shield-memory-body-m", "-1"}, o, err),
      ParseResult::kError);
  ASSERT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--no-shield-unseen",
                   "--no-shield-turn-in-place", "--shield-memory-keep-m", "0"},
                  o, err),
            ParseResult::kOk)
      << err;
  EXPECT_FALSE(o.shield_unseen);
  EXPECT_FALSE(o.shield_turn_in_place);
  EXPECT_DOUBLE_EQ(o.shield_memory_keep_m, 0.0);
  EXPECT_EQ(parse({"--start", "0", "0", "0", "--goal", "1", "1", "--shield-memory-keep-m", "nan"},
                  o, err),
            ParseResult::kError);
  EXPECT_EQ(
      parse({"--start", "0", "0", "0", "--goal", "1", "1", "--shield-memory-keep-m", "3"}, o, err),
      ParseResult::kError);
}

}  // namespace
}  // namespace parallax::fw
