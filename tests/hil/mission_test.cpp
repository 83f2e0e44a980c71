// parallax-hil missions: parallax-sim and the firmware as separate processes on the
// user-space CAN bus, the camera channel and the lockstep clock.
//
// The firmware is parallax-fw with models/policy_dqn.pxpl; when either is missing every
// mission test fails (a build that cannot run the real firmware must not pass as one that
// did). $PARALLAX_HIL_FIRMWARE names another firmware explicitly, with $PARALLAX_HIL_OPTIONS
// appended to every parallax-hil command line, e.g. "--fw-arg --policy --fw-arg FILE".
// Only when that is the scripted stand-in parallax-drive do the assertions that only the real
// firmware can satisfy (deadline misses, heap allocations, supervisor states) give way to
// checking that those fields are present and null ("not measured").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "hal/linux/udp_can_bus.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string firmware() {
  if (const char* env = std::getenv("PARALLAX_HIL_FIRMWARE"); env != nullptr && *env != '\0')
    return env;
  std::string fw = PARALLAX_FW_BIN;
  const std::string policy = std::string(PARALLAX_MODELS_DIR) + "/policy_dqn.pxpl";
  if (!fw.empty() && access(fw.c_str(), X_OK) == 0 && fs::exists(policy)) return fw;
  return {};  // no fallback: mission() fails the test
}

bool real_firmware() {
  return fs::path(firmware()).filename().string().find("drive") == std::string::npos;
}

std::string extra_options() {
  const char* env = std::getenv("PARALLAX_HIL_OPTIONS");
  return env != nullptr ? env : "";
}

struct MissionRun {
  int exit_code = -1;
  json report;
  std::string dir;
};

// One mission into PARALLAX_HIL_OUT/<tag>; extra options appended to the command line.
MissionRun mission(const std::string& tag, const std::string& options) {
  MissionRun r;
  r.dir = std::string(PARALLAX_HIL_OUT) + "/" + tag;
  fs::remove_all(r.dir);
  if (firmware().empty()) {
    ADD_FAILURE() << "parallax-fw (" << PARALLAX_FW_BIN << ") is not built or "
                  << PARALLAX_MODELS_DIR << "/policy_dqn.pxpl is missing";
    return r;
  }
  const std::string cmd = std::string(PARALLAX_HIL_BIN) + " --quiet --sim " + PARALLAX_SIM_BIN +
                          " --firmware " + firmware() + " --models " + PARALLAX_MODELS_DIR +
                          " --out " + r.dir + " " + options + " " + extra_options() + " > " +
                          r.dir + ".txt 2>&1";
  fs::create_directories(fs::path(r.dir).parent_path());
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(r.dir + "/report.json");
  if (f) r.report = json::parse(f, nullptr, false);
  return r;
}

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string channel(const char* tag) {
  return std::string(tag) + std::to_string(getpid());
}

// A WHEEL_CMD key file (firmware/can/SECOC.md) with fixed bytes and the given mode.
std::string key_file(const std::string& name, fs::perms mode) {
  std::string path = std::string(PARALLAX_HIL_OUT) + "/" + name;
  fs::create_directories(PARALLAX_HIL_OUT);
  fs::remove(path);
  std::ofstream(path, std::ios::binary) << "parallax-hil-key";  // 16 bytes, for tests only
  fs::permissions(path, mode);
  return path;
}

// A paper6x6 mission per test (ctest runs each test as its own process, so sharing one
// would not save time), in a folder named after the test so that tests run in parallel
// do not share outputs. The report's completeness, the firmware's counters and whether the
// policy reached the goal are separate tests, so a failure says which it is.
class HilPaper6x6 : public ::testing::Test {
 protected:
  static MissionRun run() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return mission(
        std::string("paper6x6_") + info->name(),
        "--world paper6x6 --clock lockstep --can udp --timeout-s 60 --channel " + channel("m"));
  }
};

