// parallax-hil: one host-in-the-loop mission. parallax-sim and the firmware run as two
// processes that share only the CAN bus, the camera channel and the clock; this program
// starts them, shows progress, stops them, and writes the merged report and pictures.
//
//   parallax-hil --world paper6x6 [--can udp|vcan] [--clock lockstep|realtime] [--out DIR]
//                [--report FILE] [--firmware PATH] [--sim PATH] [--timeout-s S] [--seed N]
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tools/hil/mission.hpp"
#include "tools/hil/tool_files.hpp"

namespace {

namespace fs = std::filesystem;
using parallax::hil::build_root;

void on_signal(int /*sig*/) {
  parallax::hil::request_mission_stop();
}

int usage() {
  std::fprintf(
      stderr,
      "usage: parallax-hil --world W [options]\n"
      "  --world W          paper6x6 | paper7x10 | random:SEED[,...] | random (with --seed) | "
      "FILE.json\n"
      "  --can udp|vcan     user-space bus udp:<channel> (default) or socketcan:vcan0\n"
      "  --clock MODE       lockstep (default, deterministic) or realtime\n"
      "  --out DIR          outputs (default out/hil/<world name>)\n"
      "  --report FILE      merged report (default DIR/report.json)\n"
      "  --firmware PATH    parallax-fw (default: next to this build), or parallax-drive\n"
      "  --firmware-kind K  auto (default: by file name) | fw | drive\n"
      "  --fw-arg ARG       extra argument for the firmware (repeatable)\n"
      "  --models DIR       model directory for parallax-fw\n"
      "  --sim PATH         parallax-sim (default: next to this build)\n"
      "  --timeout-s S      simulated mission time limit (default 90)\n"
      "  --wall-timeout-s S real-time watchdog (default 20 x timeout + 60 s in lockstep)\n"
      "  --seed N           world seed for --world random\n"
      "  --channel NAME     bus / shared-memory name (default hil<pid>, unique per run)\n"
      "  --save-every N     save every N-th left camera frame (default 10, 0 = none)\n"
      "  --strip-frames N   frames in frames.png (default 8)\n"
      "  --kill-sim-at-s T  test: SIGKILL the simulator at sim time T\n"
      "  --restart-sim-after-s W  test: when the simulator dies by a signal, start a new one\n"
      "                     W s (real time) later, without faults, outputs in OUT/restart/;\n"
      "                     the firmware follows it (--clock-reattach-s), latched in SAFE_STOP\n"
      "  --restart-duration-s D  simulated time the restarted simulator runs (default 3)\n"
      "  --faults FILE      fault scenario for parallax-sim (sim_hal/faults/FAULTS.md)\n"
      "  --can-key FILE     WHEEL_CMD key for both processes (default $PARALLAX_CAN_KEY, else\n"
      "                     a fresh random one per run in OUT/can.key, mode 0600)\n"
      "  --quiet\n"
      "Exit status: 0 goal reached, 3 mission ended otherwise, 1 could not run, 2 usage.\n");
  return 2;
}

std::string first_existing(const std::vector<fs::path>& candidates) {
  for (const auto& p : candidates) {
    if (access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  parallax::hil::MissionOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (a == "--help" || a == "-h") return usage();
    if (i + 1 >= argc) return usage();
    const std::string v = argv[++i];
    if (a == "--world") {
      o.world = v;
    } else if (a == "--can") {
      o.can = v;
    } else if (a == "--clock") {
      o.clock = v;
    } else if (a == "--out") {
      o.out_dir = v;
    } else if (a == "--report") {
      o.report_path = v;
    } else if (a == "--firmware") {
      o.firmware_path = v;
    } else if (a == "--firmware-kind") {
      o.firmware_kind = v;
    } else if (a == "--fw-arg") {
      o.firmware_args.push_back(v);
    } else if (a == "--models") {
      o.models_dir = v;
    } else if (a == "--sim") {
      o.sim_path = v;
    } else if (a == "--timeout-s") {
      o.timeout_s = std::atof(v.c_str());
    } else if (a == "--wall-timeout-s") {
      o.wall_timeout_s = std::atof(v.c_str());
    } else if (a == "--seed") {
      o.seed = std::atoll(v.c_str());
    } else if (a == "--channel") {
      o.channel = v;
    } else if (a == "--save-every") {
      o.save_every = std::atoi(v.c_str());
    } else if (a == "--strip-frames") {
      o.strip_frames = std::atoi(v.c_str());
    } else if (a == "--kill-sim-at-s") {
      o.kill_sim_at_s = std::atof(v.c_str());
    } else if (a == "--restart-sim-after-s") {
      o.restart_sim_after_s = std::atof(v.c_str());
    } else if (a == "--restart-duration-s") {
      o.restart_duration_s = std::atof(v.c_str());
    } else if (a == "--faults") {
      o.faults_path = v;
    } else if (a == "--can-key") {
      o.can_key_path = v;
    } else {
      std::fprintf(stderr, "parallax-hil: unknown option '%s'\n", a.c_str());
      return usage();
    }
  }
  if (o.firmware_kind != "auto" && o.firmware_kind != "fw" && o.firmware_kind != "drive") {
    std::fprintf(stderr, "parallax-hil: --firmware-kind must be auto, fw or drive\n");
    return 2;
  }
  const fs::path root = build_root();
  if (o.sim_path.empty()) o.sim_path = first_existing({root / "sim_hal" / "parallax-sim"});
  if (o.firmware_path.empty()) {
    o.firmware_path = first_existing(
        {root / "firmware" / "main" / "parallax-fw", root / "firmware" / "parallax-fw",
         root / "firmware" / "app" / "parallax-fw", root / "parallax-fw"});
  }
  if (o.sim_path.empty() || o.firmware_path.empty()) {
    std::fprintf(stderr, "parallax-hil: no %s found in %s; pass %s\n",
                 o.sim_path.empty() ? "parallax-sim" : "parallax-fw", root.c_str(),
                 o.sim_path.empty() ? "--sim PATH" : "--firmware PATH");
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  return parallax::hil::run_mission(o);
}
