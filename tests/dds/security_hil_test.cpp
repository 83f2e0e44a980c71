// DDS Security in a HIL mission (parallax-hil, lockstep, paper6x6) with
// parallax-fw --dds-security KEYSTORE/enclaves/firmware, keystores from
// tools/keystore/keystore.sh (make_test_keystores.sh):
//   - participants that try to command the robot, each in its own process (secure_peer):
//     one with no credentials, one with another CA's identity and permissions, one with an
//     expired certificate of the robot's CA, one with the robot's genuine viewer identity
//     (its permissions allow no command: its own access control refuses the writer), and
//     the same viewer identity with forged permissions (monitor's, signed by another CA).
//     While the robot drives, each writes goals that would be accepted (the newest odometry
//     stamp, inside the arena, frame odom) and e-stop engages. None changes the goal or
//     latches an e-stop: the diagnostics count no goal and no e-stop (nor any rejection:
//     nothing reached the firmware's validation), their writers never match the firmware's
//     readers, and the mission ends at the monitor's goal without a stop;
//   - then parallax-monitor --dds-security KEYSTORE/enclaves/monitor redirects the robot,
//     which reaches the new goal (the simulator's ground truth);
//   - the test's own observer reads the telemetry with the viewer enclave (encrypted and
//     access-controlled: a participant without credentials would read nothing).
// The same attacker against a firmware without --dds-security takes the robot (the control).
// And the start-up refusals, without a mission: a private key group or others may read,
// a missing file, a plugin that cannot be loaded, an expired own certificate (parallax-fw
// exit 6, also in a mission, parallax-monitor exit 4).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tests/dds/hil_run.hpp"
#include "tests/dds/peer_process.hpp"
#include "tests/dds/ros2_participant.hpp"

namespace parallax::test {
namespace {

namespace fs = std::filesystem;

// One keystore folder per test process: ctest runs the tests of this program as separate
// processes, two at a time, and each makes its keystores in SetUpTestSuite.
const std::string kKeys =
    std::string(PARALLAX_HIL_OUT) + "/security_keys_" + std::to_string(::getpid());
constexpr double kNewGoalX = 5.0;  // dds_hil_test's redirect goal on paper6x6
constexpr double kNewGoalY = 1.0;
constexpr double kGoalRadius = 0.25;

// secure_peer's command: a goal at (x_m, y_m), stamped with the newest odometry stamp.
std::string attacker_goal_line(const Ros2Participant& observer, double x_m, double y_m) {
  char line[96];
  std::snprintf(line, sizeof line, "goal %.3f %.3f %lld", x_m, y_m,
                static_cast<long long>(observer.last_odom().stamp_ns));
  return line;
}

std::string enclave(const std::string& keystore, const std::string& name) {
  return kKeys + "/" + keystore + "/enclaves/" + name;
}

// The keystores once per test program (~0.1 s each: EC prime256v1).
class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string cmd = std::string(PARALLAX_MAKE_TEST_KEYSTORES) + " " + kKeys;
    keys_ok_ = std::system(cmd.c_str()) == 0;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(kKeys, ec);
  }
  void SetUp() override { ASSERT_TRUE(keys_ok_) << "make_test_keystores.sh failed"; }
  static bool keys_ok_;
};
bool DdsSecurity::keys_ok_ = false;

// One attacking participant (secure_peer) and what it said.
struct Attacker {
  std::string name;
  std::string enclave;  // "none": no credentials
  std::unique_ptr<PeerProcess> proc;
  std::string first;  // ready | refused participant | refused writer
  std::string last;   // wrote N matched M
};