TEST_F(HilPaper6x6, ReportHasEveryFieldAndEveryPicture) {
  const MissionRun r = run();
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  for (const char* k :
       {"outcome", "time_s", "path_length_m", "path_ratio", "min_clearance_m", "deadline_misses",
        "dropped_frames", "heap_allocs_after_init", "can_frames", "can_errors", "latency_us",
        "e2e_latency_us", "world", "seed", "clock", "can", "supervisor"})
    EXPECT_TRUE(r.report.contains(k)) << k;
  EXPECT_EQ(r.report["world"], "paper6x6");
  EXPECT_EQ(r.report["clock"], "lockstep");
  EXPECT_GT(r.report["can_frames"].get<double>(), 1000);
  EXPECT_EQ(r.report["can_errors"], 0);
  EXPECT_GT(r.report["path_length_m"].get<double>(), 1.0);
  for (const char* f : {"can.log", "map.png", "frames.png", "latency.png", "sim.json"})
    EXPECT_TRUE(fs::exists(r.dir + "/" + f)) << f;
  // The firmware declares arrival by odometry 0.1 m inside the world's 0.25 m, so that drift
  // does not leave it stopped just outside the radius the simulator scores.
  std::ifstream ff(r.dir + "/firmware.json");
  const json fw = json::parse(ff, nullptr, false);
  ASSERT_TRUE(fw.is_object());
  EXPECT_DOUBLE_EQ(fw["parameters"]["goal-radius-m"].get<double>(), 0.15);
  // The shipped policy reads the sector memory: no grid files, no grid maps.
  EXPECT_TRUE(r.report["outputs"]["grid_dir"].is_null());
  EXPECT_TRUE(r.report["outputs"]["grid_maps"].empty());
  EXPECT_FALSE(fs::exists(r.dir + "/grid"));
}

// A policy flagged for the occupancy grid and subgoals (the plumbing weights of
// parallax_make_test_policy --grid, not a trained one): the firmware writes its grid, and
// parallax-hil draws it under map.png and a map per snapshot.
TEST(HilMission, AGridPolicysGridIsDrawnAtTheEndAndAtTheSnapshots) {
  if (!real_firmware()) GTEST_SKIP() << "parallax-drive has no grid";
  const std::string out = std::string(PARALLAX_HIL_OUT) + "/grid_policy";
  fs::create_directories(out);
  const std::string policy = out + ".pxpl";
  ASSERT_EQ(
      std::system((std::string(PARALLAX_MAKE_TEST_POLICY_BIN) + " " + policy + " --grid").c_str()),
      0);
  // paper6x6 keeps the plumbing policy clear of contact for 10 s or more (it drives a
  // random-weight network): one snapshot at 5 s, and the mission ends at 9 s, before a
  // second one.
  const MissionRun r =
      mission("grid_policy", "--world paper6x6 --timeout-s 9 --channel " + channel("g") +
                                 " --fw-arg --policy --fw-arg " + policy +
                                 " --fw-arg --grid-snapshot-every-s --fw-arg 5");
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  EXPECT_EQ(r.report["heap_allocs_after_init"], 0);
  EXPECT_EQ(r.report["deadline_misses"], 0);
  EXPECT_EQ(r.report["outputs"]["grid_dir"], r.dir + "/grid");
  for (const char* f : {"grid/grid_end.pgm", "grid/grid_end.json", "grid/grid_t005.pgm",
                        "grid/grid_t005.json", "map.png", "map_t005.png", "frames.png"})
    EXPECT_TRUE(fs::exists(r.dir + "/" + f)) << f;
  ASSERT_EQ(r.report["outputs"]["grid_maps"].size(), 1U);
  EXPECT_EQ(r.report["outputs"]["grid_maps"][0], r.dir + "/map_t005.png");
}

// Decision lines of a mission's telemetry.jsonl.
std::vector<json> decision_lines(const std::string& dir) {
  std::vector<json> out;
  std::ifstream f(dir + "/telemetry.jsonl");
  for (std::string line; std::getline(f, line);) {
    json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.value("kind", "") == "decision") out.push_back(std::move(j));
  }
  return out;
}

