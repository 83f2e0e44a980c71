// parallax-latency: the firmware's timing in real time against its budgets.
//
//   parallax-latency run --out DIR ...      realtime HIL missions, then as `report`
//   parallax-latency report --out DIR FIRMWARE.json...
// (the options: parallax-latency run --help).
//
// Writes DIR/latency.json (tools/latency/latency_report.hpp says what is in it) and
// DIR/latency.png, prints one line per stage and task. Exit status: 0 within every budget,
// 3 over one, 1 when it could not measure, 2 usage.
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tools/cli/cli.hpp"
#include "tools/hil/child_process.hpp"
#include "tools/hil/tool_files.hpp"
#include "tools/latency/latency_plot.hpp"
#include "tools/latency/latency_report.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;
using parallax::hil::build_root;
using parallax::hil::read_json_file;

struct Options {
  std::string mode, out, world = "paper6x6", models, hil, sim, firmware;
  int runs = 3;
  double timeout_s = 45.0;  // paper6x6 needs ~34 s: the mission reaches its goal
  bool realtime = true;
  bool share_cpus = false;
  std::string world_cpus = "all";  // where the simulator and the harness ran
  std::vector<std::string> fw_args, reports;
};

// run: the missions' options; report: --out and the reports. Both write into --out.
void declare_options(parallax::cli::Cli& cli, Options& o) {
  namespace cli_ns = parallax::cli;
  const cli_ns::Spec here{.metavar = "PATH", .default_text = "next to this build"};
  CLI::App& run = cli.command(
      "run",
      "N realtime HIL missions (parallax-hil --clock realtime; parallax-fw --realtime: "
      "SCHED_FIFO, mlockall, pinning where allowed), outputs in DIR/run-<i>/, then as `report` "
      "over their firmware.json");
  cli_ns::value(run, "--out", o.out, "outputs", {.metavar = "DIR"})->required();
  cli_ns::value(run, "--runs", o.runs, "missions", {.min = 1});
  cli_ns::value(run, "--world", o.world, "world of every mission", {.metavar = "W"});
  cli_ns::value(run, "--timeout-s", o.timeout_s, "each mission's time limit",
                {.unit = "s", .above = 0.0});
  cli_ns::flag(run, "--no-realtime", o.realtime, "parallax-fw without --realtime", false);
  cli_ns::flag(run, "--share-cpus", o.share_cpus,
               "let the simulator and the harness run on every CPU (default with --realtime: "
               "not on the last CPU, where parallax-fw pins its perception thread; a robot's "
               "camera and motors take no time on its perception core)",
               true);
  cli_ns::value(run, "--models", o.models, "model directory for parallax-fw", {.metavar = "DIR"});
  cli_ns::value(run, "--hil", o.hil, "parallax-hil", here);
  cli_ns::value(run, "--sim", o.sim, "parallax-sim", here);
  cli_ns::value(run, "--firmware", o.firmware, "parallax-fw", here);
  cli_ns::list(run, "--fw-arg", o.fw_args, "extra argument for parallax-fw", {.metavar = "A"});
  CLI::App& report =
      cli.command("report", "evaluate existing parallax-fw reports of realtime runs");
  cli_ns::value(report, "--out", o.out, "outputs", {.metavar = "DIR"})->required();
  report.add_option("reports", o.reports, "parallax-fw reports (firmware.json)")
      ->type_name("FIRMWARE.json")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->required();
  cli.app().require_subcommand(1);
  cli_ns::footer(
      cli.app(),
      "Writes DIR/latency.json and DIR/latency.png, prints one line per stage and task. Exit "
      "status: 0 within every budget, 3 over one, 1 when it could not measure, 2 usage.");
}

std::string fmt_us(const ordered_json& j, const char* k) {
  if (!j.is_object() || !j.contains(k) || !j[k].is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", j[k].get<double>());
  return b;
}

// With --realtime (and without --share-cpus) on more than one CPU: this process, and so the
// harness and the simulator it starts, on every CPU but the last. parallax-fw --realtime pins
// its own threads (perception on the last CPU) whatever it inherits. Returns the CPUs the
// world runs on ("0-2"), or "all".
std::string keep_world_off_perception_cpu(const Options& o) {
  if (!o.realtime || o.share_cpus) return "all";
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpus < 2 || cpus > CPU_SETSIZE) return "all";
  cpu_set_t set;
  CPU_ZERO(&set);
  for (long c = 0; c + 1 < cpus; ++c)
    CPU_SET(static_cast<std::size_t>(c), &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    std::fprintf(stderr, "parallax-latency: could not keep the simulator off CPU %ld: %s\n",
                 cpus - 1, std::strerror(errno));
    return "all";
  }
  return cpus == 2 ? "0" : "0-" + std::to_string(cpus - 2);
}

