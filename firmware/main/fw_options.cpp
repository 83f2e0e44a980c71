#include "firmware/main/fw_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#ifndef PARALLAX_MODELS_DIR
#define PARALLAX_MODELS_DIR "models"
#endif
#ifndef PARALLAX_DDS_LOOPBACK_XML
#define PARALLAX_DDS_LOOPBACK_XML "cyclonedds-loopback.xml"
#endif

namespace parallax::fw {

const char* usage_text() {
  return "usage: parallax-fw --start X Y YAW --goal X Y [options]\n"
         "  --can SPEC            udp:NAME (default udp:sim) | socketcan:IFACE\n"
         "  --can-key FILE        WHEEL_CMD key, 16 bytes, mode 0600 (default $PARALLAX_CAN_KEY)\n"
         "  --clock SPEC          realtime (default) | lockstep:NAME\n"
         "  --camera SPEC         shm:NAME (default shm:sim) | v4l2:/dev/videoN\n"
         "  --models DIR          model directory (default " PARALLAX_MODELS_DIR
         ")\n"
         "  --detector FILE       int8 detector (default DIR/detector_int8.pxq8)\n"
         "  --policy FILE         DQN policy (default DIR/policy_dqn.pxpl)\n"
         "  --calibration FILE    stereo calibration (default DIR/camera_sim.yaml)\n"
         "  --start X Y YAW       start pose, world frame, m m rad (required)\n"
         "  --goal X Y            goal, world frame, m m (required)\n"
         "  --goal-radius-m R     goal reached by odometry inside R (default 0.25)\n"
         "  --duration-s S        run time limit on the firmware clock (default 120)\n"
         "  --report FILE.json    run report written at exit\n"
         "  --telemetry FILE.jsonl  one JSON line per decision / transition / second\n"
         "  --realtime            threaded executive with SCHED_FIFO, mlockall, affinity\n"
         "  --clock-timeout-ms MS lockstep: simulator stalled this long = clock lost (2000)\n"
         "  --attach-timeout-s S  wait this long for the simulator's channels (default 5)\n"
         "  --clock-reattach-s S  lockstep: after the simulator died or hung, wait this long\n"
         "                        for a restarted one and go on, latched in SAFE_STOP\n"
         "                        (default 0: a lost clock ends the run)\n"
         "  --depth objects|fused sectors from boxes only, or boxes + dense band (fused)\n"
         "  --memory on|off       sector memory (default: as the policy file says)\n"
         "  --shield-margin-m M   action shield clearance margin (default 0.10)\n"
         "  --no-shield-unseen    the shield no longer counts floor that no recent view saw\n"
         "                        free as contact (default: it does)\n"
         "  --no-shield-turn-in-place  when blocked, no turns at v = 0 first (default: first)\n"
         "  --no-shield-keep-turn  when blocked, pick the turn afresh each decision (default:\n"
         "                        keep the sense the robot already turns in)\n"
         "  --shield-memory-body-m M  shield memory points also M behind each face (default\n"
         "                        0.2; 0 = off)\n"
         "  --shield-memory-keep-m M  shield memory points nearer than M outlive its horizon\n"
         "                        (default 0.6; 0 = off)\n"
         "  --no-shield-governor  command Eq. 7's speed for the shield's action (default: the\n"
         "                        shield's governed speed, as the policy was selected with)\n"
         "  --no-band-helper      run the dense stereo bands on the perception thread (default:\n"
         "                        on a helper thread, beside the detector, when >1 CPU)\n"
         "  --feedback-timeout-ms MS  wheel feedback older than this = lost (default 100;\n"
         "                        SAFETY.md: tolerates 20 % frame loss, stops in 110 ms)\n"
         "  --dds [FILE]          publish telemetry and take goals/e-stops over DDS (ROS 2\n"
         "                        topics); FILE a Cyclone DDS XML (default the loopback one,\n"
         "                        " PARALLAX_DDS_LOOPBACK_XML
         ")\n"
         "  --dds-domain N        DDS domain = ROS_DOMAIN_ID (default $ROS_DOMAIN_ID or 0)\n"
         "  --dds-arena X0 Y0 X1 Y1  goals outside this rectangle are rejected (0 0 6 6)\n"
         "  --quiet\n"
         "exit status: 0 mission ended normally (goal reached, time limit, or the simulator\n"
         "ended the run), 1 safety stop / fault / clock lost, 2 usage error,\n"
         "3 a model file failed its checks (mission refused), 4 the hardware did not open\n";
}

namespace {

bool parse_number(const char* s, double& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !std::isfinite(v)) return false;
  out = v;
  return true;
}

}  // namespace