// Two reactive walkers with the shipped grid policy: the simulator writes where each walker
// walked into trajectory.json (parallax-hil draws it on map.png), a pose every step from
// t = 0; the firmware, not tracking people, writes no "people".
TEST(HilMission, ReactiveWalkersWalkedPathsAreInTheTrajectory) {
  if (!real_firmware()) GTEST_SKIP() << "the grid policy needs parallax-fw";
  const MissionRun r =
      mission("walkers",
              "--world random:9002,moving=2,walkers=reactive --timeout-s 6 --save-every 0 "
              "--channel " +
                  channel("w") + " --fw-arg --policy --fw-arg " + PARALLAX_MODELS_DIR +
                  "/policy_dqn_grid.pxpl");
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  std::ifstream tf(r.dir + "/trajectory.json");
  const json traj = json::parse(tf, nullptr, false);
  ASSERT_TRUE(traj.is_object() && traj.contains("walkers")) << "no walkers in trajectory.json";
  ASSERT_EQ(traj["walkers"].size(), 2U);
  for (const json& w : traj["walkers"]) {
    EXPECT_GT(w["id"].get<int>(), 0);
    const double step_s = w["step_s"].get<double>();
    ASSERT_GT(step_s, 0.0);
    EXPECT_NEAR(static_cast<double>(w["poses"].size()) * step_s, 6.0, 0.5);
    EXPECT_EQ(w["poses"][0].size(), 3U);  // x, y, yaw
  }
  const std::vector<json> decisions = decision_lines(r.dir);
  ASSERT_GT(decisions.size(), 30U);
  for (const json& d : decisions)
    EXPECT_FALSE(d.contains("people")) << d.dump();
}

// The same world with the firmware's person tracker (--people on): every decision line
// carries "people", and the tracker follows a walker: a confirmed, walking track within
// 0.5 m of where a walker truly was at that decision's time (the odometry frame is the
// world frame up to drift), with nothing allocated after init.
TEST(HilMission, TrackedPeopleFollowTheWalkersInTheTelemetry) {
  if (!real_firmware()) GTEST_SKIP() << "the person tracker needs parallax-fw";
  const MissionRun r =
      mission("walkers_people",
              "--world random:9002,moving=2,walkers=reactive --timeout-s 6 "
              "--save-every 0 --channel " +
                  channel("p") + " --fw-arg --policy --fw-arg " + PARALLAX_MODELS_DIR +
                  "/policy_dqn_grid.pxpl --fw-arg --people --fw-arg on");
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  EXPECT_EQ(r.report["heap_allocs_after_init"], 0);
  EXPECT_EQ(r.report["deadline_misses"], 0);
  std::ifstream tf(r.dir + "/trajectory.json");
  const json traj = json::parse(tf, nullptr, false);
  ASSERT_TRUE(traj.is_object() && traj.contains("walkers"));
  const std::vector<json> decisions = decision_lines(r.dir);
  ASSERT_GT(decisions.size(), 30U);
  int followed = 0;
  for (const json& d : decisions) {
    ASSERT_TRUE(d.contains("people") && d["people"].is_array()) << d.dump();
    const double t = d["t"].get<double>();
    for (const json& p : d["people"]) {
      const double speed = std::hypot(p["vx"].get<double>(), p["vy"].get<double>());
      if (!p["confirmed"].get<bool>() || speed < 0.3 || p["sigma"].get<double>() > 0.5) continue;
      for (const json& w : traj["walkers"]) {
        const auto k = static_cast<std::size_t>(std::lround(t / w["step_s"].get<double>()));
        if (k >= w["poses"].size()) continue;
        const json& q = w["poses"][k];
        if (std::hypot(q[0].get<double>() - p["x"].get<double>(),
                       q[1].get<double>() - p["y"].get<double>()) < 0.5)
          ++followed;
      }
    }
  }
  EXPECT_GT(followed, 10) << "decisions with a walking track on a walker";
}