// One realtime mission per run; false when a run wrote no firmware report.
bool run_missions(const Options& o, std::vector<json>& reports, std::vector<std::string>& names) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= o.runs; ++i) {
    const fs::path dir = fs::path(o.out) / ("run-" + std::to_string(i));
    std::vector<std::string> a = {
        o.hil,          "--quiet",
        "--clock",      "realtime",
        "--world",      o.world,
        "--timeout-s",  std::to_string(o.timeout_s),
        "--save-every", "0",
        "--out",        dir.string(),
        "--channel",    "lat" + std::to_string(getpid()) + "_" + std::to_string(i),
        "--sim",        o.sim,
        "--firmware",   o.firmware};
    if (!o.models.empty()) {
      a.emplace_back("--models");
      a.push_back(o.models);
    }
    std::vector<std::string> fw = o.fw_args;
    if (o.realtime) fw.insert(fw.begin(), "--realtime");
    for (const auto& f : fw) {
      a.emplace_back("--fw-arg");
      a.push_back(f);
    }
    fs::create_directories(dir);
    parallax::hil::ChildProcess hil;
    if (!hil.start(a, (fs::path(o.out) / ("run-" + std::to_string(i) + ".txt")).string())) {
      std::fprintf(stderr, "parallax-latency: %s\n", hil.error().c_str());
      return false;
    }
    hil.wait_for(o.timeout_s * 3 + 60);
    if (hil.running()) hil.stop(5.0);
    const fs::path fw_report = dir / "firmware.json";
    json r = read_json_file(fw_report);
    if (r.is_null()) {
      std::fprintf(stderr, "parallax-latency: run %d wrote no %s (see %s.txt)\n", i,
                   fw_report.c_str(), dir.c_str());
      return false;
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json e2e = r.value("end_to_end_latency", json::object());
    std::printf(
        "[latency] run %d/%d: %s, %.1f s, end-to-end p99 %s us, realtime %s  "
        "(%.1f runs/min, ETA %.0f s)\n",
        i, o.runs, r.value("outcome", "?").c_str(), r.value("firmware_time_s", 0.0),
        fmt_us(e2e, "p99_us").c_str(),
        r.contains("config") ? r["config"].value("realtime", "?").c_str() : "?", 60.0 * i / el,
        el / i * (o.runs - i));
    std::fflush(stdout);
    reports.push_back(r);
    names.push_back(fw_report.string());
  }
  return true;
}

// The 1-minute load average (/proc/loadavg), NaN when unreadable.
double loadavg_1min() {
  std::ifstream f("/proc/loadavg");
  double v = NAN;
  if (!(f >> v)) return NAN;
  return v;
}

