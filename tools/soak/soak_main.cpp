// parallax-soak: hours of simulated time (or N missions) in lockstep HIL, one mission per
// world of a family (random worlds by default, --worlds clutter, ...; a different seed
// each), each mission's report kept, and a summary that says how the missions ended
// (success, collision, timeout rates, time to goal, path ratio) and whether anything
// drifted: deadline misses, heap allocations after init, parallax-fw's resident memory
// (sampled from /proc from each mission's first simulated second: first and last sample),
// CAN errors, and the per-sim-second rates of control cycles and CAN frames.
//
// --realtime: each world on the realtime clock (parallax-hil --clock realtime), and first
// the same world in lockstep, so that the summary compares the two world by world: the
// success gap, the collisions only real time has, the simulator's lag behind the wall
// clock and the machine's load (soak_compare.hpp, SOAK.md "The realtime soak").
//
// The options: parallax-soak --help.
//
// Writes DIR/<n>/report.json (parallax-hil's; --realtime: DIR/<n>/lockstep/ and
// DIR/<n>/realtime/), DIR/summary.json and DIR/soak.png (--realtime: also DIR/compare.png).
// Exit status 0 when no mission missed a deadline (a lockstep one: in real time misses are
// counted, not failed), allocated after init or grew in memory by more than 1 MiB; 3
// otherwise; 4 when the realtime comparison does not hold; 1 when a mission could not be
// run.
#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sim_hal/world/make_world.hpp"
#include "tools/cli/cli.hpp"
#include "tools/hil/child_process.hpp"
#include "tools/hil/json_lines.hpp"
#include "tools/hil/tool_files.hpp"
#include "tools/soak/soak_compare.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;
using parallax::cli::Spec;
using parallax::hil::build_root;
using parallax::hil::read_json_file;

struct Options {
  std::string out, hil, sim, firmware, models;
  std::string worlds = "random";
  double sim_hours = 1.0;
  std::optional<long long> missions;  // given: stop after this many, whatever the sim time
  long long first_seed = 1000;
  double timeout_s = 60.0;
  std::vector<std::string> fw_args;
  bool realtime = false;         // the missions on the realtime clock
  bool compare_lockstep = true;  // with realtime: each world in lockstep too, compared
  bool fw_realtime = false;      // with realtime: parallax-fw --realtime in those missions
};

// A realtime firmware does not see the simulator end, only its wheel feedback stop
// (SAFE_STOP within 100 ms): two seconds of wall time are enough for it to show that, and
// parallax-hil's default of ten would be most of a short mission's cost.
constexpr double kRealtimeEndGrace_s = 2.0;

constexpr const char* kSeedPlaceholder = "{seed}";

// The world spec of the mission with `seed`: "{seed}" in `spec` replaced by it (every
// occurrence), or, when `spec` names only a kind and options ("clutter",
// "random,moving=2"), the seed put after the kind ("clutter:SEED", "random:SEED,moving=2").
// Empty when `spec` already holds a seed of its own (a colon and no placeholder): every
// mission would run the same world. An SDF world has no seed: every mission drives it again.
std::string world_for(const std::string& spec, long long seed) {
  if (spec.rfind("sdf:", 0) == 0) return spec;
  const std::string n = std::to_string(seed);
  std::string w = spec;
  bool placed = false;
  for (auto at = w.find(kSeedPlaceholder); at != std::string::npos;
       at = w.find(kSeedPlaceholder, at + n.size())) {
    w.replace(at, std::char_traits<char>::length(kSeedPlaceholder), n);
    placed = true;
  }
  if (placed) return w;
  if (w.find(':') != std::string::npos) return {};
  const auto comma = w.find(',');
  return comma == std::string::npos ? w + ":" + n : w.substr(0, comma) + ":" + n + w.substr(comma);
}

// Whether the missions have all been run: --missions N of them, else --sim-hours of
// simulated time.
bool done(const Options& o, std::size_t missions, double sim_s) {
  return o.missions ? static_cast<long long>(missions) >= *o.missions
                    : sim_s >= o.sim_hours * 3600.0;
}

// The middle value (the mean of the two middle ones for an even count); NaN when empty.
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double sum = 0.0;
  for (const double x : v)
    sum += x;
  return sum / static_cast<double>(v.size());
}

// The parallax-fw process that parallax-hil (pid `parent`) started; -1 while there is none.
pid_t firmware_child(pid_t parent) {
  DIR* d = opendir("/proc");
  if (d == nullptr) return -1;
  pid_t found = -1;
  while (dirent* e = readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    std::ifstream st("/proc/" + std::string(e->d_name) + "/stat");
    std::string line;
    std::getline(st, line);
    const auto rp = line.rfind(')');
    if (rp == std::string::npos || line.find("(parallax-fw)") == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(line.c_str() + rp + 1, " %c %d", &state, &ppid) == 2 && ppid == parent) {
      found = pid;
      break;
    }
  }
  closedir(d);
  return found;
}

// VmRSS in KiB, -1 when the process is gone.
long rss_kib(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string l; std::getline(f, l);) {
    if (l.rfind("VmRSS:", 0) == 0) return std::atol(l.c_str() + 6);
  }
  return -1;
}

