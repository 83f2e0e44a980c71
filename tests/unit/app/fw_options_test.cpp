// parallax-fw's parameters: one table behind the flags, the configuration file, --help and
// the docs page; required poses, finite numbers only, every refusal names its key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "firmware/control/action_shield.hpp"
#include "firmware/exec/safety_supervisor.hpp"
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

// `args` after a valid --start/--goal.
ParseResult parse_posed(std::vector<std::string> args, Options& o, std::string& err) {
  args.insert(args.begin(), {"--start", "0", "0", "0", "--goal", "1", "1"});
  return parse(std::move(args), o, err);
}

// A configuration file with `text`, removed at the end of the test.
class ConfigFile {
 public:
  explicit ConfigFile(const std::string& text) {
    path_ = ::testing::TempDir() + "fw_config_" + std::to_string(getpid()) + "_" +
            std::to_string(counter_++) + ".json";
    std::ofstream(path_) << text;
  }
  ~ConfigFile() { std::remove(path_.c_str()); }
  ConfigFile(const ConfigFile&) = delete;
  ConfigFile& operator=(const ConfigFile&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::string path_;
};

// --self-test needs no mission: start and goal are its own, and a SocketCAN spec in the
// configuration does not ask for a trip file (the self-test opens no bus). The model
// options still apply, so it checks the files a mission would load.
TEST(FwOptions, SelfTestNeedsNoPosesAndTakesTheModelOptions) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--self-test", "--models", "/m", "--can", "socketcan:can0"}, o, err),
            ParseResult::kSelfTest)
      << err;
  EXPECT_EQ(o.detector, "/m/detector_int8.pxq8");
  EXPECT_EQ(o.policy, "/m/policy_dqn.pxpl");
  Options bad;
  EXPECT_EQ(parse({"--self-test", "--detector"}, bad, err), ParseResult::kError);
  EXPECT_NE(err.find("--detector"), std::string::npos) << err;
}

TEST(FwOptions, VersionIsAnsweredBeforeAnythingElse) {
  Options o;
  std::string err;
  EXPECT_EQ(parse({"--version"}, o, err), ParseResult::kVersion);
  EXPECT_EQ(parse({"--version", "--start", "0", "0", "0"}, o, err), ParseResult::kVersion);
}

