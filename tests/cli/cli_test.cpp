// The tools' CLI layer (tools/cli): defaults kept when an option is absent, every declared
// option listed by --help with its unit, range and default, and unknown options, values of
// the wrong type and values out of range refused with the option named.
#include "tools/cli/cli.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

namespace {

using parallax::cli::Cli;
namespace cli = parallax::cli;

struct Options {
  double timeout_s = 90.0;
  int save_every = 10;
  unsigned long long seed = 99;
  std::string world = "paper6x6";
  std::string clock = "lockstep";
  bool quiet = false;
  bool stop_at_goal = true;
  std::vector<std::string> fw_args;
  std::optional<double> margin_m;
  double hours = 1.0;
};

// A tool with one option of each kind.
struct Tool {
  Options o;
  Cli cli{"parallax-test", "a tool of the test"};
  Tool() {
    auto& app = cli.app();
    cli::value(app, "--timeout-s", o.timeout_s, "mission time limit", {.unit = "s", .min = 0.0});
    cli::value(app, "--save-every", o.save_every, "save every N-th frame", {.min = 0, .max = 1000});
    cli::value(app, "--seed", o.seed, "world seed");
    cli::value(app, "--world", o.world, "the world", {.metavar = "W"});
    cli::choice(app, "--clock", o.clock, {"lockstep", "realtime"}, "time source");
    cli::flag(app, "--quiet", o.quiet,
              "no progress lines on the terminal while the mission runs, only the summary at its "
              "end and the errors; for scripts that run many missions and keep their logs");
    cli::flag(app, "--no-stop-at-goal", o.stop_at_goal, "keep going at the goal", false);
    cli::list(app, "--fw-arg", o.fw_args, "firmware argument");
    cli::value(app, "--margin", o.margin_m, "shield margin", {.unit = "m"});
    cli::value(app, "--hours", o.hours, "simulated time", {.unit = "h", .above = 0.0});
  }
  std::optional<int> parse(std::vector<const char*> args) {
    args.insert(args.begin(), "parallax-test");
    return cli.parse(static_cast<int>(args.size()), args.data());
  }
};

TEST(CliLayer, KeepsTheDefaultsOfOptionsNotGiven) {
  Tool t;
  ASSERT_EQ(t.parse({}), std::nullopt);
  EXPECT_EQ(t.o.timeout_s, 90.0);
  EXPECT_EQ(t.o.save_every, 10);
  EXPECT_EQ(t.o.world, "paper6x6");
  EXPECT_EQ(t.o.clock, "lockstep");
  EXPECT_FALSE(t.o.quiet);
  EXPECT_TRUE(t.o.stop_at_goal);
  EXPECT_TRUE(t.o.fw_args.empty());
  EXPECT_FALSE(t.o.margin_m.has_value());
  EXPECT_FALSE(cli::given(t.cli.app(), "--timeout-s"));
}

TEST(CliLayer, SetsGivenOptionsAndTheLastOccurrenceWins) {
  Tool t;
  ASSERT_EQ(t.parse({"--timeout-s",  "25",    "--world",  "random:5",
                     "--timeout-s",  "30",    "--quiet",  "--no-stop-at-goal",
                     "--fw-arg",     "--dds", "--fw-arg", "-7",
                     "--save-every", "0",     "--clock",  "realtime",
                     "--margin",     "0.1",   "--seed",   "12"}),
            std::nullopt);
  EXPECT_EQ(t.o.timeout_s, 30.0);
  EXPECT_EQ(t.o.world, "random:5");
  EXPECT_TRUE(t.o.quiet);
  EXPECT_FALSE(t.o.stop_at_goal);
  // A repeatable option keeps every value, even one that looks like an option.
  EXPECT_EQ(t.o.fw_args, (std::vector<std::string>{"--dds", "-7"}));
  EXPECT_EQ(t.o.save_every, 0);
  EXPECT_EQ(t.o.clock, "realtime");
  EXPECT_EQ(t.o.margin_m, 0.1);
  EXPECT_EQ(t.o.seed, 12U);
  EXPECT_TRUE(cli::given(t.cli.app(), "--timeout-s"));
}

TEST(CliLayer, HelpListsEveryDeclaredOptionWithUnitRangeAndDefault) {
  Tool t;
  testing::internal::CaptureStdout();
  EXPECT_EQ(t.parse({"--help"}), 0);
  const std::string help = testing::internal::GetCapturedStdout();
  for (const CLI::Option* o : t.cli.app().get_options()) {
    for (const std::string& name : o->get_lnames())
      EXPECT_NE(help.find("--" + name), std::string::npos) << "--" << name << " not in\n" << help;
  }
  EXPECT_NE(help.find("mission time limit [s]; >= 0 (default 90)"), std::string::npos) << help;
  EXPECT_NE(help.find("0 to 1000 (default 10)"), std::string::npos) << help;
  EXPECT_NE(help.find("(default \"paper6x6\")"), std::string::npos) << help;
  EXPECT_NE(help.find("lockstep|realtime"), std::string::npos) << help;
  EXPECT_NE(help.find("simulated time [h]; > 0 (default 1)"), std::string::npos) << help;
  // Long descriptions are wrapped: no line wider than 100 columns.
  std::size_t from = 0;
  for (std::size_t nl = help.find('\n'); nl != std::string::npos; nl = help.find('\n', from)) {
    EXPECT_LE(nl - from, 100U) << help.substr(from, nl - from);
    from = nl + 1;
  }
}

// Runs the tool on `args`, expecting it refused; returns what it wrote on stderr.
std::string refused(std::vector<const char*> args) {
  Tool t;
  testing::internal::CaptureStderr();
  const auto exit = t.parse(std::move(args));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(exit, 2) << err;
  return err;
}

TEST(CliLayer, RefusesAnUnknownOptionNamingIt) {
  EXPECT_NE(refused({"--timout-s", "5"}).find("--timout-s"), std::string::npos);
  EXPECT_NE(refused({"stray"}).find("stray"), std::string::npos);
}

TEST(CliLayer, RefusesAValueOfTheWrongTypeNamingTheOption) {
  const std::string e = refused({"--timeout-s", "abc"});
  EXPECT_NE(e.find("--timeout-s"), std::string::npos) << e;
  EXPECT_NE(e.find("'abc' is not a number"), std::string::npos) << e;
  const std::string i = refused({"--save-every", "2.5"});
  EXPECT_NE(i.find("--save-every"), std::string::npos) << i;
  EXPECT_NE(i.find("'2.5' is not an integer"), std::string::npos) << i;
  EXPECT_NE(refused({"--seed", "-1"}).find("--seed"), std::string::npos);
  EXPECT_NE(refused({"--clock", "fast"}).find("--clock"), std::string::npos);
}

TEST(CliLayer, RefusesAValueOutOfRangeNamingTheOption) {
  const std::string e = refused({"--timeout-s", "-1"});
  EXPECT_NE(e.find("--timeout-s"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(refused({"--save-every", "1001"}).find("--save-every"), std::string::npos);
  EXPECT_NE(refused({"--hours", "0"}).find("--hours: '0' is out of range (> 0)"),
            std::string::npos);
}

TEST(CliLayer, RefusesAnOptionWithoutItsValue) {
  EXPECT_NE(refused({"--world"}).find("--world"), std::string::npos);
}

}  // namespace
