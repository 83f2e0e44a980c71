// parallax-fw's wiring and run on a fake board (lockstep kind, a clock the run moves, a CAN
// bus that never answers, a camera that never delivers): the shipped models are wired, the
// run ends by the time limit or the simulator's orderly end, and the outcome follows.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "fakes.hpp"
#include "firmware/main/fw_config.hpp"
#include "firmware/main/fw_mission.hpp"

namespace parallax::fw {
namespace {

using app::testing::FakeCanBus;

// A simulator's clock that ends the run in order at `end_ns` (0: never).
class SimClock final : public hal::Clock {
 public:
  explicit SimClock(hal::TimeNs end_ns) : end_ns_(end_ns) {}
  [[nodiscard]] hal::TimeNs now_ns() const override { return now_; }
  bool sleep_until_ns(hal::TimeNs deadline_ns) override {
    if (end_ns_ > 0 && deadline_ns >= end_ns_) {
      ended_ = true;
      return false;
    }
    if (deadline_ns > now_) now_ = deadline_ns;
    return true;
  }
  [[nodiscard]] bool ended() const { return ended_; }

 private:
  hal::TimeNs end_ns_;
  hal::TimeNs now_ = 0;
  bool ended_ = false;
};

// The shipped calibration's geometry, no frames.
class DarkCamera final : public hal::StereoCamera {
 public:
  explicit DarkCamera(hal::ImageGeometry g) : g_(g) {}
  [[nodiscard]] hal::ImageGeometry geometry() const override { return g_; }
  hal::CameraStatus capture(hal::StereoFrameBuffers /*buffers*/, hal::StereoFrameInfo& /*info*/,
                            hal::TimeNs /*timeout_ns*/) override {
    return hal::CameraStatus::kNoFrame;
  }

 private:
  hal::ImageGeometry g_;
};

class FakeBoard final : public hal::Board {
 public:
  FakeBoard(hal::TimeNs end_ns, hal::ImageGeometry g) : clock_(end_ns), camera_(g) {}
  hal::Clock& clock() override { return clock_; }
  hal::CanBus& can() override { return can_; }
  hal::StereoCamera& camera() override { return camera_; }
  hal::Clock& profiling_clock() override { return profiling_; }
  [[nodiscard]] hal::ClockKind clock_kind() const override { return hal::ClockKind::kLockstep; }
  [[nodiscard]] hal::ClockLoss clock_loss() const override {
    return clock_.ended() ? hal::ClockLoss::kShutdown : hal::ClockLoss::kNone;
  }
  FakeCanBus can_;