TEST_F(DdsSecurity, OnlyTheMonitorEnclaveCommandsTheRobot) {
  const unsigned domain = test_domain_id();
  Ros2Participant observer(domain, PARALLAX_DDS_LOOPBACK_XML, enclave("robot", "viewer").c_str(),
                           PARALLAX_DDS_SECURITY_PLUGIN_DIR);
  ASSERT_TRUE(observer.ok()) << "the viewer-enclave observer failed";

  std::vector<Attacker> attackers;
  for (const auto& [name, dir] : std::vector<std::pair<std::string, std::string>>{
           {"no credentials", "none"},
           {"another CA", enclave("rogue", "monitor")},
           {"expired certificate", enclave("robot", "expired")},
           {"viewer permissions", enclave("robot", "viewer")},
           {"forged permissions", kKeys + "/forged"}}) {
    Attacker a{name, dir, nullptr, {}, {}};
    a.proc = std::make_unique<PeerProcess>(std::vector<std::string>{
        PARALLAX_DDS_SECURE_PEER, std::to_string(domain), PARALLAX_DDS_LOOPBACK_XML, dir,
        PARALLAX_DDS_SECURITY_PLUGIN_DIR, "120"});
    ASSERT_TRUE(a.proc->started()) << name;
    attackers.push_back(std::move(a));
  }
  for (Attacker& a : attackers) {
    const auto line = a.proc->read_line(20000);
    a.first = line.value_or("(nothing)");
  }
  // What Cyclone itself refuses before anything is sent: its own expired certificate, and
  // the writers the genuine viewer permissions do not grant.
  EXPECT_EQ(attackers[0].first, "ready");
  EXPECT_EQ(attackers[1].first, "ready");
  EXPECT_EQ(attackers[2].first, "refused participant");
  EXPECT_EQ(attackers[3].first, "refused writer");
  EXPECT_EQ(attackers[4].first, "ready");

  // At most 3x real time: the attack and the operator act on the wall clock (the monitor's
  // handshake alone takes about a second), and an unpaced lockstep run of paper6x6 can end
  // in 2 s of wall time, before the operator has spoken.
  HilRun run("dds_security", domain,
             "--world paper6x6 --timeout-s 60 --sim-arg --max-speed --sim-arg 3",
             {"--dds-security", enclave("robot", "firmware")});
  ASSERT_TRUE(run.started());
  ASSERT_TRUE(wait_for_telemetry(run, observer, 0.5)) << failure_context(run);

  // The attack: valid goals and e-stops from every admitted-looking participant, one round
  // per 20 ms of wall time, for 1.5 s of wall time (several seconds of simulation).
  const double attack_end = mono_s() + 1.5;
  int rounds = 0;
  run.pump_until(
      observer,
      [&] {
        const std::string line = attacker_goal_line(observer, kNewGoalX, kNewGoalY);
        for (Attacker& a : attackers) {
          if (a.first == "ready") a.proc->write_line(line);
        }
        ++rounds;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        return mono_s() >= attack_end;
      },
      30.0);
  EXPECT_GT(rounds, 20);
  run.pump_until(
      observer, [] { return false; }, 0.3);  // what the firmware would have forwarded by now
  EXPECT_EQ(observer.diagnostic("parallax: commands", "goals_accepted"), "0");
  EXPECT_EQ(observer.diagnostic("parallax: commands", "estops_accepted"), "0");

  // The authorised operator.
  PeerProcess monitor({PARALLAX_MONITOR, "--domain", std::to_string(domain), "--config",
                       PARALLAX_DDS_LOOPBACK_XML, "--dds-security", enclave("robot", "monitor"),
                       "--goal", std::to_string(kNewGoalX), std::to_string(kNewGoalY),
                       "--stamp-from-odom"});
  bool monitor_done = false;
  const bool accepted = run.pump_until(
      observer,
      [&] {
        while (const auto l = monitor.read_line(1))
          GTEST_LOG_(INFO) << "monitor: " << *l;
        return observer.diagnostic("parallax: commands", "goals_accepted") == "1";
      },
      60.0);
  monitor_done = monitor.wait(10000) == 0;
  EXPECT_TRUE(accepted) << failure_context(run);
  EXPECT_TRUE(monitor_done);
  // The attackers go on writing e-stops until the mission ends.
  run.pump_until(
      observer,
      [&] {
        const std::string line = attacker_goal_line(observer, 3.0, 3.0);
        for (Attacker& a : attackers) {
          if (a.first == "ready") a.proc->write_line(line);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return false;
      },
      1.0);
  for (Attacker& a : attackers) {
    if (a.first != "ready") continue;
    a.proc->write_line("done");
    while (const auto l = a.proc->read_line(5000)) {
      if (l->rfind("wrote", 0) == 0) {
        a.last = *l;
        break;
      }
    }
    a.proc->wait(5000);
    GTEST_LOG_(INFO) << a.name << ": " << a.last;
    int wrote = 0, matched = -1;
    EXPECT_EQ(std::sscanf(a.last.c_str(), "wrote %d matched %d", &wrote, &matched), 2) << a.name;
    EXPECT_GT(wrote, 40) << a.name;
    EXPECT_EQ(matched, 0) << a.name << ": the firmware's reader matched it";
  }
  run.finish(observer, 600.0);

  const json fw = run.firmware_report();
  ASSERT_TRUE(fw.is_object()) << failure_context(run);
  EXPECT_EQ(fw["dds"]["ok"], true);
  EXPECT_EQ(fw["dds"]["security"], enclave("robot", "firmware"));
  EXPECT_EQ(fw["dds"]["goals_accepted"], 1) << fw["dds"].dump();
  EXPECT_EQ(fw["dds"]["estops_accepted"], 0);
  EXPECT_EQ(fw["dds"]["rejected_total"], 0);
  EXPECT_EQ(fw["control"]["operator_goals"], 1);
  EXPECT_EQ(fw["control"]["operator_estops"], 0);
  EXPECT_NE(fw["supervisor"]["last_cause"], "estop");
  expect_reached_redirect_goal(run, fw, kNewGoalX, kNewGoalY, kGoalRadius);
  EXPECT_EQ(fw["heap"]["task_thread_allocations_after_init"], 0);
}

// The control experiment: the same attacker process, without credentials, against a
// firmware without --dds-security takes the robot (its goal is accepted and its e-stop
// latches SAFE_STOP), so what the secured mission refuses is a command that works.
TEST_F(DdsSecurity, TheSameAttackWithoutSecurityTakesTheRobot) {
  const unsigned domain = test_domain_id();
  Ros2Participant observer(domain, PARALLAX_DDS_LOOPBACK_XML);
  ASSERT_TRUE(observer.ok());
  PeerProcess attacker({PARALLAX_DDS_SECURE_PEER, std::to_string(domain), PARALLAX_DDS_LOOPBACK_XML,
                        "none", PARALLAX_DDS_SECURITY_PLUGIN_DIR, "120"});
  ASSERT_EQ(attacker.read_line(20000).value_or(""), "ready");
  HilRun run("dds_security_control", domain, "--world paper6x6 --timeout-s 6");
  ASSERT_TRUE(run.started());
  ASSERT_TRUE(wait_for_telemetry(run, observer, 0.5)) << failure_context(run);
  run.pump_until(
      observer,
      [&] {
        attacker.write_line(attacker_goal_line(observer, kNewGoalX, kNewGoalY));
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        return observer.diagnostic("parallax: commands", "estops_accepted") != "0" &&
               !observer.diagnostic("parallax: commands", "estops_accepted").empty();
      },
      30.0);
  attacker.write_line("done");
  run.finish(observer, 600.0);
  const json fw = run.firmware_report();
  ASSERT_TRUE(fw.is_object()) << failure_context(run);
  EXPECT_GE(fw["dds"]["goals_accepted"].get<int>(), 1);
  EXPECT_GE(fw["control"]["operator_estops"].get<int>(), 1);
  EXPECT_EQ(fw["supervisor"]["last_cause"], "estop");
  EXPECT_NEAR(fw["control"]["goal"][0].get<double>(), kNewGoalX, 1e-9);
}

// A program run to its exit: what it printed and its exit code.
struct Refusal {
  int exit_code = -1;
  std::string output;
};

// 20 s at the most for its output, 20 s for the exit.
Refusal run_to_exit(const std::vector<std::string>& argv) {
  PeerProcess p(argv);
  Refusal r;
  while (const auto l = p.read_line(20000))
    r.output += *l + "\n";
  r.exit_code = p.wait(20000);
  return r;
}

// parallax-fw up to its DDS Security check (models and CAN key load first; no simulator:
// a mission that got past the check would stop at the board, exit 4).
Refusal run_fw(const std::string& enclave_dir, const std::vector<std::string>& more = {}) {
  const std::string key = kKeys + "/can.key";
  if (!fs::exists(key)) {
    const std::string cmd = "head -c 16 /dev/urandom > " + key + " && chmod 600 " + key;
    (void)std::system(cmd.c_str());
  }
  std::vector<std::string> argv = {PARALLAX_FW_BIN,
                                   "--models",
                                   PARALLAX_MODELS_DIR,
                                   "--start",
                                   "0.5",
                                   "0.5",
                                   "0",
                                   "--goal",
                                   "5",
                                   "5",
                                   "--can-key",
                                   key,
                                   "--can",
                                   "udp:nosim",
                                   "--clock",
                                   "lockstep:nosim",
                                   "--camera",
                                   "shm:nosim",
                                   "--attach-timeout-s",
                                   "0.2",
                                   "--quiet",
                                   "--dds-security",
                                   enclave_dir};
  argv.insert(argv.end(), more.begin(), more.end());
  return run_to_exit(argv);
}

Refusal run_monitor(const std::string& enclave_dir, const std::vector<std::string>& more = {}) {
  std::vector<std::string> argv = {PARALLAX_MONITOR, "--domain", "229", "--dds-security",
                                   enclave_dir,      "--once",   "0.1"};
  argv.insert(argv.end(), more.begin(), more.end());
  return run_to_exit(argv);
}

// A copy of the robot's monitor and firmware enclaves, to break.
std::string copy_enclave(const std::string& name, const std::string& as) {
  const std::string to = kKeys + "/broken/" + as;
  fs::remove_all(to);
  fs::create_directories(to);
  fs::copy(enclave("robot", name), to, fs::copy_options::recursive);
  return to;
}

TEST_F(DdsSecurity, AnOpenPrivateKeyIsRefusedAsTheCanKeyIs) {
  for (const mode_t mode : {0640, 0604, 0644}) {
    const std::string fw = copy_enclave("firmware", "fw_open_key");
    ASSERT_EQ(::chmod((fw + "/key.pem").c_str(), mode), 0);
    const Refusal f = run_fw(fw);
    EXPECT_EQ(f.exit_code, 6) << f.output;
    const std::string mon = copy_enclave("monitor", "mon_open_key");
    ASSERT_EQ(::chmod((mon + "/key.pem").c_str(), mode), 0);
    const Refusal m = run_monitor(mon);
    EXPECT_EQ(m.exit_code, 4) << m.output;
  }
  // The report says why (parallax-fw writes it on a refusal, as for the CAN key).
  const std::string fw = copy_enclave("firmware", "fw_open_key");
  ASSERT_EQ(::chmod((fw + "/key.pem").c_str(), 0640), 0);
  const std::string report = kKeys + "/broken/refused.json";
  (void)run_fw(fw, {"--report", report});
  const json j = read_json(report);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["outcome"], "dds_security_refused");
  EXPECT_NE(j["message"].get<std::string>().find("group or others may access it"),
            std::string::npos)
      << j["message"];
}

