// parallax-cannode: stand-alone CAN nodes for the bus demonstration and the transport
// tests, on any bus the HAL can open (udp:NAME or socketcan:IFACE).
//
//   parallax-cannode controller --can udp:demo --duration-s 3 --log demo.log
//       sends WHEEL_CMD at 100 Hz (a slow sine), checks the feedback it gets back (E2E,
//       DBC ranges), logs every frame it sends and receives in candump format, prints the
//       decoded traffic, and exits non-zero when the feedback was missing or rejected.
//   parallax-cannode wheels --can udp:demo --duration-s 4
//       two minimal motor-controller emulations (first-order wheel speed, encoder ticks)
//       answering with WHEEL_FB_L/R at 100 Hz and heartbeats at 10 Hz, braking when no
//       valid command came for 200 ms. (The physical motor controllers are sim_hal's.)
//   parallax-cannode reset --can udp:demo --freshness-file op.fv
//       the operator node: one authenticated OP_RESET (firmware/exec/SAFETY.md, operator
//       reset; firmware/can/SECOC.md, "OP_RESET freshness"). It listens for the firmware's
//       next authentic SECOC_SYNC (one per 1.27 s; --sync-timeout-s) to learn the
//       firmware's trip, and numbers the reset in that trip. The last value used lives in
//       --freshness-file (mode 0600), advanced and written back before the frame goes out,
//       so that a second invocation in the same trip is never taken for a replay of the
//       first.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/candump_writer.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "firmware/config/robot_params.hpp"
#include "hal/key_file.hpp"
#include "hal/linux/open_can_bus.hpp"
#include "hal/linux/posix_clock.hpp"
#include "tools/can/describe.hpp"
#include "tools/cli/cli.hpp"

namespace {

using parallax::can::CanInbox;
using parallax::can::RxVerdict;
namespace can = parallax::can;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*sig*/) {
  g_stop = 1;
}

struct Options {
  std::string role;
  std::string bus = "udp:demo";
  double duration_s = 3.0;
  std::string log_path;
  bool quiet = false;
  double print_period_s = 0.5;
  std::string can_key;  // WHEEL_CMD key (firmware/can/SECOC.md); default $PARALLAX_CAN_KEY
  std::string freshness_file = "parallax-operator.freshness";  // reset: the OP_RESET counter
  double sync_timeout_s = 3.0;  // reset: how long to wait for the firmware's sync
  can::SecOcKey key{};
};

hal::TimeNs wall_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}

void declare_options(CLI::App& app, Options& o) {
  namespace cli = parallax::cli;
  cli::choice(app, "role", o.role, {"controller", "wheels", "reset"},
              "controller: WHEEL_CMD at 100 Hz, checks the feedback; wheels: two motor-controller "
              "emulations answering it; reset: one authenticated OP_RESET (operator node)")
      ->required();
  cli::value(app, "--freshness-file", o.freshness_file,
             "reset: the OP_RESET freshness counter, kept across runs (created mode 0600)",
             {.metavar = "FILE"});
  cli::value(app, "--sync-timeout-s", o.sync_timeout_s,
             "reset: wait this long for the firmware's SECOC_SYNC (its trip) before giving up",
             {.unit = "s", .above = 0.0});
  cli::value(app, "--can", o.bus, "bus: udp:NAME or socketcan:IFACE", {.metavar = "SPEC"});
  cli::value(app, "--duration-s", o.duration_s, "run time", {.unit = "s", .above = 0.0});
  cli::value(app, "--log", o.log_path, "candump log of every frame sent and received",
             {.metavar = "FILE.log"});
  cli::value(app, "--can-key", o.can_key, "WHEEL_CMD key",
             {.metavar = "FILE", .default_text = "$PARALLAX_CAN_KEY"});
  cli::flag(app, "--quiet", o.quiet, "no decoded traffic");
}

const char* iface_of(const std::string& spec) {
  const auto c = spec.find(':');
  return c == std::string::npos ? spec.c_str() : spec.c_str() + c + 1;
}