TEST(FwOptions, HoldUntilResetIsOffByDefault) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({}, o, err), ParseResult::kOk) << err;
  EXPECT_FALSE(o.hold_until_reset);
  Options held;
  ASSERT_EQ(parse_posed({"--hold-until-reset"}, held, err), ParseResult::kOk) << err;
  EXPECT_TRUE(held.hold_until_reset);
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
  EXPECT_EQ(o.can, "udp:x");
  EXPECT_EQ(o.clock, "lockstep:x");
  EXPECT_EQ(o.camera, "shm:x");
  EXPECT_DOUBLE_EQ(o.start[2], 0.785);
  EXPECT_DOUBLE_EQ(o.goal[1], 5.5);
  EXPECT_EQ(o.detector, "/m/detector_int8.pxq8");
  EXPECT_EQ(o.policy, "/m/policy_dqn.pxpl");
  EXPECT_EQ(o.calibration, "/m/camera_sim.yaml");
  EXPECT_DOUBLE_EQ(o.duration_s, 30.0);
  EXPECT_EQ(o.profile, "deployed");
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
  EXPECT_EQ(parse_posed({"--duration-s", "-1"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("--duration-s"), std::string::npos) << err;
  EXPECT_EQ(parse({"--start", "0", "0", "--goal", "1", "1"}, o, err), ParseResult::kError);
  EXPECT_EQ(parse_posed({"--bogus"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("--bogus"), std::string::npos);
  EXPECT_EQ(parse({"--help"}, o, err), ParseResult::kHelp);
  EXPECT_EQ(parse({"-h"}, o, err), ParseResult::kHelp);
  EXPECT_EQ(parse({"--help-markdown"}, o, err), ParseResult::kHelpMarkdown);
}

TEST(FwOptions, ClockReattachIsOffByDefaultAndRangeChecked) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({}, o, err), ParseResult::kOk);
  EXPECT_DOUBLE_EQ(o.clock_reattach_s, 0.0);  // a lost clock ends the run
  ASSERT_EQ(parse_posed({"--clock-reattach-s", "12.5"}, o, err), ParseResult::kOk) << err;
  EXPECT_DOUBLE_EQ(o.clock_reattach_s, 12.5);
  for (const char* bad : {"-1", "3601", "nan"}) {
    Options b;
    EXPECT_EQ(parse_posed({"--clock-reattach-s", bad}, b, err), ParseResult::kError) << bad;
    EXPECT_NE(err.find("--clock-reattach-s"), std::string::npos) << err;
  }
}

// A real bus (SocketCAN) without the trip file would reuse trip 1 in every run, so that a
// restart accepts an earlier run's frames: refused unless the opt-out is explicit. The
// user-space bus (the simulator's, both ends fresh per mission) keeps trip 1 by default.
TEST(FwOptions, SocketCanNeedsATripFileOrAnExplicitOptOut) {
  for (const char* bus : {"socketcan:can0", "socketcan:vcan0"}) {
    Options o;
    std::string err;
    EXPECT_EQ(parse_posed({"--can", bus}, o, err), ParseResult::kError) << bus;
    EXPECT_NE(err.find(bus), std::string::npos) << err;
    EXPECT_NE(err.find("--secoc-trip-file"), std::string::npos) << err;
    EXPECT_NE(err.find("--secoc-no-trip"), std::string::npos) << err;
  }
  // The same through a configuration file: the check is on the resolved values.
  {
    const ConfigFile f(R"({"can": "socketcan:can0"})");
    Options o;
    std::string err;
    EXPECT_EQ(parse_posed({"--config", f.path()}, o, err), ParseResult::kError);
    EXPECT_NE(err.find("--secoc-trip-file"), std::string::npos) << err;
  }
  {
    Options o;
    std::string err;
    ASSERT_EQ(
        parse_posed({"--can", "socketcan:can0", "--secoc-trip-file", "/var/lib/fw.trip"}, o, err),
        ParseResult::kOk)
        << err;
    EXPECT_EQ(o.secoc_trip_file, "/var/lib/fw.trip");
    EXPECT_FALSE(o.secoc_no_trip);
  }
  {
    Options o;
    std::string err;
    ASSERT_EQ(parse_posed({"--can", "socketcan:vcan0", "--secoc-no-trip"}, o, err),
              ParseResult::kOk)
        << err;
    EXPECT_TRUE(o.secoc_no_trip);
    EXPECT_TRUE(o.secoc_trip_file.empty());
  }
  {
    Options o;
    std::string err;
    EXPECT_EQ(parse_posed({"--can", "socketcan:can0", "--secoc-no-trip", "--secoc-trip-file",
                           "/var/lib/fw.trip"},
                          o, err),
              ParseResult::kError);
    EXPECT_NE(err.find("contradicts"), std::string::npos) << err;
  }
  for (const char* bus : {"udp:x", "udp:sim"}) {
    Options o;
    std::string err;
    EXPECT_EQ(parse_posed({"--can", bus}, o, err), ParseResult::kOk) << bus << ": " << err;
    EXPECT_TRUE(o.secoc_trip_file.empty());
    EXPECT_FALSE(o.secoc_no_trip);
  }
  Options o;
  std::string err;
  EXPECT_EQ(parse_posed({}, o, err), ParseResult::kOk) << err;  // the default bus is udp:sim
}

// The defaults are the components' own: the supervisor's feedback timeout (100 ms, not
// the 20 ms an earlier comment claimed), the deployed shield, the board's timeouts.
TEST(FwOptions, DefaultsAreTheComponentsDefaults) {
  const Options o;
  EXPECT_DOUBLE_EQ(o.feedback_timeout_ms, 100.0);
  EXPECT_DOUBLE_EQ(o.feedback_timeout_ms * 1e6,
                   static_cast<double>(exec::SafetyConfig{}.feedback_timeout_ns));
  constexpr control::ShieldConfig d = control::deployed_shield_config();
  EXPECT_EQ(o.shield_unseen, d.avoid_unseen);
  EXPECT_EQ(o.shield_turn_in_place, d.turn_in_place_when_blocked);
  EXPECT_EQ(o.shield_keep_turn, d.keep_turn_direction_when_blocked);
  EXPECT_EQ(o.shield_stop_when_blocked, d.stop_when_blocked);
  EXPECT_EQ(o.shield_only_closer, d.contact_only_when_closer);
  EXPECT_EQ(o.shield_memory_keep_m, d.memory_keep_within_m);
  EXPECT_EQ(o.shield_memory_body_m, d.memory_body_depth_m);
  EXPECT_EQ(o.shield_margin_m, d.margin_m);
  EXPECT_TRUE(o.shield_governor);
  EXPECT_TRUE(o.band_helper);
  EXPECT_EQ(o.depth, "fused");
  EXPECT_EQ(o.memory, "policy");
  EXPECT_DOUBLE_EQ(o.clock_timeout_ms, 2000.0);
  EXPECT_DOUBLE_EQ(o.attach_timeout_s, 5.0);
  EXPECT_EQ(o.can, "udp:sim");
}

TEST(FwOptions, BoolFlagsSetTheOppositeOfTheDefaultAndOnlyThat) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--no-band-helper", "--realtime", "--quiet"}, o, err), ParseResult::kOk)
      << err;
  EXPECT_FALSE(o.band_helper);
  EXPECT_TRUE(o.realtime);
  EXPECT_TRUE(o.quiet);
  // The positive forms only restated the default: gone.
  for (const char* gone : {"--band-helper", "--shield-governor", "--shield-unseen",
                           "--shield-keep-turn", "--shield-turn-in-place"}) {
    Options b;
    EXPECT_EQ(parse_posed({gone}, b, err), ParseResult::kError) << gone;
    EXPECT_NE(err.find(std::string(gone).substr(2)), std::string::npos) << err;
  }
}

