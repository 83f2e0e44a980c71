// parallax-soak: hours of simulated time in lockstep HIL, as many missions on random worlds
// (a different seed each), each mission's report kept, and a summary that says whether
// anything drifted: deadline misses, heap allocations after init, parallax-fw's resident
// memory (sampled from /proc while each mission's simulated time runs: first and last sample), CAN
// errors, and the per-sim-second rates of control cycles and CAN frames.
//
// The options: parallax-soak --help.
//
// Writes DIR/<n>/report.json (parallax-hil's), DIR/summary.json and DIR/soak.png. Exit
// status 0 when no mission missed a deadline, allocated after init or grew in memory by
// more than 1 MiB; 3 otherwise; 1 when a mission could not be run.
#include <dirent.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tools/cli/cli.hpp"
#include "tools/hil/child_process.hpp"
#include "tools/hil/tool_files.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;
using parallax::cli::Spec;
using parallax::hil::build_root;
using parallax::hil::read_json_file;

struct Options {
  std::string out, hil, sim, firmware, models;
  double sim_hours = 1.0;
  long long first_seed = 1000;
  double timeout_s = 60.0;
};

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

std::string fmt_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

double num(const json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}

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
  cli::value(app, "--sim-hours", o.sim_hours, "simulated time to run, in missions",
             {.unit = "h", .above = 0.0});
  cli::value(app, "--first-seed", o.first_seed, "world seed of the first mission (then +1 each)");
  cli::value(app, "--timeout-s", o.timeout_s, "each mission's simulated time limit",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--models", o.models, "model directory for parallax-fw", {.metavar = "DIR"});
  const Spec here{.metavar = "PATH", .default_text = "next to this build"};
  cli::value(app, "--hil", o.hil, "parallax-hil", here);
  cli::value(app, "--sim", o.sim, "parallax-sim", here);
  cli::value(app, "--firmware", o.firmware, "parallax-fw", here);
  parallax::cli::footer(
      app,
      "Exit status: 0 when no mission missed a deadline, allocated after init or grew in memory "
      "by more than 1 MiB; 3 otherwise; 1 when a mission could not be run; 2 usage.");
}

// parallax-hil's command line for mission `n`.
std::vector<std::string> hil_command(const Options& o, int n, long long seed, const fs::path& dir) {
  std::vector<std::string> a = {
      o.hil,          "--quiet",
      "--world",      "random:" + std::to_string(seed),
      "--timeout-s",  std::to_string(o.timeout_s),
      "--save-every", "0",
      "--channel",    "soak" + std::to_string(getpid()) + "_" + std::to_string(n),
      "--out",        dir.string(),
      "--sim",        o.sim,
      "--firmware",   o.firmware};
  if (!o.models.empty()) {
    a.emplace_back("--models");
    a.push_back(o.models);
  }
  return a;
}

// parallax-fw's resident memory while the mission's simulated time runs, KiB (-1: none).
struct RssSamples {
  long start = -1, end = -1, max = -1;
  int samples = 0;
};

// Waits for the mission to end, sampling the firmware's memory.
RssSamples follow_mission(parallax::hil::ChildProcess& hil, const fs::path& dir) {
  RssSamples r;
  pid_t fw = -1;
  while (!hil.poll()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (fw < 0) fw = firmware_child(hil.pid());
    if (fw < 0) continue;
    // "Start" is the first sample once simulated time runs (the simulator's first progress
    // line: the firmware has loaded its models, planned its arenas and attached), "end"
    // the last one before the simulator wrote its report: after that the firmware is
    // shutting down and frees its arenas (a drop of ~8 MiB was sampled there, which is
    // not the loop's memory).
    std::error_code ec;
    if (fs::file_size(dir / "progress.jsonl", ec) == 0 || ec) continue;
    if (fs::exists(dir / "sim.json", ec)) continue;
    const long kib = rss_kib(fw);
    if (kib < 0) continue;
    if (++r.samples == 1) r.start = kib;
    r.end = kib;
    r.max = std::max(r.max, kib);
  }
  return r;
}