 private:
  SimClock clock_;
  DarkCamera camera_;
  app::testing::FakeClock profiling_;
};

Options options(std::vector<std::string> args) {
  args.insert(args.begin(), {"parallax-fw", "--start", "0.5", "0.5", "0.785", "--goal", "5.5",
                             "5.5", "--models", PARALLAX_MODELS_DIR, "--quiet"});
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  Options o;
  std::string err;
  EXPECT_EQ(parse_options(static_cast<int>(argv.size()), argv.data(), o, err), ParseResult::kOk)
      << err;
  return o;
}

// Loads the shipped models and wires the tasks on `board`.
std::unique_ptr<Mission> wired(const Options& o, hal::Board& board) {
  auto m = std::make_unique<Mission>(safety_config(o));
  const app::ModelPaths paths{o.detector.c_str(), o.policy.c_str(), o.calibration.c_str()};
  EXPECT_TRUE(m->models.load(paths)) << m->models.error();
  can::SecOcKey key{};
  key.fill(0x5a);
  const Refusal r = wire_tasks(o, board, 1, *m, key);
  EXPECT_EQ(r.exit_code, kExitOk) << r.message;
  EXPECT_EQ(key[0], 0);  // handed to the control task, then wiped
  return m;
}

// The refusal wire_tasks gives `o` on `board` (its models loaded, a key of ones).
Refusal refusal_of(const Options& o, hal::Board& board) {
  Mission m(safety_config(o));
  const app::ModelPaths paths{o.detector.c_str(), o.policy.c_str(), o.calibration.c_str()};
  EXPECT_TRUE(m.models.load(paths)) << m.models.error();
  can::SecOcKey key{};
  key.fill(1);
  return wire_tasks(o, board, 1, m, key);
}

constexpr hal::ImageGeometry kShipped{320, 240};  // models/camera_sim.yaml

TEST(FwMission, ARunEndsAtItsTimeLimitOnTheFirmwareClock) {
  FakeBoard board(0, kShipped);
  const Options o = options({"--duration-s", "1.5"});
  auto m = wired(o, board);
  ASSERT_NE(m->control, nullptr);
  RunFacts facts = base_facts(o);
  const RunEnd end = run(o, board, 1, *m, facts);
  finish_facts(end, *m, facts);
  EXPECT_EQ(facts.outcome, "time_limit") << facts.message;
  EXPECT_EQ(facts.exit_code, kExitOk);
  EXPECT_EQ(facts.executive, "cyclic");
  EXPECT_NEAR(facts.firmware_time_s, 1.5, 0.02);
  EXPECT_GE(m->control->counters().cycles, 149U);  // 100 Hz
  EXPECT_GE(m->perception->counters().jobs, 14U);  // 10 Hz, no frame each time
  EXPECT_EQ(m->perception->counters().decisions, 0U);
  EXPECT_GT(board.can_.sent(), 100U);  // wheel commands every cycle
  // No wheel feedback: the supervisor never left BOOT, so every command is zero, enable off.
  EXPECT_FALSE(m->control->last_command().enable);
  EXPECT_EQ(m->control->last_command().left_omega_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(facts.feedback_timeout_ms, 100.0);
  EXPECT_FALSE(facts.band_helper);  // one CPU: no helper
}

TEST(FwMission, NoWheelFeedbackEndsInASafetyStopWhenTheSimulatorEnds) {
  FakeBoard board(4 * hal::kNsPerS, kShipped);  // the supervisor's boot wait is 2 s
  const Options o = options({});
  auto m = wired(o, board);
  RunFacts facts = base_facts(o);
  const RunEnd end = run(o, board, 1, *m, facts);
  finish_facts(end, *m, facts);
  EXPECT_EQ(end.loss, hal::ClockLoss::kShutdown);
  EXPECT_EQ(facts.outcome, "safe_stop") << facts.message;
  EXPECT_EQ(facts.exit_code, kExitStopped);
  EXPECT_EQ(facts.clock_loss, "shutdown");
  EXPECT_EQ(facts.clock_losses, 0U);  // an orderly end is not a lost clock
  const std::string report = report_json(facts, run_parts(*m, board));
  EXPECT_NE(report.find("\"outcome\":\"safe_stop\""), std::string::npos);
  EXPECT_NE(report.find("\"parameters\":{\"profile\":\"deployed\""), std::string::npos);
}

// --secoc-trip-file (firmware/can/SECOC.md, "Trips and synchronisation"): each run takes
// the next trip from the file, stored before its first command, and its first frame is the
// sync of that trip's first value; without the option the trip is 1. A file others may
// read refuses the mission, pointing at the option.
TEST(FwMission, EachRunTakesTheNextTripFromTheTripFileBeforeItsFirstCommand) {
  const std::string dir = ::testing::TempDir() + "fw_trip_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string trip = dir + "/fw.trip";
  for (std::uint32_t run_no = 1; run_no <= 2; ++run_no) {
    FakeBoard board(0, kShipped);
    const Options o = options({"--secoc-trip-file", trip, "--duration-s", "0.05"});
    auto m = wired(o, board);
    ASSERT_NE(m->control, nullptr);
    EXPECT_EQ(m->control->command_trip(), run_no);
    std::string stored;
    std::getline(std::ifstream(trip), stored);
    EXPECT_EQ(stored, std::to_string(run_no));
    EXPECT_EQ(board.can_.sent(), 0U);  // stored before anything was sent
    RunFacts facts = base_facts(o);
    (void)run(o, board, 1, *m, facts);
    ASSERT_EQ(board.can_.syncs(), 1U);  // 5 cycles: the trip's first value only
    EXPECT_EQ(can::secoc_sync_freshness(board.can_.last_sync()), can::secoc_trip_start(run_no));
  }
  {
    FakeBoard board(0, kShipped);
    auto m = wired(options({}), board);
    EXPECT_EQ(m->control->command_trip(), 1U);
  }
  ASSERT_EQ(::chmod(trip.c_str(), 0644), 0);
  FakeBoard board(0, kShipped);
  const Options o = options({"--secoc-trip-file", trip});
  const Refusal r = refusal_of(o, board);
  EXPECT_EQ(r.exit_code, kExitKey);
  EXPECT_NE(r.message.find(trip), std::string::npos) << r.message;
  EXPECT_STREQ(r.see, "--secoc-trip-file");
  std::string stored;
  std::getline(std::ifstream(trip), stored);
  EXPECT_EQ(stored, "2");  // a refused file is left as it was
  std::filesystem::remove_all(dir);
}

TEST(FwMission, ACameraThatDoesNotFitTheCalibrationRefusesTheMission) {
  FakeBoard board(0, {64, 48});
  const Options o = options({});
  const Refusal r = refusal_of(o, board);
  EXPECT_EQ(r.exit_code, kExitModels);
  EXPECT_NE(r.message.find("calibration"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(o.policy), std::string::npos) << r.message;
}

TEST(FwMission, AMissingModelFileIsRefusedBeforeTheBoard) {
  const Options o = options({"--policy", "/nonexistent/policy.pxpl"});
  Mission m(safety_config(o));
  can::SecOcKey key{};
  const Refusal r = load_models(o, m, key);
  EXPECT_EQ(r.exit_code, kExitModels);
  EXPECT_NE(r.message.find("/nonexistent/policy.pxpl"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace parallax::fw
