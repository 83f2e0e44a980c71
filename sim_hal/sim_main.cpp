// parallax-sim: the simulated robot as its own process — world, plant, motor controllers
// on the CAN bus, stereo frames on the shared-memory camera channel, and lockstep or
// realtime time. See sim_hal/runner/sim_runner.hpp for what one tick does.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sim_hal/runner/sim_dump.hpp"
#include "sim_hal/runner/sim_runner.hpp"
#include "sim_hal/world/make_world.hpp"

namespace {

parallax::sim::SimRunner* g_runner = nullptr;
void on_signal(int /*sig*/) {
  if (g_runner != nullptr) g_runner->request_stop();
}

int usage() {
  std::fprintf(
      stderr,
      "usage: parallax-sim --world W [options]\n"
      "  --world W            paper6x6 | paper7x10 | random:SEED[,size=WxH,obstacles=N,moving=M] | "
      "FILE.json\n"
      "  --dump DIR           write the stereo views, ground truth and map as PNGs, then exit\n"
      "  --can SPEC           udp:NAME (default udp:sim) or socketcan:IFACE\n"
      "  --clock MODE         lockstep (default) or realtime\n"
      "  --channel NAME       camera and lockstep shared-memory name (default sim)\n"
      "  --duration-s S       simulated time limit (default 120)\n"
      "  --no-stop-at-goal    keep running after the goal is reached\n"
      "  --log FILE           candump log of the bus\n"
      "  --report FILE.json   summary of the run\n"
      "  --trajectory FILE    pose samples at 100 Hz (JSON)\n"
      "  --map FILE.png       top-down map with the driven path\n"
      "  --encoder-noise T    encoder noise, ticks (1 sigma)\n"
      "  --save-frames DIR    left camera frames as DIR/left_<frame counter>.png\n"
      "  --save-every N       ... every N-th camera frame (default 10; frames 1, N+1, ...)\n"
      "  --progress FILE      JSON lines {t_s, x_m, y_m, goal_m, frames} while running\n"
      "  --progress-every-s S sim time between progress lines (default 0.1)\n"
      "  --faults FILE.json   inject the faults of a scenario (sim_hal/faults/FAULTS.md)\n"
      "  --can-key FILE       WHEEL_CMD key, 16 bytes, mode 0600 (default $PARALLAX_CAN_KEY)\n"
      "  --quiet\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  parallax::sim::SimConfig cfg;
  if (const char* key = std::getenv("PARALLAX_CAN_KEY"); key != nullptr) cfg.can_key_path = key;
  std::string dump_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quiet") {
      cfg.quiet = true;
      continue;
    }
    if (a == "--no-stop-at-goal") {
      cfg.stop_at_goal = false;
      continue;
    }
    if (a == "--help" || a == "-h") return usage();
    if (i + 1 >= argc) return usage();
    const std::string v = argv[++i];
    if (a == "--world") {
      cfg.world_spec = v;
    } else if (a == "--dump") {
      dump_dir = v;
    } else if (a == "--can") {
      cfg.can_spec = v;
    } else if (a == "--clock") {
      if (v == "lockstep") {
        cfg.clock = parallax::sim::SimClockMode::kLockstep;
      } else if (v == "realtime") {
        cfg.clock = parallax::sim::SimClockMode::kRealtime;
      } else {
        std::fprintf(stderr, "parallax-sim: --clock must be lockstep or realtime, not '%s'\n",
                     v.c_str());
        return 2;
      }
    } else if (a == "--channel") {
      cfg.channel = v;
    } else if (a == "--duration-s") {
      cfg.duration_s = std::atof(v.c_str());
    } else if (a == "--log") {
      cfg.can_log_path = v;
    } else if (a == "--report") {
      cfg.report_path = v;
    } else if (a == "--trajectory") {
      cfg.trajectory_path = v;
    } else if (a == "--map") {
      cfg.map_path = v;
    } else if (a == "--encoder-noise") {
      cfg.encoder_noise_ticks = std::atof(v.c_str());
    } else if (a == "--save-frames") {
      cfg.frames_dir = v;
    } else if (a == "--save-every") {
      cfg.frames_every = std::atoi(v.c_str());
    } else if (a == "--progress") {
      cfg.progress_path = v;
    } else if (a == "--progress-every-s") {
      cfg.progress_period_s = std::atof(v.c_str());
    } else if (a == "--faults") {
      cfg.faults_path = v;
    } else if (a == "--can-key") {
      cfg.can_key_path = v;
    } else {
      std::fprintf(stderr, "parallax-sim: unknown option '%s'\n", a.c_str());
      return usage();
    }
  }
  if (!dump_dir.empty()) {
    const auto loaded = parallax::sim::make_world(cfg.world_spec);
    if (!loaded.ok()) {
      std::fprintf(stderr, "parallax-sim: %s\n", loaded.error.c_str());
      return 1;
    }
    const std::string err = parallax::sim::dump_world(*loaded.world, dump_dir);
    if (!err.empty()) {
      std::fprintf(stderr, "parallax-sim: %s\n", err.c_str());
      return 1;
    }
    std::printf("parallax-sim: wrote %s/map.png and view0..2 images of %s\n", dump_dir.c_str(),
                loaded.world->name.c_str());
    return 0;
  }
  parallax::sim::SimRunner runner(cfg);
  if (!runner.init()) {
    std::fprintf(stderr, "parallax-sim: %s\n", runner.error().c_str());
    return 1;
  }
  g_runner = &runner;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto r = runner.run();
  g_runner = nullptr;
  if (!cfg.quiet) {
    std::printf(
        "parallax-sim: %s — %s after %.2f s; driven %.2f m (shortest %.2f m, ratio %.3f), min "
        "clearance %.3f m, %llu camera frames, %llu CAN frames logged\n",
        r.world.c_str(), r.outcome.c_str(), r.time_s, r.path_length_m, r.shortest_path_m,
        r.path_ratio, r.min_clearance_m, static_cast<unsigned long long>(r.camera_frames),
        static_cast<unsigned long long>(r.can_frames_logged));
  }
  return r.outcome == "goal" ? 0 : 3;
}