// One mission's line of the summary, from parallax-hil's report and the memory samples.
ordered_json mission_record(int n, long long seed, const json& rep, const RssSamples& rss) {
  ordered_json m;
  m["mission"] = n;
  m["world"] = "random:" + std::to_string(seed);
  m["outcome"] = rep.is_object() ? rep.value("outcome", "?") : "no report";
  const double t = num(rep, "time_s");
  m["time_s"] = t;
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
  m["clean"] = rep.is_object() && num(rep, "deadline_misses") == 0 &&
               num(rep, "heap_allocs_after_init") == 0 &&
               (rss.start < 0 || rss.end - rss.start <= 1024);
  return m;
}

int write_summary(const Options& o, const std::vector<ordered_json>& missions, double sim_s,
                  std::chrono::steady_clock::time_point t0, int bad);

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parallax::cli::Cli cli("parallax-soak",
                         "Hours of simulated time in lockstep HIL: missions on random worlds, a "
                         "different seed each, and a summary of what drifted.");
  declare_options(cli.app(), o);
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  const fs::path root = build_root();
  if (o.hil.empty()) o.hil = (root / "tools" / "hil" / "parallax-hil").string();
  if (o.sim.empty()) o.sim = (root / "sim_hal" / "parallax-sim").string();
  if (o.firmware.empty()) o.firmware = (root / "firmware" / "main" / "parallax-fw").string();
  fs::create_directories(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ordered_json> missions;
  double sim_s = 0.0;
  int bad = 0;
  for (int n = 0; sim_s < o.sim_hours * 3600.0; ++n) {
    const long long seed = o.first_seed + n;
    const fs::path dir = fs::path(o.out) / std::to_string(n);
    fs::remove_all(dir);
    parallax::hil::ChildProcess hil;
    if (!hil.start(hil_command(o, n, seed, dir),
                   (fs::path(o.out) / (std::to_string(n) + ".txt")).string())) {
      std::fprintf(stderr, "parallax-soak: %s\n", hil.error().c_str());
      return 1;
    }
    const RssSamples rss = follow_mission(hil, dir);
    const json rep = read_json_file(dir / "report.json");
    const ordered_json m = mission_record(n, seed, rep, rss);
    bad += m["clean"].get<bool>() ? 0 : 1;
    if (!rep.is_object()) return 1;
    const double t = num(rep, "time_s");
    sim_s += std::isfinite(t) ? t : 0.0;
    std::printf(
        "[soak] %3d %-14s %-10s %6.1f s sim  rss %ld→%ld KiB  misses %g  allocs %g  "
        "total %.0f s sim\n",
        n, m["world"].get<std::string>().c_str(), m["outcome"].get<std::string>().c_str(), t,
        rss.start, rss.end, num(rep, "deadline_misses"), num(rep, "heap_allocs_after_init"), sim_s);
    std::fflush(stdout);
    missions.push_back(m);
    write_summary(o, missions, sim_s, t0, bad);  // after every mission: a partial run counts too
  }
  return write_summary(o, missions, sim_s, t0, bad);
}

namespace {

int write_summary(const Options& o, const std::vector<ordered_json>& missions, double sim_s,
                  std::chrono::steady_clock::time_point t0, int bad) {
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ordered_json s;
  s["sim_hours_requested"] = o.sim_hours;
  s["missions"] = missions.size();
  s["sim_s"] = sim_s;
  s["wall_s"] = wall_s;
  ordered_json outcomes = ordered_json::object();
  double misses = 0, allocs = 0, can_errors = 0, growth_max = -1e18, growth_min = 1e18;
  double cyc_lo = 1e18, cyc_hi = -1e18;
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
  }
  s["outcomes"] = outcomes;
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
  s["complete"] = sim_s >= o.sim_hours * 3600.0;
  std::ofstream(fs::path(o.out) / "summary.json") << s.dump(2) << "\n";
  plot(missions, (fs::path(o.out) / "soak.png").string());
  if (!s["complete"].get<bool>()) return 0;
  std::printf(
      "[soak] %zu missions, %.0f s sim in %.0f s wall; deadline misses %g, heap allocs "
      "after init %g, RSS growth within a mission %s KiB; %s/summary.json\n",
      missions.size(), sim_s, wall_s, misses, allocs,
      have_rss ? (fmt_num(growth_min) + ".." + fmt_num(growth_max)).c_str() : "n/a", o.out.c_str());
  return bad == 0 ? 0 : 3;
}

}  // namespace