int run_controller(const Options& o, hal::CanBus& bus, can::CandumpWriter& log) {
  hal::linux_backend::PosixClock clock;
  can::SecOcSender cmd_secoc;
  if (!cmd_secoc.set_key(o.key)) {
    std::fprintf(stderr, "parallax-cannode: the CAN key was refused by the cipher\n");
    return 1;
  }
  cmd_secoc.start_trip(1);  // SECOC_SYNC first, then every 128th value (SECOC.md)
  CanInbox<4> inbox({can::ids::kWheelFbLeft, can::ids::kWheelFbRight, can::ids::kHeartbeatLeft,
                     can::ids::kHeartbeatRight});
  const hal::TimeNs start = clock.now_ns();
  const hal::TimeNs period = 10 * hal::kNsPerMs;
  const auto print_period = static_cast<hal::TimeNs>(o.print_period_s * 1e9);
  hal::TimeNs next_print[4] = {0, 0, 0, 0};
  std::int32_t first_ticks[2] = {0, 0};
  std::int32_t last_ticks[2] = {0, 0};
  bool seen_fb[2] = {false, false};
  std::uint64_t sent = 0;
  for (hal::TimeNs deadline = start; g_stop == 0; deadline += period) {
    const hal::TimeNs now = clock.now_ns();
    const double t = static_cast<double>(now - start) * 1e-9;
    if (t >= o.duration_s) break;
    can::WheelCommand cmd;
    cmd.enable = true;
    cmd.left_omega_rad_s = 4.0 + 2.0 * std::sin(2.0 * M_PI * 0.5 * t);
    cmd.right_omega_rad_s = 4.0 - 2.0 * std::sin(2.0 * M_PI * 0.5 * t);
    if (cmd_secoc.sync_due()) {
      hal::CanFrame sync;
      cmd_secoc.make_sync(sync);
      if (bus.send(sync) == hal::CanStatus::kOk) log.write(wall_ns(), sync);
    }
    hal::CanFrame f = can::encode(cmd);
    cmd_secoc.protect(f);
    if (bus.send(f) == hal::CanStatus::kOk) {
      ++sent;
      log.write(wall_ns(), f);
    }
    hal::CanFrame rx;
    for (int k = 0; k < 32 && bus.receive(rx, 0) == hal::CanStatus::kOk; ++k) {
      log.write(wall_ns(), rx);
      const auto r = inbox.accept(rx, now);
      if (r.verdict != RxVerdict::kAccepted) {
        if (!o.quiet) {
          std::printf("  REJECTED %-14s %s\n", parallax::tools::describe_frame(rx).c_str(),
                      r.verdict == RxVerdict::kE2eRejected ? can::to_string(r.e2e) : "");
        }
        continue;
      }
      if (r.stream < 2) {
        can::WheelFeedback fb;
        const auto w = r.stream == 0 ? can::Wheel::kLeft : can::Wheel::kRight;
        if (can::decode(rx, w, fb) != can::DecodeStatus::kOk) {
          inbox.note_decode_error();
          continue;
        }
        if (!seen_fb[r.stream]) first_ticks[r.stream] = fb.encoder_ticks;
        seen_fb[r.stream] = true;
        last_ticks[r.stream] = fb.encoder_ticks;
      }
      if (!o.quiet && now >= next_print[r.stream]) {
        next_print[r.stream] = now + print_period;
        std::printf("  rx %6.2fs  %s\n", t, parallax::tools::describe_frame(rx).c_str());
      }
    }
    if (!o.quiet && (sent % 50) == 1) {
      std::printf("  tx %6.2fs  %s\n", t, parallax::tools::describe_frame(f).c_str());
    }
    clock.sleep_until_ns(deadline + period);
  }
  log.flush();
  const auto& c = inbox.counters();
  const auto& bc = bus.counters();
  std::printf(
      "controller on %s: sent %llu WHEEL_CMD; accepted %u frames (FB_L %u, FB_R %u, HB_L %u, "
      "HB_R %u); rejected: e2e %u, length %u, unknown id %u; left wheel moved %d ticks, right "
      "%d ticks; bus: tx %llu rx %llu\n",
      bus.name(), static_cast<unsigned long long>(sent), c.accepted,
      inbox.stream(0).e2e.counters().ok, inbox.stream(1).e2e.counters().ok,
      inbox.stream(2).e2e.counters().ok, inbox.stream(3).e2e.counters().ok, c.e2e_rejected,
      c.wrong_length, c.unknown_id, last_ticks[0] - first_ticks[0], last_ticks[1] - first_ticks[1],
      static_cast<unsigned long long>(bc.tx_frames), static_cast<unsigned long long>(bc.rx_frames));
  if (!log.is_open() && !o.log_path.empty()) return 1;
  const bool ok = seen_fb[0] && seen_fb[1] && c.e2e_rejected == 0 &&
                  last_ticks[0] - first_ticks[0] > 0 && last_ticks[1] - first_ticks[1] > 0;
  if (!ok) std::printf("controller: FAILED (feedback missing, rejected or wheels not turning)\n");
  return ok ? 0 : 1;
}

