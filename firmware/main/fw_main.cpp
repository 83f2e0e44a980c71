// parallax-fw: the Parallax controller. The composition root: it parses the parameters
// (fw_options.hpp, one table), opens the board (hal/board.hpp — the only hardware interface
// it sees), hands both to the wiring and the run (fw_mission.hpp) and writes the report.
//
//   parallax-fw --can udp:X --clock lockstep:X --camera shm:X
//               --start 0.5 0.5 0.7854 --goal 5.5 5.5 --report fw.json --telemetry fw.jsonl
//               [--config mission.json] [--profile paper] [--dds]
//               [--dds-security KEYSTORE/enclaves/firmware]
//
// Telemetry leaves through the lock-free queue to the drain thread, which writes JSON lines
// and/or DDS (--dds); the drain thread also polls DDS goals and e-stops and hands the
// accepted ones to the control task through a DoubleBuffer. The tasks never call DDS.
// With --dds-security the participant is authenticated, access-controlled and encrypted
// (firmware/telemetry/dds/README.md, "Security"), and a security set-up that does not start
// refuses the mission: DDS without it would take commands from anyone.
//
// A lockstep clock runs the tasks on one thread (Executive::run_cyclic: deterministic); the
// realtime clock runs one thread per task (run_threaded), with SCHED_FIFO/affinity/mlockall
// when --realtime is given.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "firmware/can/key_holder.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/main/fw_config.hpp"
#include "firmware/main/fw_mission.hpp"
#include "firmware/main/fw_options.hpp"
#include "firmware/main/fw_self_test.hpp"
#include "firmware/main/fw_version.hpp"
#if PARALLAX_FW_DDS
#include "firmware/telemetry/dds/dds_sink.hpp"
#endif
#include "hal/board.hpp"

namespace parallax::telemetry::dds {
struct DdsSecurityFiles;  // dds_security.hpp, where the build has DDS
}  // namespace parallax::telemetry::dds