TEST(FwOptions, ExperimentKnobsAreConfigurationKeysNotFlags) {
  Options o;
  std::string err;
  EXPECT_EQ(parse_posed({"--shield-margin-m", "0.05"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("shield-margin-m"), std::string::npos) << err;
  EXPECT_NE(err.find("--config"), std::string::npos) << err;
  EXPECT_EQ(parse_posed({"--no-shield-governor"}, o, err), ParseResult::kError);
}

TEST(FwOptions, ChoicesAreChecked) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--depth", "objects", "--memory", "off"}, o, err), ParseResult::kOk);
  EXPECT_EQ(o.depth, "objects");
  EXPECT_EQ(o.memory, "off");
  EXPECT_EQ(parse_posed({"--depth", "dense"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("--depth"), std::string::npos) << err;
  EXPECT_EQ(parse_posed({"--profile", "fast"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("profile"), std::string::npos) << err;
}

// ---- the configuration file ----

TEST(FwConfigFile, SetsEveryKindOfParameter) {
  ConfigFile f(R"({"start": [0.5, 0.5, 0.7854], "goal": [5.5, 5.5], "duration-s": 60,
                   "shield-margin-m": 0.05, "shield-unseen": false, "depth": "objects",
                   "dds-domain": 7, "can": "udp:c"})");
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--config", f.path()}, o, err), ParseResult::kOk) << err;
  EXPECT_DOUBLE_EQ(o.start[2], 0.7854);
  EXPECT_DOUBLE_EQ(o.goal[0], 5.5);
  EXPECT_DOUBLE_EQ(o.duration_s, 60.0);
  EXPECT_DOUBLE_EQ(o.shield_margin_m, 0.05);
  EXPECT_FALSE(o.shield_unseen);
  EXPECT_EQ(o.depth, "objects");
  EXPECT_EQ(o.dds_domain, 7);
  EXPECT_EQ(o.can, "udp:c");
}

TEST(FwConfigFile, AFlagOverridesTheFile) {
  ConfigFile f(R"({"start": [0, 0, 0], "goal": [1, 1], "duration-s": 60, "depth": "objects"})");
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--duration-s", "30", "--config", f.path(), "--goal", "2", "3"}, o, err),
            ParseResult::kOk)
      << err;
  EXPECT_DOUBLE_EQ(o.duration_s, 30.0);  // the flag, given before --config, still wins
  EXPECT_DOUBLE_EQ(o.goal[0], 2.0);
  EXPECT_DOUBLE_EQ(o.goal[1], 3.0);
  EXPECT_EQ(o.depth, "objects");  // the file's, no flag
}

TEST(FwConfigFile, AnUnknownKeyIsRefusedByName) {
  ConfigFile f(R"({"start": [0, 0, 0], "goal": [1, 1], "shield-margin": 0.05})");
  Options o;
  std::string err;
  EXPECT_EQ(parse({"--config", f.path()}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("unknown key 'shield-margin'"), std::string::npos) << err;
  EXPECT_NE(err.find(f.path()), std::string::npos) << err;
  ConfigFile g(R"({"start": [0, 0, 0], "goal": [1, 1], "shield_margin_m": 0.05})");
  EXPECT_EQ(parse({"--config", g.path()}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("did you mean 'shield-margin-m'"), std::string::npos) << err;
}

TEST(FwConfigFile, BadValuesAreRefusedByName) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"shield-margin-m", "0.9"},
      {"shield-margin-m", "\"0.1\""},
      {"duration-s", "0"},
      {"shield-unseen", "1"},
      {"depth", "\"dense\""},
      {"dds-domain", "1.5"},
      {"start", "[0, 0]"},
      {"goal", "[0, \"x\"]"},
      {"dds-arena", "[0, 0, 0, 5]"},
      {"can", "\"\""},
      {"memory", "true"},
      {"profile", "\"fast\""},
  };
  for (const auto& [key, value] : bad) {
    ConfigFile f(R"({"start": [0, 0, 0], "goal": [1, 1], ")" + key + "\": " + value + "}");
    Options o;
    std::string err;
    EXPECT_EQ(parse({"--config", f.path()}, o, err), ParseResult::kError) << key << " " << value;
    EXPECT_NE(err.find(key), std::string::npos) << key << ": " << err;
  }
}

TEST(FwConfigFile, AFileThatIsNotAJsonObjectIsRefused) {
  for (const char* text : {"[1, 2]", "{\"start\": ", ""}) {
    ConfigFile f(text);
    Options o;
    std::string err;
    EXPECT_EQ(parse({"--config", f.path()}, o, err), ParseResult::kError) << text;
    EXPECT_NE(err.find(f.path()), std::string::npos) << err;
  }
  Options o;
  std::string err;
  EXPECT_EQ(parse_posed({"--config", "/nonexistent/fw.json"}, o, err), ParseResult::kError);
  EXPECT_NE(err.find("/nonexistent/fw.json"), std::string::npos) << err;
}

// A path that is not a configuration file (a device that never ends, a huge file) is refused
// with its name after a bounded read, instead of reading until memory runs out.
TEST(FwConfigFile, AnEndlessOrHugeFileIsRefusedAfterABoundedRead) {
  Options o;
  std::string err;
  EXPECT_FALSE(apply_config_file("/dev/zero", o, err));
  EXPECT_NE(err.find("/dev/zero"), std::string::npos) << err;
  EXPECT_NE(err.find("larger than"), std::string::npos) << err;
  ConfigFile big("{\"depth\": \"fused\"}" + std::string(std::size_t{1} << 20, ' '));
  EXPECT_FALSE(apply_config_file(big.path(), o, err));
  EXPECT_NE(err.find("larger than"), std::string::npos) << err;
}

TEST(FwConfigFile, TheTextReaderAndTheFileReaderAgree) {
  for (const char* text : {"{\"duration-s\": 42, \"depth\": \"fused\", \"start\": [1, 2, 0.5]}",
                           "[1, 2]", "{\"duration-s\": -1}", "{\"no-such-key\": 1}", "",
                           "{\"depth\": \"fused\"} x", "// a comment\n{\"goal\": [3, 4]}"}) {
    ConfigFile f(text);
    Options from_file;
    Options from_text;
    std::string file_err;
    std::string text_err;
    const bool file_ok = apply_config_file(f.path(), from_file, file_err);
    EXPECT_EQ(apply_config_text(text, f.path(), from_text, text_err), file_ok) << text;
    EXPECT_EQ(text_err, file_err) << text;
    EXPECT_EQ(parameters_json(from_text), parameters_json(from_file)) << text;
  }
}

// ---- profiles ----

TEST(FwProfiles, PaperIsTheBareShieldEq7SpeedAndObjectDepth) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--profile", "paper"}, o, err), ParseResult::kOk) << err;
  const Options d;
  constexpr control::ShieldConfig bare{};
  EXPECT_EQ(o.profile, "paper");
  EXPECT_EQ(o.shield_margin_m, bare.margin_m);
  EXPECT_NE(o.shield_margin_m, d.shield_margin_m);
  EXPECT_EQ(o.shield_unseen, bare.avoid_unseen);
  EXPECT_NE(o.shield_unseen, d.shield_unseen);
  EXPECT_EQ(o.shield_turn_in_place, bare.turn_in_place_when_blocked);
  EXPECT_NE(o.shield_turn_in_place, d.shield_turn_in_place);
  EXPECT_EQ(o.shield_keep_turn, bare.keep_turn_direction_when_blocked);
  EXPECT_NE(o.shield_keep_turn, d.shield_keep_turn);
  EXPECT_EQ(o.shield_stop_when_blocked, bare.stop_when_blocked);
  EXPECT_NE(o.shield_stop_when_blocked, d.shield_stop_when_blocked);
  EXPECT_EQ(o.shield_only_closer, bare.contact_only_when_closer);
  EXPECT_NE(o.shield_only_closer, d.shield_only_closer);
  EXPECT_EQ(o.shield_memory_keep_m, bare.memory_keep_within_m);
  EXPECT_NE(o.shield_memory_keep_m, d.shield_memory_keep_m);
  EXPECT_EQ(o.shield_memory_body_m, bare.memory_body_depth_m);
  EXPECT_NE(o.shield_memory_body_m, d.shield_memory_body_m);
  EXPECT_FALSE(o.shield_governor);
  EXPECT_EQ(o.depth, "objects");
  // Everything else is the same: the profile is only the controller's values.
  EXPECT_EQ(o.memory, d.memory);
  EXPECT_EQ(o.band_helper, d.band_helper);
  EXPECT_EQ(o.feedback_timeout_ms, d.feedback_timeout_ms);
}