// Millions of instructions, or "-".
std::string fmt_mi(const ordered_json& j, const char* k) {
  if (!j.contains(k) || !j[k].is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", j[k].get<double>() / 1e6);
  return b;
}

void print_table(const ordered_json& rep) {
  std::printf("%-16s %10s %10s %10s %10s %8s %8s %9s  %s\n", "stage/task", "p50 us", "p99 us",
              "max us", "budget us", "x86 Mi", "a64 Mi", "A72 us", "");
  for (const auto& s : rep["stages"]) {
    const bool checked = s.value("checked", true);
    const bool ok = s["within_budget"].is_boolean() && s["within_budget"].get<bool>();
    const std::string verdict = !checked ? "(" + s.value("note", std::string("not checked")) + ")"
                                : ok     ? "ok"
                                         : "OVER";
    std::printf("%-16s %10s %10s %10s %10s %8s %8s %9s  %s\n", s.value("stage", "?").c_str(),
                fmt_us(s, "p50_us").c_str(), fmt_us(s, "p99_us").c_str(),
                fmt_us(s, "max_us").c_str(), fmt_us(s, "budget_us").c_str(),
                fmt_mi(s, "x86_instructions").c_str(), fmt_mi(s, "aarch64_instructions").c_str(),
                fmt_us(s, "a72_modelled_us").c_str(), verdict.c_str());
  }
  for (const auto& t : rep["tasks"]) {
    std::printf("%-16s %10s %10s %10s %10s  %s  U(p99) %.3f  misses %.0f\n",
                ("task " + t.value("task", std::string("?"))).c_str(),
                fmt_us(t["exec"], "p50_us").c_str(), fmt_us(t["exec"], "p99_us").c_str(),
                fmt_us(t["exec"], "max_us").c_str(), fmt_us(t, "budget_us").c_str(),
                t.value("within_budget", false) ? "ok" : "OVER",
                t["utilisation_p99"].is_number() ? t["utilisation_p99"].get<double>() : NAN,
                t.value("deadline_misses", 0.0));
  }
  const auto& e = rep["end_to_end"];
  std::printf("%-16s %10s %10s %10s %10s  %s (limit at p99)\n", "end-to-end",
              fmt_us(e, "p50_us").c_str(), fmt_us(e, "p99_us").c_str(), fmt_us(e, "max_us").c_str(),
              fmt_us(e, "limit_p99_us").c_str(), e.value("within_limit", false) ? "ok" : "OVER");
  std::printf("utilisation (p99) %.3f, Liu-Layland bound %.3f: %s\n",
              rep.value("utilisation_p99_sum", 0.0), rep.value("liu_layland_bound", 0.0),
              rep.value("schedulable", false) ? "schedulable" : "NOT schedulable");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parallax::cli::Cli cli("parallax-latency",
                         "The firmware's timing in real time against its budgets.");
  declare_options(cli, o);
  if (argc < 2) {
    std::fputs(cli.app().help().c_str(), stderr);
    return 2;
  }
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  o.mode = cli.app().got_subcommand("run") ? "run" : "report";
  const fs::path root = build_root();
  if (o.hil.empty()) o.hil = (root / "tools/hil/parallax-hil").string();
  if (o.sim.empty()) o.sim = (root / "sim_hal/parallax-sim").string();
  if (o.firmware.empty()) o.firmware = (root / "firmware/main/parallax-fw").string();
  std::error_code ec;
  fs::create_directories(o.out, ec);

  std::vector<json> reports;
  std::vector<std::string> names;
  double load_start = NAN;
  double load_end = NAN;
  if (o.mode == "run") {
    load_start = loadavg_1min();
    o.world_cpus = keep_world_off_perception_cpu(o);
    if (!run_missions(o, reports, names)) return 1;
    load_end = loadavg_1min();
  } else {
    for (const auto& p : o.reports) {
      json r = read_json_file(p);
      if (r.is_null()) {
        std::fprintf(stderr, "parallax-latency: cannot read '%s' as JSON\n", p.c_str());
        return 1;
      }
      reports.push_back(r);
      names.push_back(p);
    }
  }
  parallax::latency::Evaluation ev = parallax::latency::evaluate(reports, names);
  if (!ev.error.empty()) {
    std::fprintf(stderr, "parallax-latency: %s\n", ev.error.c_str());
    return 1;
  }
  if (std::isfinite(load_start)) {
    ev.report["machine"] = {{"loadavg_1min_start", load_start},
                            {"loadavg_1min_end", load_end},
                            {"cpus", static_cast<int>(std::thread::hardware_concurrency())},
                            {"simulator_cpus", o.world_cpus}};
  }
  const fs::path json_path = fs::path(o.out) / "latency.json";
  std::ofstream(json_path) << ev.report.dump(2) << "\n";
  const std::string png = (fs::path(o.out) / "latency.png").string();
  if (const std::string err = parallax::latency::write_latency_plot(ev.report, png); !err.empty())
    std::fprintf(stderr, "parallax-latency: %s\n", err.c_str());
  const fs::path md_path = fs::path(o.out) / "latency.md";
  std::ofstream(md_path) << parallax::latency::markdown_table(ev.report);
  print_table(ev.report);
  if (std::isfinite(load_start)) {
    std::printf(
        "load average %.2f at the start, %.2f at the end (%u CPUs): the end-to-end p99 "
        "target of %.0f ms needs a quiet machine\n",
        load_start, load_end, std::thread::hardware_concurrency(),
        parallax::latency::kEndToEndP99TargetQuietUs / 1000.0);
  }
  std::printf("parallax-latency: %s; %s, %s, %s\n",
              ev.within_budget ? "within budget" : "OVER BUDGET", json_path.c_str(),
              md_path.c_str(), png.c_str());
  return ev.within_budget ? 0 : 3;
}