namespace {

namespace fw = parallax::fw;

fw::Exec* g_exec = nullptr;  // for the signal handler only

extern "C" void on_signal(int /*sig*/) {
  if (g_exec != nullptr) g_exec->request_stop();  // one atomic store: async-signal-safe
}

namespace dds = parallax::telemetry::dds;

#if PARALLAX_FW_DDS

// The DDS sink for --dds: ROS stamps on the shared simulation time under lockstep, on
// system time (what ROS nodes stamp with) in real time.
std::unique_ptr<dds::DdsSink> make_dds_sink(const fw::Options& o, hal::Clock& clock, bool lockstep,
                                            const dds::DdsSecurityFiles* security, fw::Mission& m) {
  dds::DdsSinkConfig c;
  c.telemetry.dds.domain_id = static_cast<std::uint32_t>(o.dds_domain);
  c.telemetry.dds.cyclonedds_config = o.dds_config.c_str();
  c.telemetry.dds.security = security;
  c.telemetry.goal.arena.x_min_m = o.dds_arena_m[0];
  c.telemetry.goal.arena.y_min_m = o.dds_arena_m[1];
  c.telemetry.goal.arena.x_max_m = o.dds_arena_m[2];
  c.telemetry.goal.arena.y_max_m = o.dds_arena_m[3];
  c.telemetry.goal.arena.wall_margin_m = m.robot.chassis.footprint_radius_m;
  if (!lockstep) {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    c.stamp_offset_ns =
        static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec - clock.now_ns();
  }
  c.image_width_px = m.robot.camera.width_px;
  c.image_height_px = m.robot.camera.height_px;
  c.hfov_rad = m.robot.camera.hfov_rad;
  return std::make_unique<dds::DdsSink>(c, clock, m.operator_commands);
}

void dds_facts(const fw::Options& o, const dds::DdsSink& s, fw::DdsFacts& f) {
  f.enabled = true;
  f.ok = s.ok();
  f.security = o.dds_security;
  f.config = o.dds_config;
  f.domain = static_cast<unsigned>(o.dds_domain);
  const dds::CommandStats& c = s.dds().command_stats();
  f.records = s.counters().records;
  f.write_failures = c.write_failures;
  f.goals_accepted = c.goals_accepted;
  f.estops_accepted = c.estops_accepted;
  f.goals_forwarded = s.counters().goals_forwarded;
  f.estops_forwarded = s.counters().estops_forwarded;
  f.rejected_total = c.rejected.total();
  for (std::size_t r = 1; r < dds::kInputRejectCount; ++r) {
    const auto reason = static_cast<dds::InputReject>(r);
    f.rejected.emplace_back(dds::to_string(reason), c.rejected.get(reason));
  }
}

// --dds-security's files and plugins, checked before anything touches the hardware.
fw::Refusal check_dds_security(const fw::Options& o, dds::DdsSecurityFiles& files) {
  if (o.dds_security.empty()) return {};
  std::string why;
  if (!dds::check_enclave(o.dds_security, o.dds_security_plugins, files, why))
    return {fw::kExitSecurity, "DDS Security: " + why, "--dds-security"};
  return {};
}
#endif

// --dds's sink as the mission's second telemetry sink. Telemetry is not worth refusing the
// mission for: when DDS cannot start, say so, run, and report dds.ok. Secured DDS is: a
// participant Cyclone refuses to make (a certificate out of date or from another CA than
// the enclave's, a signature that does not verify, permissions for another subject) ends
// the start-up, since the operator asked for commands from authorised participants only.
fw::Refusal add_dds_sink(const fw::Options& o, hal::Board& board,
                         const dds::DdsSecurityFiles* files, fw::Mission& m) {
#if PARALLAX_FW_DDS
  if (!o.dds) return {};
  auto sink =
      make_dds_sink(o, board.clock(), board.clock_kind() == hal::ClockKind::kLockstep, files, m);
  if (!sink->ok() && files != nullptr) {
    return {fw::kExitSecurity,
            "DDS Security: Cyclone DDS refused the participant of enclave " + o.dds_security +
                " (its log above says why: certificate dates, CA, signatures, subject)",
            "--dds-security"};
  }
  if (!sink->ok()) {
    std::fprintf(stderr, "parallax-fw: --dds: DDS could not start (config %s, domain %d)\n",
                 o.dds_config.c_str(), o.dds_domain);
  }
  m.extra_sink = std::move(sink);
#else
  (void)o, (void)board, (void)files, (void)m;
#endif
  return {};
}

void add_dds_facts(const fw::Options& o, const fw::Mission& m, fw::RunFacts& facts) {
#if PARALLAX_FW_DDS
  if (m.extra_sink) dds_facts(o, static_cast<const dds::DdsSink&>(*m.extra_sink), facts.dds);
#else
  (void)o, (void)m, (void)facts;
#endif
}

// The command line: -1 to go on, else the exit status (help printed, or a usage error).
int parse(int argc, char** argv, fw::Options& o) {
  std::string err;
  switch (fw::parse_options(argc, argv, o, err)) {
    case fw::ParseResult::kHelp:
      std::fputs(fw::usage_text().c_str(), stdout);
      return fw::kExitOk;
    case fw::ParseResult::kHelpMarkdown:
      std::fputs(fw::parameters_markdown().c_str(), stdout);
      return fw::kExitOk;
    case fw::ParseResult::kVersion:
      std::printf("parallax-fw %s\ncommit %s\n", fw::version_text(), fw::commit_text());
      return fw::kExitOk;
    case fw::ParseResult::kSelfTest:
      return fw::run_self_test(o);
    case fw::ParseResult::kError:
      std::fprintf(stderr, "parallax-fw: %s\n(parallax-fw --help lists the parameters)\n",
                   err.c_str());
      return fw::kExitUsage;
    case fw::ParseResult::kOk:
      break;
  }
#if !PARALLAX_FW_DDS
  if (o.dds) {
    std::fprintf(stderr, "parallax-fw: --dds: this build has no Cyclone DDS\n");
    return fw::kExitUsage;
  }
#endif
  return -1;
}

// Models and key, board, tasks, telemetry, run, report: the mission from its options.
int run_mission(const fw::Options& o, double wall_start_s) {
  // Declared before the mission, so it outlives it: the mission's destructor stops the
  // telemetry drain, whose DDS sink reads the board's clock.
  hal::OpenedBoard opened;
  auto m = std::make_unique<fw::Mission>(fw::safety_config(o));
  m->wall_start_s = wall_start_s;
  // Wiped on every return below, a refusal included (wire_tasks wipes it once keyed).
  parallax::can::KeyHolder key;
  if (const fw::Refusal r = fw::load_models(o, *m, key.key()); r.exit_code != fw::kExitOk)
    return fw::refuse(o, m.get(), r);
#if PARALLAX_FW_DDS
  dds::DdsSecurityFiles security_files;
  if (const fw::Refusal r = check_dds_security(o, security_files); r.exit_code != fw::kExitOk)
    return fw::refuse(o, nullptr, r);
  const dds::DdsSecurityFiles* security = o.dds_security.empty() ? nullptr : &security_files;
#else
  const dds::DdsSecurityFiles* security = nullptr;
#endif
  opened = hal::open_board(fw::board_config(o));
  if (!opened.board) return fw::refuse(o, m.get(), {fw::kExitBoard, opened.error});
  hal::Board& board = *opened.board;
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (const fw::Refusal r = fw::wire_tasks(o, board, cpus, *m, key.key());
      r.exit_code != fw::kExitOk)
    return fw::refuse(o, m.get(), r);
  if (!fw::open_telemetry(o, *m)) {
    return fw::refuse(o, m.get(), {fw::kExitUsage, "cannot write telemetry " + o.telemetry});
  }
  if (const fw::Refusal r = add_dds_sink(o, board, security, *m); r.exit_code != fw::kExitOk)
    return fw::refuse(o, nullptr, r);
  fw::start_telemetry(o, *m);

  g_exec = &m->executive;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  fw::RunFacts facts = fw::base_facts(o);
  const fw::RunEnd end = fw::run(o, board, cpus, *m, facts);
  add_dds_facts(o, *m, facts);
  fw::finish_facts(end, *m, facts);
  fw::write_grid_outputs(o, *m, facts);
  g_exec = nullptr;
  fw::write_outcome(o, facts, fw::run_parts(*m, board));
  if (!o.quiet) fw::print_summary(facts, *m);
  return facts.exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  const double wall_start_s = fw::wall_s();
  fw::Options o;
  if (const int rc = parse(argc, argv, o); rc >= 0) return rc;
  return run_mission(o, wall_start_s);
}
