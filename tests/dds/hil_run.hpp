// A parallax-hil mission with parallax-fw --dds for the DDS HIL tests (dds_hil_test.cpp,
// security_hil_test.cpp), pumped by an in-process ROS 2-style participant.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/dds/peer_process.hpp"
#include "tests/dds/ros2_participant.hpp"
#include "tests/dds/ros2_qos.hpp"

namespace parallax::test {

namespace hil {
constexpr std::int64_t kNsPerS = 1'000'000'000;
}  // namespace hil

using json = nlohmann::json;

inline json read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) return nullptr;
  return json::parse(f, nullptr, false);
}

// One parallax-hil mission with --fw-arg --dds on `domain`, into PARALLAX_HIL_OUT/<tag>;
// fw_args: more parallax-fw arguments (e.g. --dds-security ENCLAVE).
class HilRun {
 public:
  HilRun(const std::string& tag, unsigned domain, const std::string& world_options,
         const std::vector<std::string>& fw_args = {})
      : dir_(std::string(PARALLAX_HIL_OUT) + "/" + tag) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::vector<std::string> argv = {PARALLAX_HIL_BIN, "--quiet",
                                     "--sim",          PARALLAX_SIM_BIN,
                                     "--firmware",     PARALLAX_FW_BIN,
                                     "--models",       PARALLAX_MODELS_DIR,
                                     "--out",          dir_,
                                     "--clock",        "lockstep",
                                     "--can",          "udp",
                                     "--save-every",   "0",
                                     "--channel",      tag + std::to_string(getpid()),
                                     "--fw-arg",       "--dds",
                                     "--fw-arg",       "--dds-config",
                                     "--fw-arg",       PARALLAX_DDS_LOOPBACK_XML,
                                     "--fw-arg",       "--dds-domain",
                                     "--fw-arg",       std::to_string(domain)};
    for (const std::string& a : fw_args) {
      argv.emplace_back("--fw-arg");
      argv.push_back(a);
    }
    std::string word;
    for (const char c : world_options + " ") {
      if (c != ' ') {
        word += c;
      } else if (!word.empty()) {
        argv.push_back(word);
        word.clear();
      }
    }
    proc_ = std::make_unique<PeerProcess>(argv);
  }

  [[nodiscard]] bool started() const { return proc_->started(); }
  [[nodiscard]] const std::string& dir() const { return dir_; }

  // Calls peer.take() every 10 ms until done() or the run ended or timeout_s passed.
  bool pump_until(Ros2Participant& peer, const std::function<bool()>& done, double timeout_s) {
    const double end = mono_s() + timeout_s;
    while (mono_s() < end) {
      peer.take();
      if (done()) return true;
      drain_output();
      if (proc_->eof()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  // Waits for parallax-hil to end (taking DDS samples meanwhile); its exit code.
  int finish(Ros2Participant& peer, double timeout_s) {
    pump_until(
        peer, [] { return false; }, timeout_s);
    peer.take();
    exit_code_ = proc_->wait(10000);
    return exit_code_;
  }

  [[nodiscard]] json report() const { return read_json(dir_ + "/report.json"); }
  [[nodiscard]] json firmware_report() const { return read_json(dir_ + "/firmware.json"); }
  // The simulator's ground truth: the last [t_s, x_m, y_m, yaw_rad] sample.
  [[nodiscard]] json last_true_pose() const {
    const json t = read_json(dir_ + "/trajectory.json");
    if (!t.is_object() || t["samples"].empty()) return nullptr;
    return t["samples"].back();
  }

 private:
  void drain_output() {
    while (proc_->read_line(1)) {  // (0 would not poll, and so never see the end)
    }
  }

  std::string dir_;
  std::unique_ptr<PeerProcess> proc_;
  int exit_code_ = -1;
};

// The last `lines` lines of a text file ("(missing)" when it cannot be read).
inline std::string file_tail(const std::string& path, std::size_t lines) {
  std::ifstream f(path);
  if (!f) return "    (missing)\n";
  std::vector<std::string> tail;
  for (std::string l; std::getline(f, l);) {
    tail.push_back(std::move(l));
    if (tail.size() > lines) tail.erase(tail.begin());
  }
  std::string out;
  for (const std::string& l : tail)
    out += "    " + l + "\n";
  return out;
}

// What a failed mission leaves, inline: CI keeps only the test's output, not the files.
inline std::string failure_context(const HilRun& run) {
  std::string out = "see " + run.dir() + "/{firmware.txt,sim.txt,report.json}\n";
  const json r = run.report();
  if (r.is_object()) {
    for (const char* k :
         {"outcome", "time_s", "final_goal_distance_m", "deadline_misses", "dropped_frames_detail",
          "can_errors_detail", "supervisor", "standstills", "exit_codes"})
      if (r.contains(k)) out += std::string("  report ") + k + ": " + r[k].dump() + "\n";
  }
  const json fw = run.firmware_report();
  if (fw.is_object()) {
    for (const char* k : {"outcome", "message", "supervisor", "can", "clock_losses"})
      if (fw.contains(k)) out += std::string("  firmware ") + k + ": " + fw[k].dump() + "\n";
  }
  out += "  sim.txt (end):\n" + file_tail(run.dir() + "/sim.txt", 12);
  out += "  firmware.txt (end):\n" + file_tail(run.dir() + "/firmware.txt", 12);
  return out;
}

// Telemetry (cmd_vel, odom, diagnostics) flowing and the run at least `sim_s` in (firmware
// clock = odometry stamps).
inline bool wait_for_telemetry(HilRun& run, Ros2Participant& peer, double sim_s) {
  return run.pump_until(
      peer,
      [&] {
        return peer.cmd_vel_count() > 0 && peer.odom_count() > 0 &&
               !peer.diagnostic("parallax: commands", "rejected_stale").empty() &&
               static_cast<double>(peer.last_odom().stamp_ns) >= sim_s * hil::kNsPerS;
      },
      240.0);
}

// A mission redirected to (goal_x_m, goal_y_m) ended there: the firmware's goal is the
// redirect and its outcome goal_reached, and the simulator's ground truth, not the
// firmware's odometry, has the robot at the goal (odometry drifts a little, so a few cm
// beyond goal_radius_m are allowed) without a collision.
inline void expect_reached_redirect_goal(const HilRun& run, const json& fw, double goal_x_m,
                                         double goal_y_m, double goal_radius_m) {
  EXPECT_NEAR(fw["control"]["goal"][0].get<double>(), goal_x_m, 1e-9);
  EXPECT_NEAR(fw["control"]["goal"][1].get<double>(), goal_y_m, 1e-9);
  EXPECT_EQ(fw["outcome"], "goal_reached") << fw["message"] << "; " << failure_context(run);
  const json p = run.last_true_pose();
  ASSERT_TRUE(p.is_array()) << failure_context(run);
  const double d = std::hypot(p[1].get<double>() - goal_x_m, p[2].get<double>() - goal_y_m);
  EXPECT_LT(d, goal_radius_m + 0.10) << "ended at " << p.dump();
  const json r = run.report();
  ASSERT_TRUE(r.is_object());
  EXPECT_NE(r["sim_report"]["outcome"], "collision");
}

}  // namespace parallax::test