// The shipped motion policy (models/policy_dqn_motion.pxpl: twelve inputs, people tracked from
// its flags): every decision line carries the five closing speeds, each in [0, 3] m/s, and
// walkers coming at the robot show as a positive closing speed; nothing allocated after init.
TEST(HilMission, AMotionPolicySeesTheWalkersClosingIn) {
  if (!real_firmware()) GTEST_SKIP() << "the motion state needs parallax-fw";
  const MissionRun r = mission("walkers_motion",
                               "--world random:9001,moving=4,walks=cross,walkers=reactive "
                               "--timeout-s 8 --save-every 0 --channel " +
                                   channel("m") + " --fw-arg --policy --fw-arg " +
                                   PARALLAX_MODELS_DIR + "/policy_dqn_motion.pxpl");
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  EXPECT_EQ(r.report["heap_allocs_after_init"], 0);
  EXPECT_EQ(r.report["deadline_misses"], 0);
  const std::vector<json> decisions = decision_lines(r.dir);
  ASSERT_GT(decisions.size(), 30U);
  int closing = 0;
  for (const json& d : decisions) {
    ASSERT_TRUE(d.contains("closing_mps") && d["closing_mps"].size() == 5U) << d.dump();
    ASSERT_TRUE(d.contains("people")) << d.dump();
    double most = 0.0;
    for (const json& c : d["closing_mps"]) {
      EXPECT_GE(c.get<double>(), 0.0);
      EXPECT_LE(c.get<double>(), 3.0);
      most = std::max(most, c.get<double>());
    }
    closing += most > 0.2 ? 1 : 0;
  }
  EXPECT_GT(closing, 0) << "no decision saw a walker closing in";
}

TEST_F(HilPaper6x6, FirmwareMissesNoDeadlineAndAllocatesNothingAfterInit) {
  const MissionRun r = run();
  ASSERT_TRUE(r.report.is_object());
  if (!real_firmware()) {
    EXPECT_TRUE(r.report["deadline_misses"].is_null());
    EXPECT_TRUE(r.report["heap_allocs_after_init"].is_null());
    GTEST_SKIP() << "parallax-drive stands in for parallax-fw: nothing to check";
  }
  EXPECT_EQ(r.report["deadline_misses"], 0);
  EXPECT_EQ(r.report["heap_allocs_after_init"], 0);
  // Without --dds no thread of parallax-fw allocates either: the task threads above, and the
  // telemetry drain, which writes a diagnostics line every second (it used to allocate for
  // each one, through glibc's printf, telemetry_test.cpp).
  EXPECT_EQ(r.report["heap_allocs_after_init_all_threads"], 0);
  EXPECT_TRUE(r.report["e2e_latency_us"].is_object());
  EXPECT_TRUE(r.report["latency_us"].is_object() && !r.report["latency_us"].empty());
  EXPECT_TRUE(r.report["missing_from_firmware"].empty()) << r.report["missing_from_firmware"];
}

TEST_F(HilPaper6x6, GoalReached) {
  const MissionRun r = run();
  ASSERT_TRUE(r.report.is_object());
  EXPECT_EQ(r.report["outcome"], "goal") << r.report["sim_report"].dump();
  EXPECT_EQ(r.exit_code, 0);
  if (r.report["outcome"] == "goal") {
    EXPECT_GE(r.report["path_ratio"].get<double>(), 1.0);
    EXPECT_LT(r.report["path_ratio"].get<double>(), 2.0);
  }
}

// A Gazebo SDF world (tests/sim/world/sdf/room_1_6.sdf: a pillar on the start-goal line and
// two crates; start and goal from its side file) is driven like any other world, to the goal
// (14 s simulated, about 7 s wall).
TEST(HilMission, AGazeboSdfWorldIsDrivenToTheGoal) {
  const MissionRun r =
      mission("sdf_room", std::string("--world sdf:") + PARALLAX_SDF_ROOM +
                              " --timeout-s 40 --save-every 0 --channel " + channel("s"));
  ASSERT_TRUE(r.report.is_object()) << bytes_of(r.dir + ".txt");
  EXPECT_EQ(r.report["world"], std::string("sdf:") + PARALLAX_SDF_ROOM);
  EXPECT_EQ(r.report["outcome"], "goal") << r.report["sim_report"].dump();
  EXPECT_EQ(r.exit_code, 0);
  // the loader's warnings reach the user: the file includes Gazebo's sun and ground plane
  EXPECT_NE(bytes_of(r.dir + ".txt").find("warning: include skipped"), std::string::npos);
}