TEST_F(DdsSecurity, MissingFilesAndUnloadablePluginsAreRefused) {
  for (const char* file : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                           "governance.p7s", "permissions.p7s"}) {
    const std::string fw = copy_enclave("firmware", "fw_missing");
    fs::remove(fw + "/" + file);
    const Refusal f = run_fw(fw);
    EXPECT_EQ(f.exit_code, 6) << file << ": " << f.output;
    const std::string mon = copy_enclave("monitor", "mon_missing");
    fs::remove(mon + "/" + file);
    EXPECT_EQ(run_monitor(mon).exit_code, 4) << file;
  }
  EXPECT_EQ(run_fw(kKeys + "/no_such_enclave").exit_code, 6);
  // A plugin directory without the plugins, and one whose "plugin" is no library.
  const std::string fake = kKeys + "/broken/plugins";
  fs::create_directories(fake);
  for (const char* lib :
       {"libdds_security_auth.so", "libdds_security_ac.so", "libdds_security_crypto.so"}) {
    std::FILE* f = std::fopen((fake + "/" + lib).c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("not an ELF file\n", f);
    std::fclose(f);
  }
  for (const std::string& dir : {kKeys + "/broken", fake}) {
    const Refusal f = run_fw(enclave("robot", "firmware"), {"--dds-security-plugins", dir});
    EXPECT_EQ(f.exit_code, 6) << dir << ": " << f.output;
    EXPECT_EQ(run_monitor(enclave("robot", "monitor"), {"--dds-security-plugins", dir}).exit_code,
              4)
        << dir;
  }
  // The genuine enclave passes the checks (and stops at the absent simulator: exit 4).
  EXPECT_EQ(run_fw(enclave("robot", "firmware")).exit_code, 4);
}

TEST_F(DdsSecurity, AnExpiredOwnCertificateIsRefusedByCyclone) {
  const Refusal m = run_monitor(enclave("robot", "expired"));
  EXPECT_EQ(m.exit_code, 4) << m.output;
  // parallax-fw gets as far as the participant (the files pass their checks), which Cyclone
  // refuses: the mission is refused, not run with plain DDS or none.
  const unsigned domain = test_domain_id();
  Ros2Participant observer(domain, PARALLAX_DDS_LOOPBACK_XML, enclave("robot", "viewer").c_str(),
                           PARALLAX_DDS_SECURITY_PLUGIN_DIR);
  HilRun run("dds_security_expired", domain, "--world paper6x6 --timeout-s 5",
             {"--dds-security", enclave("robot", "expired")});
  ASSERT_TRUE(run.started());
  run.finish(observer, 120.0);
  const json fw = run.firmware_report();
  ASSERT_TRUE(fw.is_object()) << failure_context(run);
  EXPECT_EQ(fw["outcome"], "dds_security_refused");
  EXPECT_EQ(fw["exit_code"], 6);
  EXPECT_EQ(observer.odom_count(), 0U);
}

}  // namespace
}  // namespace parallax::test