// The operator node's OP_RESET freshness: the last value used, as decimal text in a file
// only the owner may read or write (0 when there is none yet).
bool last_reset_freshness(const std::string& path, std::uint64_t& last) {
  last = 0;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) {
    if (errno == ENOENT) return true;
    std::fprintf(stderr, "parallax-cannode: %s: %s\n", path.c_str(), std::strerror(errno));
    return false;
  }
  unsigned long long v = 0;
  const bool ok = std::fscanf(f, "%llu", &v) == 1;
  std::fclose(f);
  if (!ok) {
    std::fprintf(stderr, "parallax-cannode: %s: not a freshness counter\n", path.c_str());
    return false;
  }
  last = v;
  return true;
}

// The value about to be used, written back (temporary file, rename) before it is, so a
// crash can skip a value but never reuse one.
bool store_reset_freshness(const std::string& path, std::uint64_t value) {
  const std::string tmp = path + ".tmp";
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW, 0600);
  if (fd < 0) {
    std::fprintf(stderr, "parallax-cannode: %s: %s\n", tmp.c_str(), std::strerror(errno));
    return false;
  }
  const std::string text = std::to_string(value) + "\n";
  const bool written =
      write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && fsync(fd) == 0;
  close(fd);
  if (!written || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::fprintf(stderr, "parallax-cannode: cannot write %s: %s\n", path.c_str(),
                 std::strerror(errno));
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

int run_reset(const Options& o, hal::CanBus& bus, can::CandumpWriter& log) {
  std::uint64_t last = 0;
  if (!last_reset_freshness(o.freshness_file, last)) return 1;
  can::SecOcTripFollower secoc;
  if (!secoc.set_key(o.key)) {
    std::fprintf(stderr, "parallax-cannode: the CAN key was refused by the cipher\n");
    return 1;
  }
  // The firmware's trip, from its next authentic sync: a reset of any other trip is refused.
  hal::linux_backend::PosixClock clock;
  const hal::TimeNs give_up = clock.now_ns() + static_cast<hal::TimeNs>(o.sync_timeout_s * 1e9);
  hal::CanFrame rx;
  while (secoc.trip() == 0 && g_stop == 0 && clock.now_ns() < give_up) {
    if (bus.receive(rx, 10 * hal::kNsPerMs) == hal::CanStatus::kOk) {
      log.write(wall_ns(), rx);
      (void)secoc.hear(rx, clock.now_ns());
    }
  }
  if (secoc.trip() == 0) {
    std::fprintf(stderr,
                 "parallax-cannode: no authentic SECOC_SYNC from the firmware on %s within %.1f s "
                 "(its trip is unknown): OP_RESET not sent\n",
                 bus.name(), o.sync_timeout_s);
    return 1;
  }
  secoc.resume_after(last);
  const std::uint64_t fv = secoc.next_freshness();
  if (!store_reset_freshness(o.freshness_file, fv)) return 1;
  constexpr std::uint8_t kOperatorNode = 0x0F;
  hal::CanFrame f = can::encode(can::OperatorReset{true, kOperatorNode});
  if (!secoc.protect(f)) {
    std::fprintf(stderr, "parallax-cannode: OP_RESET could not be authenticated\n");
    return 1;
  }
  if (bus.send(f) != hal::CanStatus::kOk) {
    std::fprintf(stderr, "parallax-cannode: OP_RESET not sent on %s\n", bus.name());
    return 1;
  }
  log.write(wall_ns(), f);
  log.flush();
  std::printf("reset on %s: OP_RESET sent, firmware trip %u, freshness %llu\n", bus.name(),
              secoc.trip(), static_cast<unsigned long long>(fv));
  return 0;
}

int run_wheels(const Options& o, hal::CanBus& bus, can::CandumpWriter& log) {
  hal::linux_backend::PosixClock clock;
  CanInbox<3> inbox({can::ids::kWheelCmd, can::ids::kEStop, can::ids::kSecOcSync});
  can::SecOcReceiverConfig auth_config;
  auth_config.require_sync = true;  // as the motor controllers (SECOC.md)
  can::SecOcReceiver auth(can::ids::kWheelCmd, auth_config);
  if (!auth.set_key(o.key)) {
    std::fprintf(stderr, "parallax-cannode: the CAN key was refused by the cipher\n");
    return 1;
  }
  can::E2eSender fb_e2e[2] = {can::E2eSender(can::e2e_data_id(can::ids::kWheelFbLeft)),
                              can::E2eSender(can::e2e_data_id(can::ids::kWheelFbRight))};
  can::E2eSender hb_e2e[2] = {can::E2eSender(can::e2e_data_id(can::ids::kHeartbeatLeft)),
                              can::E2eSender(can::e2e_data_id(can::ids::kHeartbeatRight))};
  constexpr double kTau_s = 0.05;
  // The robot's encoders and its motor controllers' command timeout (robot_params.hpp).
  constexpr double kTicksPerRad =
      parallax::config::kDefaultRobot.chassis.encoder_ticks_per_rev / (2.0 * M_PI);
  const auto kCmdTimeout = static_cast<hal::TimeNs>(
      std::llround(parallax::config::kDefaultRobot.timing.motor_command_timeout_s * 1e9));
  const hal::TimeNs start = clock.now_ns();
  const hal::TimeNs period = 10 * hal::kNsPerMs;
  double omega[2] = {0, 0};
  double setpoint[2] = {0, 0};
  double angle_rad[2] = {0, 0};
  bool e2e_fault = false;
  std::uint16_t timeouts = 0;
  bool was_timed_out = true;
  int tick = 0;
  for (hal::TimeNs deadline = start; g_stop == 0; deadline += period, ++tick) {
    const hal::TimeNs now = clock.now_ns();
    if (static_cast<double>(now - start) * 1e-9 >= o.duration_s) break;
    hal::CanFrame rx;
    for (int k = 0; k < 32 && bus.receive(rx, 0) == hal::CanStatus::kOk; ++k) {
      log.write(wall_ns(), rx);
      const auto r = inbox.accept(rx, now);
      e2e_fault = r.verdict == RxVerdict::kE2eRejected;
      if (r.verdict == RxVerdict::kAccepted && r.stream == 2) {
        if (auth.verify_sync(rx, now) != can::SecOcStatus::kOk) e2e_fault = true;
        continue;
      }
      if (r.verdict != RxVerdict::kAccepted || r.stream != 0) continue;
      const can::SecOcStatus a = auth.verify(rx, now);
      if (a == can::SecOcStatus::kNotSynced) continue;  // waiting for the controller's sync
      if (a != can::SecOcStatus::kOk) {                 // forged, replayed, locked out
        e2e_fault = true;
        continue;
      }
      can::WheelCommand cmd;
      if (can::decode(rx, cmd) != can::DecodeStatus::kOk) {
        inbox.note_decode_error();
        continue;
      }
      setpoint[0] = cmd.enable ? cmd.left_omega_rad_s : 0.0;
      setpoint[1] = cmd.enable ? cmd.right_omega_rad_s : 0.0;
    }
    const bool timed_out = !inbox.fresh(0, now, kCmdTimeout);
    if (timed_out && !was_timed_out) ++timeouts;
    was_timed_out = timed_out;
    for (int w = 0; w < 2; ++w) {
      const double target = timed_out ? 0.0 : setpoint[w];
      omega[w] += (target - omega[w]) * (0.01 / kTau_s);
      angle_rad[w] += omega[w] * 0.01;
      can::WheelFeedback fb;
      fb.omega_rad_s = omega[w];
      fb.encoder_ticks = static_cast<std::int32_t>(std::lround(angle_rad[w] * kTicksPerRad));
      fb.faults.command_timeout = timed_out;
      fb.faults.e2e_error = e2e_fault;
      const auto wheel = w == 0 ? can::Wheel::kLeft : can::Wheel::kRight;
      hal::CanFrame f = can::encode(fb, wheel);
      fb_e2e[w].protect(f);
      if (bus.send(f) == hal::CanStatus::kOk) log.write(wall_ns(), f);
      if (tick % 10 == 0) {
        can::McHeartbeat hb;
        hb.state = timed_out ? can::McState::kBraking : can::McState::kOperational;
        hb.e2e_errors =
            static_cast<std::uint16_t>(inbox.counters().e2e_rejected + auth.counters().rejected());
        hb.command_timeouts = timeouts;
        hb.uptime_s = static_cast<std::uint16_t>((now - start) / hal::kNsPerS);
        hal::CanFrame h = can::encode(hb, wheel);
        hb_e2e[w].protect(h);
        if (bus.send(h) == hal::CanStatus::kOk) log.write(wall_ns(), h);
      }
    }
    clock.sleep_until_ns(deadline + period);
  }
  log.flush();
  const auto& c = inbox.counters();
  std::printf(
      "wheels on %s: accepted %u commands; rejected: e2e %u, forged %u, replayed %u, length %u, "
      "unknown id %u\n",
      bus.name(), auth.counters().accepted, c.e2e_rejected, auth.counters().bad_mac,
      auth.counters().replayed, c.wrong_length, c.unknown_id);
  (void)o;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const char* env = std::getenv("PARALLAX_CAN_KEY"); env != nullptr) o.can_key = env;
  parallax::cli::Cli cli(
      "parallax-cannode",
      "Stand-alone CAN nodes for the bus demonstration and the transport tests.");
  declare_options(cli.app(), o);
  if (argc < 2) {
    std::fputs(cli.app().help().c_str(), stderr);
    return 2;
  }
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  std::string key_error;
  if (hal::load_key_file(o.can_key, o.key, key_error) != hal::KeyFileStatus::kOk) {
    std::fprintf(stderr, "parallax-cannode: %s (see --can-key)\n", key_error.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto opened = hal::linux_backend::open_can_bus(o.bus);
  if (!opened.bus) {
    std::fprintf(stderr, "parallax-cannode: %s\n", opened.error.c_str());
    return 1;
  }
  std::FILE* lf = nullptr;
  if (!o.log_path.empty()) {
    lf = std::fopen(o.log_path.c_str(), "w");
    if (lf == nullptr) {
      std::fprintf(stderr, "parallax-cannode: cannot write log '%s': %s\n", o.log_path.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  int rc = 0;
  {
    can::CandumpWriter log(lf, iface_of(o.bus));
    if (o.role == "controller") {
      rc = run_controller(o, *opened.bus, log);
    } else if (o.role == "reset") {
      rc = run_reset(o, *opened.bus, log);
    } else {
      rc = run_wheels(o, *opened.bus, log);
    }
  }
  if (lf != nullptr) std::fclose(lf);
  return rc;
}