// A Gazebo world written by others: DART's pendulum on its base (Debian's dart-doc), with our
// start and goal beside the base's plate; the pole and the pendulum are in view all the way
// (7.8 s simulated, about 4 s wall). Across the plate the mission ends in a collision: the
// 2 cm plate is an obstacle the camera does not see (WORLD_FORMAT.md, "Known limits").
TEST(HilMission, ADartSdfWorldFromDebianIsDrivenToTheGoal) {
  const std::string world = std::string(PARALLAX_DART_SDF_DIR) + "/double_pendulum_with_base.world";
  ASSERT_TRUE(fs::exists(world)) << world << ": install Debian's dart-doc";
  const MissionRun r = mission("sdf_dart", "--world sdf:" + world +
                                               ",start=-2:1.2,goal=2:1.2 --timeout-s 30 "
                                               "--save-every 0 --channel " +
                                               channel("d"));
  ASSERT_TRUE(r.report.is_object()) << bytes_of(r.dir + ".txt");
  EXPECT_EQ(r.report["outcome"], "goal") << r.report["sim_report"].dump();
  EXPECT_EQ(r.exit_code, 0);
}

TEST(HilMission, SameWorldAndSeedGiveAByteIdenticalCanLog) {
  // Runs one after the other on the same bus name, so that even the interface column of
  // the two candump logs is the same.
  const std::string name = channel("d");
  // A fixed key for both runs: the MACs are deterministic given the key (SECOC.md).
  const std::string key = key_file("det.key", fs::perms::owner_read | fs::perms::owner_write);
  const std::string opts = "--world random --seed 7 --timeout-s 6 --save-every 0 --can-key " + key +
                           " --channel " + name;
  const MissionRun a = mission("det_a", opts);
  // The second paced (parallax-sim --max-speed): slower on the wall clock, the same run.
  const MissionRun b = mission("det_b", opts + " --sim-arg --max-speed --sim-arg 4");
  ASSERT_TRUE(a.report.is_object() && b.report.is_object());
  EXPECT_GE(b.report["wall_s"].get<double>(), b.report["time_s"].get<double>() / 4.0);
  EXPECT_EQ(a.report["world"], "random:7");
  const std::string log_a = bytes_of(a.dir + "/can.log");
  EXPECT_GT(log_a.size(), 10000U);
  EXPECT_TRUE(log_a == bytes_of(b.dir + "/can.log")) << "the two candump logs differ";
  EXPECT_EQ(a.report["sim_report"]["image_hash"], b.report["sim_report"]["image_hash"]);
}

// Another bus whose name shares the mission's UDP port block (m25469 and m25472 do), busy
// all along: here a thread that sends its frames to every port of the block about 3000
// times a second, what a second mission's simulator and firmware do at 15 times real time.
// The lockstep run is byte for byte the one without it. Before the kernel drop of other
// buses' datagrams (udp_can_bus.hpp) they were queued ahead of the mission's frames, a
// node's receive() stopped after 64 of them, and frames were read ticks late: two missions
// run at once on m25469 and m25472 reached the goal at 35.41 s and 34.56 s.
TEST(HilMission, ABusySharingBusChangesNothingInALockstepRun) {
  using hal::linux_backend::UdpCanBus;
  const std::string name = channel("b");
  std::string other;
  for (int i = 0; i < 100000 && other.empty(); ++i) {
    const std::string candidate = name + "-" + std::to_string(i);
    if (UdpCanBus::base_port(candidate) == UdpCanBus::base_port(name)) other = candidate;
  }
  ASSERT_FALSE(other.empty());
  const std::string key = key_file("busy.key", fs::perms::owner_read | fs::perms::owner_write);
  const std::string opts =
      "--world paper6x6 --timeout-s 6 --save-every 0 --can-key " + key + " --channel " + name;
  const MissionRun quiet = mission("shared_quiet", opts);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> sent{0};
  std::thread busy([&] {
    UdpCanBus bus(other);
    if (!bus.is_open()) return;
    const std::uint8_t d[8] = {};
    const hal::CanFrame f = hal::make_frame(0x181, d, sizeof(d));
    while (!stop.load()) {
      if (bus.send(f) == hal::CanStatus::kOk) sent.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  });
  const MissionRun shared = mission("shared_busy", opts);
  stop = true;
  busy.join();
  ASSERT_TRUE(quiet.report.is_object() && shared.report.is_object());
  EXPECT_GT(sent.load(), 1000U) << "the other bus was not busy";
  EXPECT_EQ(quiet.report["time_s"], shared.report["time_s"]);
  const std::string log = bytes_of(quiet.dir + "/can.log");
  EXPECT_GT(log.size(), 10000U);
  EXPECT_TRUE(log == bytes_of(shared.dir + "/can.log")) << "the two candump logs differ";
  EXPECT_TRUE(bytes_of(quiet.dir + "/trajectory.json") ==
              bytes_of(shared.dir + "/trajectory.json"));
  EXPECT_TRUE(bytes_of(quiet.dir + "/telemetry.jsonl") ==
              bytes_of(shared.dir + "/telemetry.jsonl"));
}

// A key file others may read is refused by both processes: the firmware refuses the
// mission, the motor controllers refuse every command, and the robot does not move.
TEST(HilMission, AKeyFileOthersCanReadIsRefusedAndTheRobotStaysStill) {
  const std::string key = key_file("open.key", fs::perms::owner_read | fs::perms::owner_write |
                                                   fs::perms::group_read | fs::perms::others_read);
  const MissionRun r = mission("open_key",
                               "--world paper6x6 --timeout-s 3 --save-every 0 "
                               "--can-key " +
                                   key + " --channel " + channel("o"));
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.report["path_length_m"].get<double>(), 1e-6);
  const std::string sim_log = bytes_of(r.dir + "/sim.txt");
  EXPECT_NE(sim_log.find("mode 0644: group or others may access it"), std::string::npos) << sim_log;
  if (real_firmware()) {
    EXPECT_EQ(r.report["exit_codes"]["firmware"], 5);
    EXPECT_EQ(r.report["firmware_outcome"], "can_key_refused");
  }
}