TEST(FwProfiles, DeployedIsTheDefaults) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--profile", "deployed"}, o, err), ParseResult::kOk) << err;
  Options d;
  ASSERT_EQ(parse_posed({}, d, err), ParseResult::kOk) << err;
  EXPECT_EQ(parameters_json(o), parameters_json(d));
}

TEST(FwProfiles, TheFileAndTheFlagsOverrideTheProfile) {
  ConfigFile f(R"({"profile": "paper", "shield-margin-m": 0.07})");
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--config", f.path(), "--depth", "fused"}, o, err), ParseResult::kOk)
      << err;
  EXPECT_EQ(o.profile, "paper");
  EXPECT_DOUBLE_EQ(o.shield_margin_m, 0.07);
  EXPECT_FALSE(o.shield_unseen);  // the profile's
  EXPECT_EQ(o.depth, "fused");    // the flag's
  Options p;
  ASSERT_EQ(parse_posed({"--config", f.path(), "--profile", "deployed"}, p, err), ParseResult::kOk);
  EXPECT_EQ(p.profile, "deployed");
  EXPECT_TRUE(p.shield_unseen);
  EXPECT_DOUBLE_EQ(p.shield_margin_m, 0.07);
}

TEST(FwProfiles, EveryProfileValueIsATableKeyWithAValidValue) {
  for (const Profile& pr : profiles()) {
    for (const ProfileValue& v : pr.values) {
      const Param* p = find_param(v.key);
      ASSERT_NE(p, nullptr) << pr.name << ": " << v.key;
      std::string why;
      EXPECT_TRUE(check_value(*p, v.value, why)) << pr.name << ": " << v.key << " " << why;
      // A bool flag's meaning ("the opposite of the default") must not depend on a profile.
      EXPECT_FALSE(p->kind == ParamKind::kBool && p->flag) << pr.name << ": " << v.key;
    }
  }
}

