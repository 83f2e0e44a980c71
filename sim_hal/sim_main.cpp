// parallax-sim: the simulated robot as its own process — world, plant, motor controllers
// on the CAN bus, stereo frames on the shared-memory camera channel, and lockstep or
// realtime time. See sim_hal/runner/sim_runner.hpp for what one tick does.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim_hal/runner/sim_dump.hpp"
#include "sim_hal/runner/sim_runner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/world_json.hpp"
#include "tools/cli/cli.hpp"

namespace {

parallax::sim::SimRunner* g_runner = nullptr;
void on_signal(int /*sig*/) {
  if (g_runner != nullptr) g_runner->request_stop();
}

struct Options {
  parallax::sim::SimConfig cfg;
  std::string clock = "lockstep";
  std::string dump_dir;
  std::vector<std::string> convert_sdf;  // IN, OUT.json
};

void declare_options(CLI::App& app, Options& o) {
  namespace cli = parallax::cli;
  parallax::sim::SimConfig& c = o.cfg;
  cli::value(app, "--world", c.world_spec,
             "paper6x6 | paper7x10 | random:SEED[,size=WxH,obstacles=N,moving=M,walkers=B] | "
             "crowd:SEED[,n=N,radius=R,walkers=B] | clutter:SEED[,density=D,length=L,width=W] | "
             "sdf:FILE[,start=X:Y[:YAW],goal=X:Y,arena=X0:Y0:X1:Y1,margin=M,strict] | "
             "FILE.json (B: blind | reactive)",
             {.metavar = "W"});
  app.add_option("--convert-sdf", o.convert_sdf,
                 "write the Gazebo SDF world IN (a file, or an sdf:FILE,... spec with start, "
                 "goal and arena) as a world file OUT.json, then exit")
      ->expected(2)
      ->type_name("IN OUT.json");
  cli::value(
      app, "--dump", o.dump_dir,
      "write the stereo views, ground truth and map as PNGs and the world as world.json, then exit",
      {.metavar = "DIR"});
  cli::value(app, "--can", c.can_spec, "udp:NAME or socketcan:IFACE", {.metavar = "SPEC"});
  cli::choice(app, "--clock", o.clock, {"lockstep", "realtime"}, "time source");
  cli::value(app, "--channel", c.channel, "camera and lockstep shared-memory name",
             {.metavar = "NAME"});
  cli::value(app, "--duration-s", c.duration_s, "simulated time limit", {.unit = "s", .min = 0.0});
  cli::flag(app, "--no-stop-at-goal", c.stop_at_goal, "keep running after the goal is reached",
            false);
  cli::value(app, "--log", c.can_log_path, "candump log of the bus", {.metavar = "FILE"});
  cli::value(app, "--report", c.report_path, "summary of the run", {.metavar = "FILE.json"});
  cli::value(app, "--trajectory", c.trajectory_path, "pose samples at 100 Hz (JSON)",
             {.metavar = "FILE"});
  cli::value(app, "--map", c.map_path, "top-down map with the driven path",
             {.metavar = "FILE.png"});
  cli::value(app, "--encoder-noise", c.encoder_noise_ticks, "encoder noise (1 sigma)",
             {.unit = "ticks", .min = 0.0});
  cli::value(app, "--save-frames", c.frames_dir,
             "left camera frames as DIR/left_<frame counter>.png", {.metavar = "DIR"});
  cli::value(app, "--save-every", c.frames_every,
             "... every N-th camera frame (frames 1, N+1, ...)", {.min = 1});
  cli::value(app, "--progress", c.progress_path,
             "JSON lines {t_s, x_m, y_m, goal_m, frames} while running", {.metavar = "FILE"});
  cli::value(app, "--progress-every-s", c.progress_period_s, "sim time between progress lines",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--faults", c.faults_path,
             "inject the faults of a scenario (sim_hal/faults/FAULTS.md)",
             {.metavar = "FILE.json"});
  cli::value(app, "--v4l2-out", c.v4l2_output,
             "also write the camera frames to this V4L2 video-output device (side-by-side "
             "YUYV)",
             {.metavar = "DEV"});
  cli::value(app, "--v4l2-loop", c.v4l2_loop_capture,
             "with --v4l2-out on vivid: loop the output into this capture node",
             {.metavar = "DEV"});
  cli::value(app, "--v4l2-disconnect-at-s", c.v4l2_disconnect_at_s,
             "test hook: unplug the vivid camera (its Disconnect control) at this sim time",
             {.unit = "s", .default_text = "never"});
  cli::value(app, "--can-key", c.can_key_path, "WHEEL_CMD key, 16 bytes, mode 0600",
             {.metavar = "FILE", .default_text = "$PARALLAX_CAN_KEY"});
  cli::value(app, "--secoc-state", c.secoc_state_path,
             "motor controllers' kept SecOC state (last accepted sync), read at start and "
             "written on every accepted sync (firmware/can/SECOC.md)",
             {.metavar = "FILE"});
  cli::value(app, "--firmware-timeout-s", c.firmware_timeout_s,
             "lockstep: real time a firmware step may take before it counts as lost",
             {.unit = "s", .min = 0.0});
  cli::value(
      app, "--max-speed", c.lockstep_max_speed,
      "lockstep: at most this many times real time (the run is the same, only slower; "
      "for watching, or for an operator outside the lockstep)",
      {.unit = "x real time", .min = 0.0, .default_text = "as fast as the firmware answers"});
  cli::flag(app, "--run-on-firmware-lost", c.run_on_firmware_lost,
            "lockstep: a lost firmware does not end the run; the world goes on without it in "
            "real time (its motor controllers brake on their command timeout) until it answers "
            "again");
  cli::flag(app, "--quiet", c.quiet, "no summary line");
}

void print_warnings(const parallax::sim::LoadResult& r) {
  for (const std::string& w : r.warnings)
    std::fprintf(stderr, "parallax-sim: warning: %s\n", w.c_str());
}

// --dump DIR: the world's pictures instead of a run.
int dump(const Options& o) {
  const auto loaded = parallax::sim::make_world(o.cfg.world_spec);
  print_warnings(loaded);
  if (!loaded.ok()) {
    std::fprintf(stderr, "parallax-sim: %s\n", loaded.error.c_str());
    return 1;
  }
  const std::string err = parallax::sim::dump_world(*loaded.world, o.dump_dir);
  if (!err.empty()) {
    std::fprintf(stderr, "parallax-sim: %s\n", err.c_str());
    return 1;
  }
  std::printf("parallax-sim: wrote %s/map.png and view0..2 images of %s\n", o.dump_dir.c_str(),
              loaded.world->name.c_str());
  return 0;
}

// --convert-sdf IN OUT.json: the SDF world through the same loader as --world sdf:IN (so
// validated the same way), written in the world file format.
int convert_sdf(const Options& o) {
  const std::string& in = o.convert_sdf[0];
  const std::string spec = in.rfind("sdf:", 0) == 0 ? in : "sdf:" + in;
  const auto loaded = parallax::sim::make_world(spec);
  print_warnings(loaded);
  if (!loaded.ok()) {
    std::fprintf(stderr, "parallax-sim: %s\n", loaded.error.c_str());
    return 1;
  }
  const std::string err = parallax::sim::save_world_file(*loaded.world, o.convert_sdf[1]);
  if (!err.empty()) {
    std::fprintf(stderr, "parallax-sim: %s\n", err.c_str());
    return 1;
  }
  std::printf("parallax-sim: wrote %s (%s, %.2f x %.2f m, %zu obstacles)\n",
              o.convert_sdf[1].c_str(), loaded.world->name.c_str(), loaded.world->size_x_m,
              loaded.world->size_y_m, loaded.world->obstacles.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const char* key = std::getenv("PARALLAX_CAN_KEY"); key != nullptr) o.cfg.can_key_path = key;
  parallax::cli::Cli cli("parallax-sim",
                         "The simulated robot as its own process: world, plant, motor controllers "
                         "on the CAN bus, stereo frames on the camera channel, lockstep or "
                         "realtime time.");
  declare_options(cli.app(), o);
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  o.cfg.clock = o.clock == "realtime" ? parallax::sim::SimClockMode::kRealtime
                                      : parallax::sim::SimClockMode::kLockstep;
  if (!o.convert_sdf.empty()) return convert_sdf(o);
  if (!o.dump_dir.empty()) return dump(o);
  const parallax::sim::SimConfig& cfg = o.cfg;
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