ParseResult parse_options(int argc, char** argv, Options& o, std::string& error) {
  o.models_dir = PARALLAX_MODELS_DIR;
  bool have_start = false;
  bool have_goal = false;
  int i = 1;
  // Takes `n` finite numbers after option argv[i]; false (error set) otherwise.
  auto numbers = [&](const std::string& opt, int n, double* out) {
    if (i + n >= argc) {
      error = opt + " needs " + std::to_string(n) + " value" + (n > 1 ? "s" : "");
      return false;
    }
    for (int k = 0; k < n; ++k) {
      if (!parse_number(argv[i + 1 + k], out[k])) {
        error = opt + ": '" + argv[i + 1 + k] + "' is not a finite number";
        return false;
      }
    }
    i += n;
    return true;
  };
  // One number in the closed interval [lo, hi]; `range` is how the error message writes it.
  auto number_in = [&](const std::string& opt, double lo, double hi, const char* range,
                       double& out) {
    if (!numbers(opt, 1, &out)) return false;
    if (out < lo || out > hi) {
      error = opt + " must be in " + range;
      return false;
    }
    return true;
  };
  auto text = [&](const std::string& opt, std::string& out) {
    if (i + 1 >= argc || argv[i + 1][0] == '\0') {
      error = opt + " needs a value";
      return false;
    }
    out = argv[++i];
    return true;
  };
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    double v[3] = {0, 0, 0};
    std::string s;
    if (a == "--help" || a == "-h") return ParseResult::kHelp;
    if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--dds") {
      o.dds = true;
      // The file is optional: a following word that is not an option is taken as it.
      if (i + 1 < argc && argv[i + 1][0] != '-' && argv[i + 1][0] != '\0') o.dds_config = argv[++i];
    } else if (a == "--dds-domain") {
      if (!numbers(a, 1, v)) return ParseResult::kError;
      if (v[0] < 0.0 || v[0] > 232.0 || v[0] != std::floor(v[0])) {
        error = "--dds-domain must be an integer in [0, 232]";
        return ParseResult::kError;
      }
      o.dds_domain = static_cast<int>(v[0]);
    } else if (a == "--dds-arena") {
      double r[4] = {0, 0, 0, 0};
      if (!numbers(a, 4, r)) return ParseResult::kError;
      if (r[2] <= r[0] || r[3] <= r[1]) {
        error = "--dds-arena needs X0 < X1 and Y0 < Y1";
        return ParseResult::kError;
      }
      for (int k = 0; k < 4; ++k)
        o.dds_arena_m[k] = r[k];
    } else if (a == "--can") {
      if (!text(a, o.board.can)) return ParseResult::kError;
    } else if (a == "--can-key") {
      if (!text(a, o.can_key)) return ParseResult::kError;
    } else if (a == "--clock") {
      if (!text(a, o.board.clock)) return ParseResult::kError;
    } else if (a == "--camera") {
      if (!text(a, o.board.camera)) return ParseResult::kError;
    } else if (a == "--models") {
      if (!text(a, o.models_dir)) return ParseResult::kError;
    } else if (a == "--detector") {
      if (!text(a, o.detector)) return ParseResult::kError;
    } else if (a == "--policy") {
      if (!text(a, o.policy)) return ParseResult::kError;
    } else if (a == "--calibration") {
      if (!text(a, o.calibration)) return ParseResult::kError;
    } else if (a == "--report") {
      if (!text(a, o.report)) return ParseResult::kError;
    } else if (a == "--telemetry") {
      if (!text(a, o.telemetry)) return ParseResult::kError;
    } else if (a == "--start") {
      if (!numbers(a, 3, v)) return ParseResult::kError;
      o.start_x_m = v[0];
      o.start_y_m = v[1];
      o.start_yaw_rad = v[2];
      have_start = true;
    } else if (a == "--goal") {
      if (!numbers(a, 2, v)) return ParseResult::kError;
      o.goal_x_m = v[0];
      o.goal_y_m = v[1];
      have_goal = true;
    } else if (a == "--goal-radius-m") {
      if (!numbers(a, 1, v)) return ParseResult::kError;
      if (v[0] <= 0.0) {
        error = "--goal-radius-m must be > 0";
        return ParseResult::kError;
      }
      o.goal_radius_m = v[0];
    } else if (a == "--duration-s") {
      if (!numbers(a, 1, v)) return ParseResult::kError;
      if (v[0] <= 0.0 || v[0] > 1e6) {
        error = "--duration-s must be in (0, 1e6]";
        return ParseResult::kError;
      }
      o.duration_s = v[0];
    } else if (a == "--clock-timeout-ms") {
      if (!number_in(a, 1.0, 600000.0, "[1, 600000]", v[0])) return ParseResult::kError;
      o.board.clock_stall_timeout_ns = static_cast<hal::TimeNs>(v[0] * 1e6);
    } else if (a == "--attach-timeout-s") {
      if (!number_in(a, 0.0, 3600.0, "[0, 3600]", v[0])) return ParseResult::kError;
      o.board.attach_timeout_ns = static_cast<hal::TimeNs>(v[0] * 1e9);
    } else if (a == "--clock-reattach-s") {
      if (!number_in(a, 0.0, 3600.0, "[0, 3600]", v[0])) return ParseResult::kError;
      o.clock_reattach_s = v[0];
    } else if (a == "--feedback-timeout-ms") {
      if (!number_in(a, 1.0, 1000.0, "[1, 1000]", v[0])) return ParseResult::kError;
      o.feedback_timeout_ms = v[0];
    } else if (a == "--shield-governor") {  // the default; kept for scripts that name it
      o.shield_governor = true;
    } else if (a == "--no-shield-governor") {
      o.shield_governor = false;
    } else if (a == "--band-helper" || a == "--no-band-helper") {
      o.band_helper = a == "--band-helper";
    } else if (a == "--shield-unseen" || a == "--no-shield-unseen") {
      o.shield_unseen = a == "--shield-unseen";
    } else if (a == "--shield-keep-turn" || a == "--no-shield-keep-turn") {
      o.shield_keep_turn = a == "--shield-keep-turn";
    } else if (a == "--shield-turn-in-place" || a == "--no-shield-turn-in-place") {
      o.shield_turn_in_place = a == "--shield-turn-in-place";
    } else if (a == "--shield-memory-keep-m") {
      if (!number_in(a, 0.0, 2.0, "[0, 2]", v[0])) return ParseResult::kError;
      o.shield_memory_keep_m = v[0];
    } else if (a == "--shield-memory-body-m") {
      if (!number_in(a, 0.0, 1.0, "[0, 1]", v[0])) return ParseResult::kError;
      o.shield_memory_body_m = v[0];
    } else if (a == "--shield-margin-m") {
      if (!number_in(a, 0.0, 0.5, "[0, 0.5]", v[0])) return ParseResult::kError;
      o.shield_margin_m = v[0];
    } else if (a == "--depth") {
      if (!text(a, s)) return ParseResult::kError;
      if (s != "fused" && s != "objects") {
        error = "--depth must be fused or objects, not '" + s + "'";
        return ParseResult::kError;
      }
      o.fused_depth = s == "fused";
    } else if (a == "--memory") {
      if (!text(a, s)) return ParseResult::kError;
      if (s != "on" && s != "off") {
        error = "--memory must be on or off, not '" + s + "'";
        return ParseResult::kError;
      }
      o.memory = s == "on" ? 1 : 0;
    } else {
      error = "unknown option '" + a + "'";
      return ParseResult::kError;
    }
  }
  if (!have_start || !have_goal) {
    error = "--start X Y YAW and --goal X Y are required (world frame, metres/radians)";
    return ParseResult::kError;
  }
  if (o.dds && o.dds_config.empty()) o.dds_config = PARALLAX_DDS_LOOPBACK_XML;
  if (o.dds_domain < 0) {
    const char* env = std::getenv("ROS_DOMAIN_ID");
    double d = 0.0;
    o.dds_domain =
        env != nullptr && parse_number(env, d) && d >= 0.0 && d <= 232.0 ? static_cast<int>(d) : 0;
  }
  if (o.detector.empty()) o.detector = o.models_dir + "/detector_int8.pxq8";
  if (o.policy.empty()) o.policy = o.models_dir + "/policy_dqn.pxpl";
  if (o.calibration.empty()) o.calibration = o.models_dir + "/camera_sim.yaml";
  if (o.can_key.empty()) {
    const char* env = std::getenv("PARALLAX_CAN_KEY");
    if (env != nullptr) o.can_key = env;
  }
  return ParseResult::kOk;
}

}  // namespace parallax::fw