// ---- the table, --help and the docs ----

TEST(FwParameterTable, EveryEntryIsInHelpAndEveryHelpOptionIsInTheTable) {
  const std::string help = usage_text();
  for (const Param& p : parameters()) {
    const std::string shown = p.flag ? flag_of(p) : "  " + std::string(p.key) + " (";
    EXPECT_NE(help.find(shown), std::string::npos) << p.key;
  }
  std::set<std::string> known;
  for (const Param& p : parameters())
    if (p.flag) known.insert(flag_of(p));
  for (const MetaOption& m : meta_options())
    known.insert(std::string(m.flag));
  const std::regex option("(^|\\s)(--[a-z][a-z0-9-]*)");
  std::set<std::string> in_help;
  for (std::sregex_iterator it(help.begin(), help.end(), option), end; it != end; ++it)
    in_help.insert((*it)[2].str());
  for (const std::string& f : in_help)
    EXPECT_TRUE(known.count(f) == 1) << f << " is in --help";
  for (const std::string& f : known)
    EXPECT_TRUE(in_help.count(f) == 1) << f << " not in --help";
}

TEST(FwParameterTable, KeysAreUniqueAndEachEntryIsComplete) {
  std::set<std::string> keys;
  for (const Param& p : parameters()) {
    EXPECT_TRUE(keys.insert(std::string(p.key)).second) << p.key;
    EXPECT_FALSE(p.help.empty()) << p.key;
    EXPECT_NE(p.field.valueless_by_exception(), true) << p.key;
    if (p.kind == ParamKind::kNumbers) {
      EXPECT_GT(p.count, 1) << p.key;
    }
    // The default is a valid value (defaults resolved at start-up are noted instead).
    std::string why;
    if (p.default_note.empty() && !p.required) {
      EXPECT_TRUE(check_value(p, p.def, why)) << p.key << ": " << why;
    }
  }
}