TEST(HilMission, KillingTheSimulatorStopsTheFirmwareSafely) {
  const MissionRun r = mission("kill",
                               "--world paper6x6 --timeout-s 30 --kill-sim-at-s 3 "
                               "--save-every 0 --channel " +
                                   channel("k"));
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  EXPECT_EQ(r.report["outcome"], "sim_killed");
  EXPECT_NE(r.exit_code, 0);
  ASSERT_TRUE(r.report.contains("sim_killed"));
  EXPECT_GE(r.report["sim_killed"]["at_sim_s"].get<double>(), 3.0);
  // The firmware noticed by itself: parallax-hil did not have to signal it (128 + 15/9).
  const int fw_exit = r.report["exit_codes"]["firmware"].get<int>();
  EXPECT_GE(fw_exit, 0);
  EXPECT_NE(fw_exit, 128 + 15);
  EXPECT_NE(fw_exit, 128 + 9);
  if (real_firmware()) {
    // SAFE_STOP (cause clock_lost: zero commands, enable off) within 3 control periods
    // (30 ms at 100 Hz) of the last sim time it saw.
    const auto& k = r.report["sim_killed"];
    EXPECT_EQ(k["safe_state"], "SAFE_STOP") << r.report["supervisor"].dump();
    ASSERT_TRUE(k["safe_stop_delay_s"].is_number()) << r.report["supervisor"].dump();
    EXPECT_LE(k["safe_stop_delay_s"].get<double>(), 0.030 + 1e-9);
  } else {
    GTEST_LOG_(INFO) << "parallax-drive has no supervisor: SAFE_STOP assertion skipped";
  }
}

