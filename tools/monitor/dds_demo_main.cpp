// parallax-dds-demo: a stand-in robot on DDS until the firmware's telemetry sink publishes
// through DdsTelemetry itself. It drives a point robot towards the current goal at 10 Hz
// and publishes rt/odom, rt/cmd_vel, rt/parallax/decision, rt/parallax/detections and
// rt/diagnostics exactly as the firmware will, through DdsTelemetry; goals and estops from
// rt/goal_pose and rt/parallax/estop (e.g. parallax-monitor --goal 4 5) are validated and
// acted on. Synthetic numbers: no perception or policy runs here.
//
//   parallax-dds-demo [--domain N] [--config FILE] [--seconds S]
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "firmware/telemetry/dds/dds_telemetry.hpp"
#include "tools/cli/cli.hpp"

namespace {

namespace td = parallax::telemetry::dds;
std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop = true;
}

hal::TimeNs realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}

// The decision, detections and (every tenth step) diagnostics of step `k`, synthetic.
void publish_samples(td::DdsTelemetry& tel, std::uint64_t k, hal::TimeNs now, double v, double w,
                     double d, double err, bool stopped) {
  const std::string state_run = "RUN", state_stop = "SAFE_STOP";
  td::DecisionSample dec;
  dec.stamp_ns = now;
  dec.decision_index = k;
  dec.state = {1.0F,
               0.8F,
               0.45F,
               0.9F,
               1.0F,
               static_cast<float>(std::min(d, 10.0) / 10.0),
               static_cast<float>(err / std::numbers::pi)};
  const int action = std::clamp(static_cast<int>(std::lround(2.0 - err / 0.75)), 0, 4);
  for (int i = 0; i < 5; ++i)
    dec.q_values[i] = static_cast<float>(10.0 - std::abs(i - action));
  dec.action = static_cast<std::uint8_t>(action);
  dec.v_m_s = v;
  dec.w_rad_s = w;
  tel.publish_decision(dec);
  td::DetectionsSample det;
  det.stamp_ns = now;
  det.count = 2;
  det.items[0] = td::DetectionSample{140.0F, 60.0F, 180.0F, 200.0F, 0.91F, 0, true, 2.3, 0.2, 0.0};
  det.items[1] = td::DetectionSample{250.0F, 90.0F, 300.0F, 160.0F, 0.55F, 1, false, 0, 0, 0};
  tel.publish_detections(det);
  if (k % 10 == 0) {
    td::DiagnosticsSample diag;
    diag.stamp_ns = now;
    diag.supervisor_state = stopped ? state_stop.c_str() : state_run.c_str();
    diag.last_cause = stopped ? "estop" : "start";
    diag.supervisor_level = stopped ? td::DiagLevel::kError : td::DiagLevel::kOk;
    diag.frames = k;
    diag.can_rx_frames = 20 * k;
    diag.can_tx_frames = 10 * k;
    diag.stages[0] = td::StageLatency{"detector", 2100.0, 2600.0, 3100.0};
    diag.stages[1] = td::StageLatency{"depth", 800.0, 950.0, 1200.0};
    diag.stage_count = 2;
    tel.publish_diagnostics(diag);
  }
}

}  // namespace

int main(int argc, char** argv) {
  td::DdsTelemetryConfig cfg;
  if (const char* d = std::getenv("ROS_DOMAIN_ID")) cfg.dds.domain_id = std::atoi(d);
  std::string config = PARALLAX_DDS_LOOPBACK_XML;
  if (const char* u = std::getenv("CYCLONEDDS_URI")) config = u;
  double seconds = 0.0;  // 0: until Ctrl-C
  namespace cli = parallax::cli;
  cli::Cli c("parallax-dds-demo",
             "A stand-in robot on DDS: drives a point robot towards the current goal at 10 Hz "
             "and publishes the firmware's topics through DdsTelemetry (synthetic numbers).");
  cli::value(c.app(), "--domain", cfg.dds.domain_id, "DDS domain",
             {.default_text = "$ROS_DOMAIN_ID, else 0"});
  cli::value(
      c.app(), "--config", config, "Cyclone DDS configuration",
      {.metavar = "FILE", .default_text = "$CYCLONEDDS_URI, else the repository's loopback file"});
  cli::value(c.app(), "--seconds", seconds, "run time",
             {.unit = "s", .min = 0.0, .default_text = "until Ctrl-C"});
  if (const auto exit = c.parse(argc, argv)) return *exit;
  cfg.dds.cyclonedds_config = config.c_str();
  cfg.goal.arena = td::ArenaBounds{0.0, 6.0, 0.0, 6.0};  // the paper's 6 m x 6 m arena
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  td::DdsTelemetry tel(cfg);
  if (!tel.ok()) {
    std::fprintf(stderr, "parallax-dds-demo: DDS setup failed (config %s)\n", config.c_str());
    return 1;
  }
  double x = 0.5, y = 0.5, yaw = 0.7, gx = 5.5, gy = 5.5;
  bool stopped = false;
  const hal::TimeNs start = realtime_ns();
  for (std::uint64_t k = 0; !g_stop; ++k) {
    const hal::TimeNs now = realtime_ns();
    if (seconds > 0.0 && static_cast<double>(now - start) * 1e-9 > seconds) break;
    td::GoalCommand g;
    if (tel.poll_goal(now, g)) {
      gx = g.x_m;
      gy = g.y_m;
      std::printf("goal accepted: (%.2f, %.2f)\n", gx, gy);
      std::fflush(stdout);
    }
    td::EstopCommand e;
    if (tel.poll_estop(e)) {
      if (e.engage) stopped = true;
      if (e.release && !e.engage) stopped = false;
      std::printf("estop: %s\n", stopped ? "engaged" : "released");
      std::fflush(stdout);
    }
    // A point robot heading for the goal (a proportional turn, speed limits of the robot).
    const double d = std::hypot(gx - x, gy - y);
    double err = std::atan2(gy - y, gx - x) - yaw;
    err = std::atan2(std::sin(err), std::cos(err));
    const double w = stopped || d < 0.1 ? 0.0 : std::clamp(2.0 * err, -1.5, 1.5);
    const double v = stopped || d < 0.1 ? 0.0 : 0.5 * std::max(0.2, std::cos(err));
    x += v * std::cos(yaw) * 0.1;
    y += v * std::sin(yaw) * 0.1;
    yaw = std::atan2(std::sin(yaw + w * 0.1), std::cos(yaw + w * 0.1));

    tel.publish_cmd_vel(now, v, w);
    tel.publish_odom(td::OdomSample{now, x, y, yaw, v, w, 1e-4, 1e-4, 1e-3, 0.0, 0.0});
    publish_samples(tel, k, now, v, w, d, err, stopped);
    timespec ts{0, 100'000'000};
    nanosleep(&ts, nullptr);
  }
  return 0;
}