TEST(FwParameterTable, ReportEchoHasEveryKeyWithItsValue) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--duration-s", "42"}, o, err), ParseResult::kOk);
  const std::string j = parameters_json(o);
  for (const Param& p : parameters())
    EXPECT_NE(j.find("\"" + std::string(p.key) + "\":"), std::string::npos) << p.key;
  EXPECT_NE(j.find("\"duration-s\":42"), std::string::npos) << j;
  EXPECT_NE(j.find("\"profile\":\"deployed\""), std::string::npos) << j;
}

// The report's "parameters" object is itself a configuration file that repeats the run.
TEST(FwParameterTable, TheReportEchoReadBackAsAConfigFileGivesTheSameParameters) {
  Options o;
  std::string err;
  ASSERT_EQ(parse_posed({"--profile", "paper", "--duration-s", "42", "--depth", "fused",
                         "--no-band-helper", "--can", "udp:echo"},
                        o, err),
            ParseResult::kOk)
      << err;
  const ConfigFile f(parameters_json(o));
  Options back;
  ASSERT_EQ(parse({"--config", f.path()}, back, err), ParseResult::kOk) << err;
  EXPECT_EQ(parameters_json(back), parameters_json(o));
}

TEST(FwParameterTable, MarkdownHasARowPerEntryAndNoBuildPaths) {
  const std::string md = parameters_markdown();
  for (const Param& p : parameters())
    EXPECT_NE(md.find("| `" + std::string(p.key) + "` |"), std::string::npos) << p.key;
  for (const Profile& pr : profiles())
    EXPECT_NE(md.find("| `" + std::string(pr.name) + "` |"), std::string::npos) << pr.name;
  EXPECT_EQ(md.find(PARALLAX_MODELS_DIR), std::string::npos);  // the page is the same anywhere
}

}  // namespace
}  // namespace parallax::fw