// firmware/exec/SAFETY.md, operator reset: the simulator's operator node presses the e-stop
// at 3 s and releases it at 4 s, and sends an authenticated OP_RESET at 3.5 s (button still
// pressed: refused) and at 5 s (released, robot still: accepted), each numbered in the
// firmware's trip, which the node learnt from the firmware's syncs (neither is refused by
// SecOC: reset_frames_rejected 0). The robot stops, stays
// stopped through the release, and resumes only after the second reset; it still reaches the
// goal.
TEST(HilMission, OperatorResetLeavesSafeStopOnlyWhenSafeAndTheMissionResumes) {
  const std::string scenario = std::string(PARALLAX_HIL_OUT) + "/operator_reset.json";
  fs::create_directories(PARALLAX_HIL_OUT);
  std::ofstream(scenario) << R"({"faults": [
    {"kind": "operator_estop", "start_s": 3.0, "end_s": 4.0},
    {"kind": "operator_reset", "start_s": 3.5, "end_s": 3.6},
    {"kind": "operator_reset", "start_s": 5.0, "end_s": 5.1}]})";
  const MissionRun r = mission("operator_reset",
                               "--world random:505 --timeout-s 60 --save-every 0 "
                               "--faults " +
                                   scenario + " --channel " + channel("r"));
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  ASSERT_TRUE(real_firmware()) << "needs parallax-fw's supervisor";
  EXPECT_EQ(r.report["outcome"], "goal") << r.report["sim_report"].dump();
  const json& fw = r.report["firmware_report"];
  ASSERT_TRUE(fw.is_object());
  const json& sup = fw["supervisor"];
  EXPECT_EQ(sup["cause_counts"].value("reset_refused", 0), 1) << sup.dump();
  EXPECT_EQ(sup["cause_counts"].value("operator_reset", 0), 1) << sup.dump();
  EXPECT_EQ(sup["reset_refused_by"], "estop");
  EXPECT_EQ(fw["control"]["reset_frames"], 2);
  EXPECT_EQ(fw["control"]["reset_frames_rejected"], 0);
  // SAFE_STOP (estop) at 3 s, READY (operator_reset) at 5 s, then RUN and the goal.
  double stop_s = -1.0;
  double reset_s = -1.0;
  double restart_s = -1.0;
  for (const json& h : sup["history"]) {
    if (h["to"] == "SAFE_STOP" && h["cause"] == "estop") stop_s = h["t_s"].get<double>();
    if (h["to"] == "READY" && h["cause"] == "operator_reset") reset_s = h["t_s"].get<double>();
    if (h["to"] == "RUN" && reset_s > 0.0 && restart_s < 0.0) restart_s = h["t_s"].get<double>();
  }
  EXPECT_GE(stop_s, 3.0) << sup.dump();
  EXPECT_LE(stop_s, 3.05) << sup.dump();
  EXPECT_GE(reset_s, 5.0) << sup.dump();
  EXPECT_LE(reset_s, 5.05) << sup.dump();
  EXPECT_GT(restart_s, reset_s) << sup.dump();
}

// --hold-until-reset, as the packaged service runs the firmware (docs/deployment.md): a
// start (a restart by systemd included) holds SAFE_STOP with every cause healthy, drives
// nothing until the operator's reset at 3 s, then resumes and reaches the goal.
TEST(HilMission, AFirmwareHeldUntilResetDrivesOnlyAfterTheOperatorReset) {
  const std::string scenario = std::string(PARALLAX_HIL_OUT) + "/held_reset.json";
  fs::create_directories(PARALLAX_HIL_OUT);
  std::ofstream(scenario) << R"({"faults": [
    {"kind": "operator_reset", "start_s": 3.0, "end_s": 3.1}]})";
  const MissionRun r = mission("held_reset",
                               "--world random:505 --timeout-s 60 --save-every 0 "
                               "--fw-arg --hold-until-reset --faults " +
                                   scenario + " --channel " + channel("h"));
  ASSERT_TRUE(r.report.is_object()) << "no report; see " << r.dir << ".txt";
  ASSERT_TRUE(real_firmware()) << "needs parallax-fw's supervisor";
  EXPECT_EQ(r.report["outcome"], "goal") << r.report["sim_report"].dump();
  const json& sup = r.report["firmware_report"]["supervisor"];
  ASSERT_TRUE(sup.is_object());
  EXPECT_EQ(sup["cause_counts"].value("operator_reset", 0), 1) << sup.dump();
  double held_s = -1.0;
  double reset_s = -1.0;
  double first_run_s = -1.0;
  for (const json& h : sup["history"]) {
    const double t = h["t_s"].get<double>();
    if (h["to"] == "SAFE_STOP" && h["cause"] == "estop" && held_s < 0.0) held_s = t;
    if (h["to"] == "READY" && h["cause"] == "operator_reset") reset_s = t;
    if (h["to"] == "RUN" && first_run_s < 0.0) first_run_s = t;
  }
  EXPECT_GE(held_s, 0.0) << sup.dump();
  EXPECT_LT(held_s, 0.1) << sup.dump();  // the first control cycle
  EXPECT_GE(reset_s, 3.0) << sup.dump();
  EXPECT_LE(reset_s, 3.05) << sup.dump();
  EXPECT_GT(first_run_s, reset_s) << sup.dump();  // no RUN before the reset
}

}  // namespace