// "n/a" for NaN (no successful mission: no time to goal).
std::string fmt_num(double v) {
  if (std::isnan(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

double num(const json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}

// A JSON number, or null for NaN (no successful mission: no median time to goal).
ordered_json number_or_null(double v) {
  return std::isfinite(v) ? ordered_json(v) : ordered_json();
}

// How the missions so far ended: each outcome's share (success = goal; "other" is any
// outcome that is neither goal, collision nor timeout, e.g. firmware_hung or wall_timeout,
// so that the four rates sum to 1), collisions split by fault, and over the successful
// missions the time to goal and the path ratio (driven / shortest path; missions whose
// world has no shortest path are left out), as parallax-dqn eval-policy reports them.
struct OutcomeRates {
  std::size_t missions = 0, goal = 0, collision = 0, at_fault = 0, not_at_fault = 0, timeout = 0,
              other = 0;
  std::vector<double> times_to_goal_s, path_ratios, clearances_m;

  explicit OutcomeRates(const std::vector<ordered_json>& ms) {
    for (const auto& m : ms) {
      ++missions;
      const std::string oc = m["outcome"].get<std::string>();
      if (oc == "goal") {
        ++goal;
        if (std::isfinite(num(m, "time_s"))) times_to_goal_s.push_back(num(m, "time_s"));
        if (num(m, "path_ratio") > 0) path_ratios.push_back(num(m, "path_ratio"));
        if (std::isfinite(num(m, "min_clearance_m")))
          clearances_m.push_back(num(m, "min_clearance_m"));
      } else if (oc == "collision") {
        ++collision;
        if (m["collision_at_fault"].is_boolean()) {
          ++(m["collision_at_fault"].get<bool>() ? at_fault : not_at_fault);
        }
      } else if (oc == "timeout") {
        ++timeout;
      } else {
        ++other;
      }
    }
  }
  double rate(std::size_t k) const {
    return missions == 0 ? NAN : static_cast<double>(k) / static_cast<double>(missions);
  }
};

// Two panels: fw RSS at mission start/end (MiB); control cycles and CAN frames per sim s.
void plot(const std::vector<ordered_json>& m, const std::string& path) {
  const int w = 900, h = 600, left = 70, right = 20, panel = 250;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto draw = [&](int top, const char* title, std::initializer_list<const char*> keys,
                  std::initializer_list<cv::Scalar> colours, double scale) {
    double lo = 1e18, hi = -1e18;
    for (const auto& x : m) {
      for (const char* k : keys) {
        const double v = num(x, k) * scale;
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    if (!(hi >= lo)) return;
    const double pad = std::max(1e-6, (hi - lo) * 0.1 + 0.01 * std::fabs(hi));
    lo -= pad;
    hi += pad;
    cv::rectangle(img, {left, top}, {w - right, top + panel}, cv::Scalar(0, 0, 0));
    cv::putText(img, title, {left + 5, top + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
    char b[64];
    std::snprintf(b, sizeof b, "%.4g", hi);
    cv::putText(img, b, {2, top + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    std::snprintf(b, sizeof b, "%.4g", lo);
    cv::putText(img, b, {2, top + panel}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    auto colour = colours.begin();
    for (const char* k : keys) {
      cv::Point prev{-1, -1};
      for (std::size_t i = 0; i < m.size(); ++i) {
        const double v = num(m[i], k) * scale;
        if (!std::isfinite(v)) continue;
        const int x = left + static_cast<int>((w - left - right) * (static_cast<double>(i) + 0.5) /
                                              static_cast<double>(m.size()));
        const int y = top + panel - static_cast<int>(panel * (v - lo) / (hi - lo));
        cv::circle(img, {x, y}, 2, *colour, cv::FILLED);
        if (prev.x >= 0) cv::line(img, prev, {x, y}, *colour, 1);
        prev = {x, y};
      }
      ++colour;
    }
  };
  draw(20, "parallax-fw RSS, MiB: start (blue), end (red) of each mission",
       {"rss_start_kib", "rss_end_kib"}, {cv::Scalar(200, 0, 0), cv::Scalar(0, 0, 200)},
       1.0 / 1024.0);
  draw(20 + panel + 40, "per sim second: control cycles (blue), CAN frames / 4 (red); x: mission",
       {"control_cycles_per_s", "can_frames_per_s_4"},
       {cv::Scalar(200, 0, 0), cv::Scalar(0, 0, 200)}, 1.0);
  cv::imwrite(path, img);
}

void declare_options(CLI::App& app, Options& o) {
  namespace cli = parallax::cli;
  cli::value(app, "--out", o.out, "outputs: DIR/<n>/report.json, DIR/summary.json, DIR/soak.png",
             {.metavar = "DIR"})
      ->required();
  cli::value(app, "--worlds", o.worlds,
             "the missions' worlds: a world spec (parallax-hil --world) whose seed each mission "
             "replaces: {seed} where it goes (random:{seed},moving=2), or a kind and options "
             "alone (random, clutter, clutter,density=1.5: the seed after the kind); an "
             "sdf:FILE,... world is driven again by every mission",
             {.metavar = "SPEC"});
  CLI::Option* hours =
      cli::value(app, "--sim-hours", o.sim_hours, "simulated time to run, in missions",
                 {.unit = "h", .above = 0.0});
  cli::value(app, "--missions", o.missions, "run this many missions instead of --sim-hours",
             {.min = 1, .metavar = "N"})
      ->excludes(hours);
  cli::value(app, "--first-seed", o.first_seed, "world seed of the first mission (then +1 each)");
  cli::value(app, "--timeout-s", o.timeout_s, "each mission's simulated time limit",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--models", o.models, "model directory for parallax-fw", {.metavar = "DIR"});
  cli::list(app, "--fw-arg", o.fw_args, "extra argument for parallax-fw (parallax-hil --fw-arg)",
            {.metavar = "ARG"});
  const Spec here{.metavar = "PATH", .default_text = "next to this build"};
  CLI::Option* realtime = cli::flag(
      app, "--realtime", o.realtime,
      "each mission on the realtime clock (parallax-hil --clock realtime; parallax-fw on plain "
      "CFS scheduling unless --fw-realtime), after the same world in lockstep: the summary "
      "compares the two world by world");
  cli::flag(app, "--no-compare-lockstep", o.compare_lockstep,
            "with --realtime: no lockstep missions, no comparison", false)
      ->needs(realtime);
  cli::flag(app, "--fw-realtime", o.fw_realtime,
            "with --realtime: parallax-fw --realtime in the realtime missions (SCHED_FIFO, "
            "pinning, mlockall where granted)")
      ->needs(realtime);
  cli::value(app, "--hil", o.hil, "parallax-hil", here);
  cli::value(app, "--sim", o.sim, "parallax-sim", here);
  cli::value(app, "--firmware", o.firmware, "parallax-fw", here);
  parallax::cli::footer(
      app,
      "Exit status: 0 when no mission missed a deadline, allocated after init or grew in memory "
      "by more than 1 MiB (a realtime mission's misses are counted, not failed); 3 otherwise; 4 "
      "when the --realtime comparison does not hold (realtime success more than 2 points below "
      "lockstep's, or a collision lockstep does not have); 1 when a mission could not be run; 2 "
      "usage (also a --worlds spec that is no world).");
}

// parallax-hil's command line for mission `n` on `clock` (lockstep | realtime).
std::vector<std::string> hil_command(const Options& o, int n, const std::string& world,
                                     const fs::path& dir, const std::string& clock) {
  std::vector<std::string> a = {
      o.hil,
      "--quiet",
      "--world",
      world,
      "--timeout-s",
      std::to_string(o.timeout_s),
      "--save-every",
      "0",
      "--channel",
      "soak" + std::to_string(getpid()) + "_" + std::to_string(n) + clock.substr(0, 1),
      "--out",
      dir.string(),
      "--sim",
      o.sim,
      "--firmware",
      o.firmware,
      "--clock",
      clock};
  if (clock == "realtime") {
    a.emplace_back("--end-grace-s");
    a.push_back(std::to_string(kRealtimeEndGrace_s));
    if (o.fw_realtime) {
      a.emplace_back("--fw-arg");
      a.emplace_back("--realtime");
    }
  }
  if (!o.models.empty()) {
    a.emplace_back("--models");
    a.push_back(o.models);
  }
  for (const auto& f : o.fw_args) {
    a.emplace_back("--fw-arg");
    a.push_back(f);
  }
  return a;
}

// parallax-fw's resident memory while the mission's simulated time runs, KiB (-1: none).
struct RssSamples {
  long start = -1, end = -1, max = -1;
  int samples = 0;
};

// The simulated time before "start" is sampled: the firmware's first control cycles touch
// its arenas' pages for the first time (18.8 → 26.7 MiB within the first 0.5 s of a
// clutter mission, then +36 KiB to 6 s), which is not the loop's memory growing.
constexpr double kRssWarmupSimS = 1.0;

// Waits for the mission to end, sampling the firmware's memory.
RssSamples follow_mission(parallax::hil::ChildProcess& hil, const fs::path& dir, bool realtime) {
  RssSamples r;
  pid_t fw = -1;
  parallax::hil::JsonLinesTail progress((dir / "progress.jsonl").string());
  double sim_t_s = NAN;  // the simulator's last progress line's time
  while (!hil.poll()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (fw < 0) fw = firmware_child(hil.pid());
    if (fw < 0) continue;
    // "Start" is the first sample once kRssWarmupSimS of simulated time has run (the
    // firmware has loaded its models, planned its arenas, attached and run its first
    // cycles; sampling at the simulator's first progress line caught that first touch
    // under load: +1048 KiB in a 3 s mission on a busy CI machine), "end"
    // the last one before the simulator wrote its report: after that the firmware is
    // shutting down and frees its arenas (a drop of ~8 MiB was sampled there, which is
    // not the loop's memory). In real time the simulator does not wait for the firmware:
    // its first line can come while the firmware still loads its models (and, with
    // --realtime, before mlockall faults everything in: 22 → 87 MiB), so there "start" waits
    // for the firmware's telemetry file too (stdio-buffered: its first 4 KiB reach the file
    // ~2 s into the mission, well after the first control job).
    std::error_code ec;
    if (r.samples == 0) {
      for (const nlohmann::json& line : progress.read_new())
        if (line.is_object() && line.contains("t_s") && line["t_s"].is_number())
          sim_t_s = line["t_s"].get<double>();
      if (!(sim_t_s >= kRssWarmupSimS)) continue;
    }
    if (realtime && (fs::file_size(dir / "telemetry.jsonl", ec) == 0 || ec)) continue;
    if (fs::exists(dir / "sim.json", ec)) continue;
    const long kib = rss_kib(fw);
    if (kib < 0) continue;
    if (++r.samples == 1) r.start = kib;
    r.end = kib;
    r.max = std::max(r.max, kib);
  }
  return r;
}

// The 1-minute load average now (NaN when the system does not say).
double load_1m() {
  double l[1] = {NAN};
  return getloadavg(l, 1) == 1 ? l[0] : NAN;
}

// The host's busy CPU time so far (user, nice, system, irq, softirq and steal of every
// CPU, from /proc/stat), in seconds; NaN when unreadable.
double host_busy_cpu_s() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  unsigned long long v[8] = {};
  if (!(f >> cpu) || cpu != "cpu") return NAN;
  for (auto& x : v) {
    if (!(f >> x)) return NAN;
  }
  // user nice system idle iowait irq softirq steal
  const unsigned long long busy = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];
  return static_cast<double>(busy) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// CPU time of this process's reaped children and their reaped descendants (parallax-hil,
// its simulator and firmware), in seconds.
double children_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return s(ru.ru_utime) + s(ru.ru_stime);
}

// The machine's load around one realtime mission: the 1-minute average as it started and
// as it ended (which counts the soak's own processes, the lockstep mission just before
// included), and over the mission the CPUs' worth of work that other processes did (host
// busy time minus the mission's own) and the mission's own.
struct LoadSamples {
  double start = NAN, end = NAN;
  double others_cpus = NAN, mission_cpus = NAN;
};

// Samples around a mission: begin() before it starts, end() after parallax-hil was reaped.
class LoadMeter {
 public:
  void begin() {
    s_.start = load_1m();
    busy0_ = host_busy_cpu_s();
    own0_ = children_cpu_s();
    t0_ = std::chrono::steady_clock::now();
  }
  LoadSamples end() {
    s_.end = load_1m();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double own = children_cpu_s() - own0_;
    const double busy = host_busy_cpu_s() - busy0_;
    if (wall > 0) {
      s_.mission_cpus = own / wall;
      s_.others_cpus = std::max(0.0, busy - own) / wall;
    }
    return s_;
  }

 private:
  LoadSamples s_;
  double busy0_ = NAN, own0_ = NAN;
  std::chrono::steady_clock::time_point t0_;
};

// A firmware task's releases and the jobs it lost (deadline misses + skipped releases).
void task_record(const json& fwr, const char* task, ordered_json& m) {
  const json t =
      fwr.is_object() && fwr.contains(task) && fwr[task].is_object() && fwr[task].contains("task")
          ? json(fwr[task]["task"])
          : json();
  const std::string name(task);
  m[name + "_releases"] = number_or_null(num(t, "releases"));
  const double missed = num(t, "deadline_misses") + num(t, "skipped_releases");
  m[name + "_jobs_missed"] = number_or_null(missed);
}

// A realtime mission's own fields: how well the simulator kept real time (its report's
// realtime_keeping), the load, the firmware's scheduling and its lost jobs.
void realtime_record(const json& rep, const LoadSamples& load, ordered_json& m) {
  const json sim = rep.is_object() ? rep["sim_report"] : json();
  const json keeping =
      sim.is_object() && sim.contains("realtime_keeping") ? sim["realtime_keeping"] : json();
  m["sim_realtime_keeping"] = keeping;
  m["sim_kept_real_time"] = parallax::soak::sim_kept_real_time(keeping, {});
  m["sim_lag_max_ms"] = number_or_null(num(keeping, "lag_max_ms"));
  m["sim_realtime_factor"] = number_or_null(num(keeping, "realtime_factor"));
  m["load_1m_start"] = number_or_null(load.start);
  m["load_1m_end"] = number_or_null(load.end);
  m["others_cpus"] = number_or_null(load.others_cpus);
  m["mission_cpus"] = number_or_null(load.mission_cpus);
  const json fwr = rep.is_object() ? rep["firmware_report"] : json();
  m["firmware_scheduling"] =
      fwr.is_object() && fwr.contains("config") && fwr["config"].contains("realtime")
          ? ordered_json(fwr["config"]["realtime"])
          : ordered_json();
  task_record(fwr, "control", m);
  task_record(fwr, "perception", m);
  const json e2e = rep.is_object() ? rep["e2e_latency_us"] : json();
  m["e2e_latency_p99_us"] = number_or_null(num(e2e, "p99"));
}

// One mission's line of the summary, from parallax-hil's report and the memory samples;
// a realtime mission's (`load` given) also has realtime_record's fields.
ordered_json mission_record(int n, const std::string& world, const json& rep, const RssSamples& rss,
                            const LoadSamples* load = nullptr) {
  ordered_json m;
  m["mission"] = n;
  m["world"] = world;
  m["clock"] = load != nullptr ? "realtime" : "lockstep";
  m["outcome"] = rep.is_object() ? rep.value("outcome", "?") : "no report";
  const double t = num(rep, "time_s");
  m["time_s"] = t;
  m["collision_at_fault"] = rep.is_object() && rep.contains("collision_at_fault")
                                ? ordered_json(rep["collision_at_fault"])
                                : ordered_json();
  const json sim = rep.is_object() ? rep["sim_report"] : json();
  const bool collided = m["outcome"] == "collision";
  m["collision_time_s"] = collided ? number_or_null(num(sim, "collision_time_s")) : ordered_json();
  m["collision_speed_into_m_s"] =
      collided ? number_or_null(num(sim, "collision_speed_into_m_s")) : ordered_json();
  m["collision_obstacle_id"] =
      collided ? number_or_null(num(sim, "collision_obstacle_id")) : ordered_json();
  m["path_ratio"] = number_or_null(num(rep, "path_ratio"));
  m["min_clearance_m"] = number_or_null(num(rep, "min_clearance_m"));
  m["wall_s"] = num(rep, "wall_s");
  m["deadline_misses"] = num(rep, "deadline_misses");
  m["heap_allocs_after_init"] = num(rep, "heap_allocs_after_init");
  m["can_errors"] = num(rep, "can_errors");
  m["dropped_frames"] = num(rep, "dropped_frames");
  const json fwr = rep.is_object() ? rep["firmware_report"] : json(nullptr);
  const double cycles =
      fwr.is_object() && fwr.contains("control") ? num(fwr["control"], "cycles") : NAN;
  m["control_cycles_per_s"] = t > 0 ? cycles / t : NAN;
  m["can_frames_per_s_4"] = t > 0 ? num(rep, "can_frames") / t / 4.0 : NAN;
  m["rss_start_kib"] = rss.start >= 0 ? json(rss.start) : json(nullptr);
  m["rss_end_kib"] = rss.end >= 0 ? json(rss.end) : json(nullptr);
  m["rss_max_kib"] = rss.max >= 0 ? json(rss.max) : json(nullptr);
  m["rss_samples"] = rss.samples;
  // In real time a deadline miss is the machine's as much as the firmware's: counted
  // (realtime_record), not a reason to call the mission unclean.
  m["clean"] = rep.is_object() && (load != nullptr || num(rep, "deadline_misses") == 0) &&
               num(rep, "heap_allocs_after_init") == 0 &&
               (rss.start < 0 || rss.end - rss.start <= 1024);
  if (load != nullptr) realtime_record(rep, *load, m);
  return m;
}

// "1h05m", "12m30s", "45s": an ETA as a person reads it; "?" before there is a rate.
std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char b[32];
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, t / 60 % 60);
  } else if (t >= 60) {
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(b, sizeof b, "%lds", t);
  }
  return b;
}

// The progress line's tail: how far the run is, the outcome rates so far, missions per
// wall minute and the wall time still to go (from the rate so far: remaining missions for
// --missions, remaining simulated time for --sim-hours).
std::string progress_text(const Options& o, const std::vector<ordered_json>& missions, double sim_s,
                          double wall_s) {
  const OutcomeRates r(missions);
  const double done_n = static_cast<double>(missions.size());
  double eta_s = NAN;
  char where[48];
  if (o.missions) {
    std::snprintf(where, sizeof where, "%zu/%lld", missions.size(), *o.missions);
    eta_s = (static_cast<double>(*o.missions) - done_n) * wall_s / done_n;
  } else {
    const double goal_s = o.sim_hours * 3600.0;
    std::snprintf(where, sizeof where, "%.0f%% of %g h", 100.0 * std::min(1.0, sim_s / goal_s),
                  o.sim_hours);
    if (sim_s > 0) eta_s = std::max(0.0, goal_s - sim_s) * wall_s / sim_s;
  }
  char b[200];
  std::snprintf(b, sizeof b, "%s  goal %.0f%% coll %.0f%% tout %.0f%%  %.2f missions/min  ETA %s",
                where, 100 * r.rate(r.goal), 100 * r.rate(r.collision), 100 * r.rate(r.timeout),
                wall_s > 0 ? 60.0 * done_n / wall_s : 0.0, duration_text(eta_s).c_str());
  return b;
}

// What the run has done so far: the soak's missions (realtime ones with --realtime), the
// lockstep missions on the same worlds (--realtime only), their simulated time, and how many
// were not clean.
struct SoakRun {
  std::vector<ordered_json> missions, lockstep;
  double sim_s = 0.0;
  int bad = 0;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
};

// One mission through parallax-hil into `dir` on `clock`: its summary record, or nothing
// when it could not be run (the reason on stderr).
std::optional<ordered_json> run_one(const Options& o, int n, const std::string& world,
                                    const std::string& clock, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  parallax::hil::ChildProcess hil;
  LoadMeter meter;
  meter.begin();
  if (!hil.start(hil_command(o, n, world, dir, clock), dir.string() + ".txt")) {
    std::fprintf(stderr, "parallax-soak: %s\n", hil.error().c_str());
    return std::nullopt;
  }
  const RssSamples rss = follow_mission(hil, dir, clock == "realtime");
  const LoadSamples load = meter.end();
  const json rep = read_json_file(dir / "report.json");
  if (!rep.is_object()) {
    std::fprintf(stderr, "parallax-soak: mission %d (%s, %s) wrote no report; see %s.txt\n", n,
                 world.c_str(), clock.c_str(), dir.string().c_str());
    return std::nullopt;
  }
  return mission_record(n, world, rep, rss, clock == "realtime" ? &load : nullptr);
}

// The mission's line: outcome, time, counters; a realtime one also the simulator's lag and
// the load.
void print_mission(const ordered_json& m) {
  char extra[160] = "";
  if (m["clock"] == "realtime") {
    std::snprintf(extra, sizeof extra,
                  "  sim lag max %s ms%s  load %s (others %s CPUs)  jobs missed %s+%s",
                  fmt_num(num(m, "sim_lag_max_ms")).c_str(),
                  m["sim_kept_real_time"].get<bool>() ? "" : " (BEHIND)",
                  fmt_num(num(m, "load_1m_end")).c_str(), fmt_num(num(m, "others_cpus")).c_str(),
                  fmt_num(num(m, "control_jobs_missed")).c_str(),
                  fmt_num(num(m, "perception_jobs_missed")).c_str());
  }
  std::printf("[soak] %3d %-8s %-14s %-10s %6.1f s sim  rss %s→%s KiB  misses %g  allocs %g%s\n",
              m["mission"].get<int>(), m["clock"].get<std::string>().c_str(),
              m["world"].get<std::string>().c_str(), m["outcome"].get<std::string>().c_str(),
              num(m, "time_s"), fmt_num(num(m, "rss_start_kib")).c_str(),
              fmt_num(num(m, "rss_end_kib")).c_str(), num(m, "deadline_misses"),
              num(m, "heap_allocs_after_init"), extra);
}

// BGR colour of an outcome in compare.png.
cv::Scalar outcome_colour(const std::string& oc) {
  if (oc == "goal") return {80, 175, 76};
  if (oc == "collision") return {54, 67, 244};
  if (oc == "timeout") return {170, 170, 170};
  return {0, 152, 255};
}

// compare.png: per world (x), lockstep's outcome (top row) and realtime's (middle row) as
// coloured cells, a realtime-only collision marked with an X; below, the simulator's worst
// lag behind the wall clock (bars, red where it did not keep real time) and the 1-minute
// load at the mission's end (line).
void plot_compare(const std::vector<ordered_json>& ls, const std::vector<ordered_json>& rt,
                  const std::string& path) {
  const std::size_t n = std::min(ls.size(), rt.size());
  const int left = 90, right = 20, cell_h = 40, w = 1000, h = 420, top = 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img,
              "outcome per world: goal (green), collision (red), timeout (grey), other (orange); "
              "X: realtime only",
              {5, 20}, font, 0.45, {0, 0, 0});
  if (n == 0) {
    cv::imwrite(path, img);
    return;
  }
  const double cw = static_cast<double>(w - left - right) / static_cast<double>(n);
  cv::putText(img, "lockstep", {5, top + 25}, font, 0.45, {0, 0, 0});
  cv::putText(img, "realtime", {5, top + cell_h + 30}, font, 0.45, {0, 0, 0});
  const int plot_top = top + 2 * cell_h + 40, plot_h = h - plot_top - 30;
  double lag_hi = 1.0, load_hi = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(num(rt[i], "sim_lag_max_ms")))
      lag_hi = std::max(lag_hi, num(rt[i], "sim_lag_max_ms"));
    if (std::isfinite(num(rt[i], "load_1m_end")))
      load_hi = std::max(load_hi, num(rt[i], "load_1m_end"));
  }
  cv::Point prev{-1, -1};
  for (std::size_t i = 0; i < n; ++i) {
    const int x0 = left + static_cast<int>(cw * static_cast<double>(i));
    const int x1 = left + static_cast<int>(cw * static_cast<double>(i + 1)) - 1;
    const std::string ol = ls[i]["outcome"].get<std::string>();
    const std::string orr = rt[i]["outcome"].get<std::string>();
    cv::rectangle(img, {x0, top}, {x1, top + cell_h - 2}, outcome_colour(ol), cv::FILLED);
    cv::rectangle(img, {x0, top + cell_h + 5}, {x1, top + 2 * cell_h + 3}, outcome_colour(orr),
                  cv::FILLED);
    if (orr == "collision" && ol != "collision") {
      cv::line(img, {x0, top + cell_h + 5}, {x1, top + 2 * cell_h + 3}, {0, 0, 0}, 2);
      cv::line(img, {x0, top + 2 * cell_h + 3}, {x1, top + cell_h + 5}, {0, 0, 0}, 2);
    }
    const double lag = num(rt[i], "sim_lag_max_ms");
    if (std::isfinite(lag)) {
      const int bh = static_cast<int>(plot_h * lag / lag_hi);
      const bool kept = rt[i].value("sim_kept_real_time", false);
      cv::rectangle(img, {x0 + 1, plot_top + plot_h - bh},
                    {std::max(x0 + 1, x1 - 1), plot_top + plot_h},
                    kept ? cv::Scalar(200, 150, 100) : cv::Scalar(0, 0, 220), cv::FILLED);
    }
    const double load = num(rt[i], "load_1m_end");
    if (std::isfinite(load)) {
      const cv::Point p{(x0 + x1) / 2,
                        plot_top + plot_h - static_cast<int>(plot_h * load / load_hi)};
      if (prev.x >= 0) cv::line(img, prev, p, {0, 0, 0}, 1);
      cv::circle(img, p, 2, {0, 0, 0}, cv::FILLED);
      prev = p;
    }
  }
  cv::rectangle(img, {left, plot_top}, {w - right, plot_top + plot_h}, {0, 0, 0});
  char b[160];
  std::snprintf(b, sizeof b,
                "realtime: simulator's worst lag (bars, max %.3g ms; red: behind) and 1-min load "
                "(line, max %.3g); x: world",
                lag_hi, load_hi);
  cv::putText(img, b, {left, plot_top - 8}, font, 0.42, {0, 0, 0});
  cv::imwrite(path, img);
}

// How a set of missions ended and what drifted: the summary's fields over `missions`.
ordered_json outcome_summary(const std::vector<ordered_json>& missions) {
  ordered_json s;
  ordered_json outcomes = ordered_json::object();
  double misses = 0, allocs = 0, can_errors = 0, growth_max = -1e18, growth_min = 1e18;
  double cyc_lo = 1e18, cyc_hi = -1e18;
  int bad = 0;
  for (const auto& m : missions) {
    const std::string oc = m["outcome"].get<std::string>();
    outcomes[oc] = outcomes.value(oc, 0) + 1;
    misses += std::isfinite(num(m, "deadline_misses")) ? num(m, "deadline_misses") : 0;
    allocs +=
        std::isfinite(num(m, "heap_allocs_after_init")) ? num(m, "heap_allocs_after_init") : 0;
    can_errors += std::isfinite(num(m, "can_errors")) ? num(m, "can_errors") : 0;
    if (m["rss_start_kib"].is_number() && m["rss_end_kib"].is_number()) {
      const double g = num(m, "rss_end_kib") - num(m, "rss_start_kib");
      growth_max = std::max(growth_max, g);
      growth_min = std::min(growth_min, g);
    }
    const double c = num(m, "control_cycles_per_s");
    if (std::isfinite(c)) {
      cyc_lo = std::min(cyc_lo, c);
      cyc_hi = std::max(cyc_hi, c);
    }
    bad += m["clean"].get<bool>() ? 0 : 1;
  }
  s["outcomes"] = outcomes;
  const OutcomeRates r(missions);
  s["success_rate"] = number_or_null(r.rate(r.goal));
  s["collision_rate"] = number_or_null(r.rate(r.collision));
  s["at_fault_collision_rate"] = number_or_null(r.rate(r.at_fault));
  s["not_at_fault_collision_rate"] = number_or_null(r.rate(r.not_at_fault));
  s["timeout_rate"] = number_or_null(r.rate(r.timeout));
  s["other_rate"] = number_or_null(r.rate(r.other));
  s["time_to_goal_s_median"] = number_or_null(median(r.times_to_goal_s));
  s["time_to_goal_s_mean"] = number_or_null(mean(r.times_to_goal_s));
  s["path_ratio_median"] = number_or_null(median(r.path_ratios));
  s["min_clearance_m_median"] = number_or_null(median(r.clearances_m));
  s["deadline_misses_total"] = misses;
  s["heap_allocs_after_init_total"] = allocs;
  s["can_errors_total"] = can_errors;
  // No RSS at all (e.g. --firmware is a wrapper script: /proc shows the shell): null, "n/a".
  const bool have_rss = growth_min <= growth_max;
  s["rss_growth_within_mission_kib"] =
      have_rss ? ordered_json{{"min", growth_min}, {"max", growth_max}} : ordered_json();
  s["control_cycles_per_sim_s"] = {{"min", cyc_lo}, {"max", cyc_hi}};
  s["missions_not_clean"] = bad;
  s["per_mission"] = missions;
  return s;
}

// The realtime missions' load and the simulator's pace: the machine's CPUs, the 1-minute
// load (min, mean, max over the missions' start and end samples), the CPUs' worth other
// processes used during them (min, mean, max), the simulator's realtime factor over its
// loop (min, median) and worst lag.
ordered_json realtime_conditions(const std::vector<ordered_json>& rt) {
  std::vector<double> loads, factors, lags, others;
  for (const auto& m : rt) {
    if (std::isfinite(num(m, "others_cpus"))) others.push_back(num(m, "others_cpus"));
    for (const char* k : {"load_1m_start", "load_1m_end"})
      if (std::isfinite(num(m, k))) loads.push_back(num(m, k));
    if (std::isfinite(num(m, "sim_realtime_factor")))
      factors.push_back(num(m, "sim_realtime_factor"));
    if (std::isfinite(num(m, "sim_lag_max_ms"))) lags.push_back(num(m, "sim_lag_max_ms"));
  }
  auto lo = [](const std::vector<double>& v) {
    return v.empty() ? ordered_json() : ordered_json(*std::min_element(v.begin(), v.end()));
  };
  auto hi = [](const std::vector<double>& v) {
    return v.empty() ? ordered_json() : ordered_json(*std::max_element(v.begin(), v.end()));
  };
  return {
      {"cpus", sysconf(_SC_NPROCESSORS_ONLN)},
      {"load_1m", {{"min", lo(loads)}, {"mean", number_or_null(mean(loads))}, {"max", hi(loads)}}},
      {"others_cpus",
       {{"min", lo(others)}, {"mean", number_or_null(mean(others))}, {"max", hi(others)}}},
      {"sim_realtime_factor", {{"min", lo(factors)}, {"median", number_or_null(median(factors))}}},
      {"sim_lag_max_ms", hi(lags)}};
}

int write_summary(const Options& o, const SoakRun& run);

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parallax::cli::Cli cli("parallax-soak",
                         "Lockstep HIL missions one after another, a different world seed each "
                         "(random worlds unless --worlds), for --sim-hours of simulated time or "
                         "--missions N: outcome rates per run and a summary of what drifted; "
                         "--realtime: each world on the realtime clock, compared with lockstep.");
  declare_options(cli.app(), o);
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  // The spec is checked on the first mission's world before anything runs: a typo is a
  // usage error, not a batch of failed missions.
  const std::string first_world = world_for(o.worlds, o.first_seed);
  if (first_world.empty()) {
    std::fprintf(stderr,
                 "parallax-soak: --worlds %s: the spec has a seed of its own; write {seed} where "
                 "each mission's seed goes (e.g. random:{seed},moving=2) or give the kind alone\n",
                 o.worlds.c_str());
    return 2;
  }
  const auto checked = parallax::sim::make_world(first_world);
  for (const std::string& w : checked.warnings)
    std::fprintf(stderr, "parallax-soak: warning: %s\n", w.c_str());
  if (const auto& w = checked; !w.ok()) {
    std::fprintf(stderr, "parallax-soak: --worlds %s: %s\n", o.worlds.c_str(), w.error.c_str());
    return 2;
  }
  const fs::path root = build_root();
  if (o.hil.empty()) o.hil = (root / "tools" / "hil" / "parallax-hil").string();
  if (o.sim.empty()) o.sim = (root / "sim_hal" / "parallax-sim").string();
  if (o.firmware.empty()) o.firmware = (root / "firmware" / "main" / "parallax-fw").string();
  fs::create_directories(o.out);
  SoakRun run;
  for (int n = 0; !done(o, run.missions.size(), run.sim_s); ++n) {
    const std::string world = world_for(o.worlds, o.first_seed + n);
    const fs::path base = fs::path(o.out) / std::to_string(n);
    if (o.realtime && o.compare_lockstep) {
      // Lockstep first: its outcome is the reference the realtime run is held to.
      const auto l = run_one(o, n, world, "lockstep", base / "lockstep");
      if (!l) return 1;
      run.bad += (*l)["clean"].get<bool>() ? 0 : 1;
      run.lockstep.push_back(*l);
      print_mission(*l);
    }
    const auto m = run_one(o, n, world, o.realtime ? "realtime" : "lockstep",
                           o.realtime ? base / "realtime" : base);
    if (!m) return 1;
    run.bad += (*m)["clean"].get<bool>() ? 0 : 1;
    const double t = num(*m, "time_s");
    run.sim_s += std::isfinite(t) ? t : 0.0;
    run.missions.push_back(*m);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
    print_mission(*m);
    std::printf("[soak]     total %.0f s sim  %s\n", run.sim_s,
                progress_text(o, run.missions, run.sim_s, wall_s).c_str());
    std::fflush(stdout);
    // After every mission: a partial run counts too (the last one is written below).
    if (!done(o, run.missions.size(), run.sim_s)) write_summary(o, run);
  }
  return write_summary(o, run);
}

namespace {

int write_summary(const Options& o, const SoakRun& run) {
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
  ordered_json s;
  s["worlds"] = o.worlds;
  s["first_seed"] = o.first_seed;
  s["timeout_s"] = o.timeout_s;
  s["sim_hours_requested"] = o.missions ? ordered_json() : ordered_json(o.sim_hours);
  s["missions_requested"] = o.missions ? ordered_json(*o.missions) : ordered_json();
  s["missions"] = run.missions.size();
  s["sim_s"] = run.sim_s;
  s["wall_s"] = wall_s;
  s["clock"] = o.realtime ? "realtime" : "lockstep";
  s["fw_args"] = o.fw_args;
  const bool compare = o.realtime && o.compare_lockstep;
  if (o.realtime) {
    s["firmware_realtime_scheduling"] = o.fw_realtime;
    s["compare_lockstep"] = compare;
  }
  const ordered_json block = outcome_summary(run.missions);
  for (const auto& [k, v] : block.items()) {
    if (k != "per_mission") s[k] = v;
  }
  s["missions_not_clean"] = run.bad;
  ordered_json cmp;
  if (o.realtime) {
    s["realtime_conditions"] = realtime_conditions(run.missions);
    if (compare) {
      cmp = parallax::soak::compare_clocks(run.lockstep, run.missions, {});
      cmp["where_sim_kept_real_time"] =
          parallax::soak::compare_where_sim_kept_real_time(run.lockstep, run.missions, {});
      s["comparison"] = cmp;
      ordered_json ls = outcome_summary(run.lockstep);
      ls.erase("per_mission");
      s["lockstep"] = ls;
    }
  }
  s["per_mission"] = block["per_mission"];
  if (compare) s["lockstep_per_mission"] = run.lockstep;
  s["complete"] = done(o, run.missions.size(), run.sim_s);
  std::ofstream(fs::path(o.out) / "summary.json") << s.dump(2) << "\n";
  plot(run.missions, (fs::path(o.out) / "soak.png").string());
  if (compare) plot_compare(run.lockstep, run.missions, (fs::path(o.out) / "compare.png").string());
  if (!s["complete"].get<bool>()) return 0;
  const OutcomeRates r(run.missions);
  const bool have_rss = s["rss_growth_within_mission_kib"].is_object();
  std::printf(
      "[soak] %zu missions on %s%s, %.0f s sim in %.0f s wall; success %.1f%%, collision "
      "%.1f%% (at fault %.1f%%), timeout %.1f%%, other %.1f%%; time to goal median %s s, mean %s "
      "s; path ratio median %s; deadline misses %g, heap allocs after init %g, RSS growth within "
      "a mission %s KiB; %s/summary.json\n",
      run.missions.size(), o.worlds.c_str(), o.realtime ? " in real time" : "", run.sim_s, wall_s,
      100 * r.rate(r.goal), 100 * r.rate(r.collision), 100 * r.rate(r.at_fault),
      100 * r.rate(r.timeout), 100 * r.rate(r.other), fmt_num(median(r.times_to_goal_s)).c_str(),
      fmt_num(mean(r.times_to_goal_s)).c_str(), fmt_num(median(r.path_ratios)).c_str(),
      num(s, "deadline_misses_total"), num(s, "heap_allocs_after_init_total"),
      have_rss ? (fmt_num(num(s["rss_growth_within_mission_kib"], "min")) + ".." +
                  fmt_num(num(s["rss_growth_within_mission_kib"], "max")))
                     .c_str()
               : "n/a",
      o.out.c_str());
  if (compare) {
    const ordered_json& rc = s["realtime_conditions"];
    std::printf(
        "[soak] realtime vs lockstep on %d worlds: success %s%% vs %s%% (gap %s points, bound "
        "%g), realtime-only collisions %zu, lockstep-only %zu; simulator behind real time in %zu "
        "missions; load (1 min) %s..%s, other processes %s CPUs on average, on %ld CPUs; %s\n",
        cmp["paired_worlds"].get<int>(), fmt_num(100 * num(cmp, "realtime_success_rate")).c_str(),
        fmt_num(100 * num(cmp, "lockstep_success_rate")).c_str(),
        fmt_num(num(cmp, "success_gap_points")).c_str(), num(cmp, "success_gap_points_max"),
        cmp["realtime_only_collisions"].size(), cmp["lockstep_only_collisions"].size(),
        cmp["realtime_missions_sim_behind"].size(), fmt_num(num(rc["load_1m"], "min")).c_str(),
        fmt_num(num(rc["load_1m"], "max")).c_str(), fmt_num(num(rc["others_cpus"], "mean")).c_str(),
        rc["cpus"].get<long>(), cmp["holds"].get<bool>() ? "holds" : "DOES NOT HOLD");
    const ordered_json& kept = cmp["where_sim_kept_real_time"];
    std::printf(
        "[soak] on the %d worlds whose simulator kept real time: success %s%% vs %s%% (gap %s "
        "points), realtime-only collisions %zu; %s\n",
        kept["paired_worlds"].get<int>(), fmt_num(100 * num(kept, "realtime_success_rate")).c_str(),
        fmt_num(100 * num(kept, "lockstep_success_rate")).c_str(),
        fmt_num(num(kept, "success_gap_points")).c_str(), kept["realtime_only_collisions"].size(),
        kept["holds"].get<bool>() ? "holds" : "does not hold");
    for (const auto& c : cmp["realtime_only_collisions"]) {
      std::printf("[soak]   realtime-only collision: %s at %s s, %s m/s into it (lockstep: %s)%s\n",
                  c["world"].get<std::string>().c_str(), fmt_num(num(c, "time_s")).c_str(),
                  fmt_num(num(c, "speed_into_m_s")).c_str(),
                  c["lockstep_outcome"].get<std::string>().c_str(),
                  c["sim_kept_real_time"].get<bool>() ? "" : ", simulator behind real time");
    }
    if (!cmp["error"].get<std::string>().empty())
      std::printf("[soak] comparison error: %s\n", cmp["error"].get<std::string>().c_str());
    if (!cmp["holds"].get<bool>()) return 4;
  }
  return run.bad == 0 ? 0 : 3;
}

}  // namespace
