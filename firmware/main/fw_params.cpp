// parallax-fw's parameter table and profiles: the one place where a parameter of the
// program is declared. The parser, --help, the configuration file, the report's echo and
// docs/parameters.md are generated from it (fw_options.cpp); after an edit here, run
//   parallax-fw --help-markdown > docs/parameters.md
// (ctest fw_parameters_doc fails until the committed page matches).
//
// Defaults that belong to a component are read from that component's own defaults, not
// copied: the board's from hal::BoardConfig, the supervisor's from exec::SafetyConfig, the
// shield's from control::deployed_shield_config() (the "paper" profile: the bare
// control::ShieldConfig).
#include <array>

#include "firmware/app/control_task.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/main/fw_options.hpp"
#include "hal/board.hpp"

#ifndef PARALLAX_MODELS_DIR
#define PARALLAX_MODELS_DIR "models"
#endif
#ifndef PARALLAX_DDS_SECURITY_PLUGIN_DIR
#define PARALLAX_DDS_SECURITY_PLUGIN_DIR ""
#endif
#ifndef PARALLAX_DDS_LOOPBACK_XML
#define PARALLAX_DDS_LOOPBACK_XML "cyclonedds-loopback.xml"
#endif

namespace parallax::fw {

namespace {

Value num(double a) {
  Value v;
  v.num[0] = a;
  return v;
}
Value nums(double a, double b, double c = 0.0, double d = 0.0) {
  Value v;
  v.num = {a, b, c, d};
  return v;
}
Value text(const char* s) {
  Value v;
  v.text = s;
  return v;
}
Value on(bool b) {
  return num(b ? 1.0 : 0.0);
}

double ms(hal::TimeNs ns) {
  return static_cast<double>(ns) / static_cast<double>(hal::kNsPerMs);
}
double s(hal::TimeNs ns) {
  return static_cast<double>(ns) / static_cast<double>(hal::kNsPerS);
}

bool non_empty_rectangle(const Value& v, std::string& why) {
  if (v.num[2] > v.num[0] && v.num[3] > v.num[1]) return true;
  why = "needs X0 < X1 and Y0 < Y1";
  return false;
}

constexpr Range kPositive{0.0, 1e308, true, false};

using K = ParamKind;

// The table (data, not a function: one entry per parameter). Initialised before main;
// nothing reads it during static initialisation.
const hal::BoardConfig kBoard{};
const exec::SafetyConfig kSafety{};
constexpr control::ShieldConfig kShield = control::deployed_shield_config();

const std::array<Param, 53> kTable = {{
    {.key = "profile",
     .kind = K::kChoice,
     .metavar = "NAME",
     .choices = "deployed|paper",
     .def = text("deployed"),
     .help = "a named set of the controller's values (see Profiles); the file and the flags "
             "override it",
     .field = &Options::profile},
    // ---- board ----
    {.key = "can",
     .kind = K::kText,
     .metavar = "SPEC",
     .def = text(kBoard.can.c_str()),
     .help = "CAN bus: udp:NAME (the simulator's user-space bus) | socketcan:IFACE",
     .field = &Options::can},
    {.key = "clock",
     .kind = K::kText,
     .metavar = "SPEC",
     .def = text(kBoard.clock.c_str()),
     .help = "realtime | lockstep:NAME (the simulator's shared clock)",
     .field = &Options::clock},
    {.key = "camera",
     .kind = K::kText,
     .metavar = "SPEC",
     .def = text(kBoard.camera.c_str()),
     .help = "shm:NAME (the simulator's frames) | v4l2:/dev/videoN",
     .field = &Options::camera},
    {.key = "clock-timeout-ms",
     .kind = K::kNumber,
     .metavar = "MS",
     .unit = "ms",
     .range = {1.0, 600000.0},
     .def = num(ms(kBoard.clock_stall_timeout_ns)),
     .help = "lockstep: no simulated-time progress for this long = the clock is lost",
     .field = &Options::clock_timeout_ms},
    {.key = "attach-timeout-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 3600.0},
     .def = num(s(kBoard.attach_timeout_ns)),
     .help = "wait this long for the simulator's channels to appear",
     .field = &Options::attach_timeout_s},
    {.key = "can-key",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(""),
     .default_note = "$PARALLAX_CAN_KEY",
     .help = "WHEEL_CMD authentication key: 16 raw bytes, mode 0600 (firmware/can/SECOC.md); "
             "missing or refused: the mission is refused",
     .field = &Options::can_key},
    {.key = "secoc-trip-file",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(""),
     .default_note = "none: trip 1",
     .help = "WHEEL_CMD freshness trip counter, one more per run, stored before the first "
             "command (mode 0600, firmware/can/SECOC.md); OP_RESET is accepted only in this "
             "run's trip. Required on a SocketCAN bus (else --secoc-no-trip); without it "
             "(the user-space bus, where parallax-hil starts both ends fresh) a restarted "
             "firmware is refused until the motor controllers restart too, and takes an "
             "earlier run's recorded OP_RESET again",
     .field = &Options::secoc_trip_file},
    {.key = "secoc-no-trip",
     .kind = K::kBool,
     .def = on(false),
     .help = "tests only: run a SocketCAN bus without --secoc-trip-file. Every run reuses "
             "trip 1, so a restart accepts an earlier run's frames (a recorded OP_RESET, or "
             "a recorded session at controllers that restarted too)",
     .field = &Options::secoc_no_trip},
    // ---- models ----
    {.key = "models",
     .kind = K::kText,
     .metavar = "DIR",
     .def = text(PARALLAX_MODELS_DIR),
     .default_note = "the repository's models/ (set at build time; the robot's build: "
                     "/usr/share/parallax/models)",
     .help = "model directory",
     .field = &Options::models},
    {.key = "detector",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(""),
     .default_note = "DIR/detector_int8.pxq8",
     .help = "int8 detector (firmware/perception/MODEL_FORMAT.md)",
     .field = &Options::detector},
    {.key = "policy",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(""),
     .default_note = "DIR/policy_dqn.pxpl",
     .help = "DQN policy; its flags say whether the state has sector memory and whether the "
             "shield runs",
     .field = &Options::policy},
    {.key = "calibration",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(""),
     .default_note = "DIR/camera_sim.yaml",
     .help = "stereo calibration",
     .field = &Options::calibration},
    // ---- mission ----
    {.key = "start",
     .kind = K::kNumbers,
     .count = 3,
     .metavar = "X Y YAW",
     .unit = "m, m, rad",
     .def = nums(0.0, 0.0, 0.0),
     .required = true,
     .help = "start pose, world frame",
     .field = &Options::start},
    {.key = "goal",
     .kind = K::kNumbers,
     .count = 2,
     .metavar = "X Y",
     .unit = "m, m",
     .def = nums(0.0, 0.0),
     .required = true,
     .help = "goal, world frame",
     .field = &Options::goal},
    {.key = "goal-radius-m",
     .kind = K::kNumber,
     .metavar = "R",
     .unit = "m",
     .range = kPositive,
     .def = num(app::ControlConfig{}.goal_radius_m),
     .help = "the goal is reached by odometry inside this distance",
     .field = &Options::goal_radius_m},
    {.key = "duration-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 1e6, true, false},
     .def = num(120.0),
     .help = "run time limit on the firmware clock",
     .field = &Options::duration_s},
    {.key = "clock-reattach-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 3600.0},
     .def = num(0.0),
     .help = "lockstep: after the simulator died or hung, wait this long for a restarted one "
             "and go on with it, latched in SAFE_STOP (0: a lost clock ends the run)",
     .field = &Options::clock_reattach_s},
    {.key = "hold-until-reset",
     .kind = K::kBool,
     .def = on(false),
     .help = "start in SAFE_STOP (an operator e-stop held from the first cycle): the robot "
             "drives only after an accepted OP_RESET. For a firmware that a service manager "
             "restarts: without it every start drives off on its first decision",
     .field = &Options::hold_until_reset},
    {.key = "test-perception-stall-at-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 1e6},
     .def = num(0.0),
     .help = "test only (fault matrix): the perception job stalls this long after its first "
             "job, for --test-perception-stall-s",
     .field = &Options::test_perception_stall_at_s},
    {.key = "test-perception-stall-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 1e6},
     .def = num(0.0),
     .help = "test only: how long the perception job stalls (0: never): no decision, no "
             "camera health for control (SAFETY.md: SAFE_STOP within 0.9 s)",
     .field = &Options::test_perception_stall_s},
    {.key = "feedback-timeout-ms",
     .kind = K::kNumber,
     .metavar = "MS",
     .unit = "ms",
     .range = {1.0, 1000.0},
     .def = num(ms(kSafety.feedback_timeout_ns)),
     .help = "wheel feedback older than this = lost (SAFETY.md: the default tolerates 20 % "
             "frame loss and stops within 110 ms)",
     .field = &Options::feedback_timeout_ms},
    // ---- output ----
    {.key = "report",
     .kind = K::kText,
     .metavar = "FILE.json",
     .def = text(""),
     .default_note = "none",
     .help = "run report written at exit",
     .field = &Options::report},
    {.key = "telemetry",
     .kind = K::kText,
     .metavar = "FILE.jsonl",
     .def = text(""),
     .default_note = "none",
     .help = "one JSON line per decision, transition and second",
     .field = &Options::telemetry},
    {.key = "grid-dir",
     .kind = K::kText,
     .metavar = "DIR",
     .def = text(""),
     .default_note = "--report's directory (none without --report)",
     .help = "with an occupancy-grid policy: where the grid is written at exit, as the "
             "firmware held it at the end and at the snapshots (grid_end.pgm + .json, "
             "grid_tNNN.*; docs/occupancy-grid.md)",
     .field = &Options::grid_dir},
    {.key = "grid-snapshot-every-s",
     .kind = K::kNumber,
     .metavar = "S",
     .unit = "s",
     .range = {0.0, 3600.0},
     .def = num(10.0),
     .help = "with an occupancy-grid policy: copy the grid about this often during the "
             "mission (at most 16 copies, at least 1 s apart; 0: only the end)",
     .field = &Options::grid_snapshot_every_s},
    {.key = "quiet",
     .kind = K::kBool,
     .def = on(false),
     .help = "no start and summary lines on stdout",
     .field = &Options::quiet},
    // ---- execution ----
    {.key = "realtime",
     .kind = K::kBool,
     .def = on(false),
     .help = "SCHED_FIFO priorities, CPU affinity and mlockall for the task threads",
     .field = &Options::realtime},
    {.key = "band-helper",
     .kind = K::kBool,
     .def = on(true),
     .help = "run the dense stereo bands on a helper thread beside the detector when the "
             "machine has more than one CPU (the same results, sooner)",
     .field = &Options::band_helper},
    {.key = "detect-workers",
     .kind = K::kInteger,
     .metavar = "N",
     .range = {0.0, 3.0},
     .def = num(0.0),
     .help = "helper threads that split the detector's large convolutions by output rows "
             "with the perception thread, when the machine has more than one CPU (the same "
             "detections, sooner); with --realtime: perception on the last CPU, the workers "
             "on the ones below it, then the band helper, then control on a CPU of its own "
             "when one is left",
     .field = &Options::detect_workers},
    {.key = "cpu-wakeup-latency-us",
     .kind = K::kInteger,
     .metavar = "US",
     .unit = "us",
     .range = {-1.0, 100000.0},
     .def = num(0.0),
     .help = "with --realtime: hold a PM QoS request that idle CPUs wake within this time "
             "(/dev/cpu_dma_latency; 0: they poll instead of halting, so a frame's job starts "
             "on an awake CPU with warm caches, at the cost of power); -1: no request",
     .field = &Options::cpu_wakeup_latency_us},
    // ---- perception and controller ----
    {.key = "depth",
     .kind = K::kChoice,
     .metavar = "MODE",
     .choices = "fused|objects",
     .def = text("fused"),
     .help = "sector distances from the detected boxes and the dense floor-aware bands "
             "(fused), or from the boxes only (objects, the paper's)",
     .field = &Options::depth},
    {.key = "memory",
     .kind = K::kChoice,
     .metavar = "MODE",
     .choices = "policy|on|off",
     .def = text("policy"),
     .help = "sector memory in the policy's state: as the policy file says, or forced (a "
             "contradiction with the file refuses the mission)",
     .field = &Options::memory},
    {.key = "people",
     .kind = K::kChoice,
     .metavar = "MODE",
     .choices = "policy|on|off",
     .def = text("policy"),
     .help = "track people (a policy on the grid): walkers out of the grid, into the sectors "
             "from their tracks, and the shield tests where they will be; as the policy file "
             "says, or forced",
     .field = &Options::people},
    {.key = "walks",
     .kind = K::kBool,
     .def = on(false),
     .help = "with tracked people: remember the people who pace a line, and let the shield "
             "test where each trusted walk may put its person, also after the tracker has "
             "let them go (docs/person-tracker.md, \"Walks in the shield\")",
     .field = &Options::walks},
    {.key = "shield-margin-m",
     .kind = K::kNumber,
     .flag = false,
     .unit = "m",
     .range = {0.0, 0.5},
     .def = num(kShield.margin_m),
     .help = "action shield: clearance beyond the footprint (the rendered pipeline's median "
             "object depth can be nearer than the state says)",
     .field = &Options::shield_margin_m},
    {.key = "grid-margin-m",
     .kind = K::kNumber,
     .flag = false,
     .unit = "m",
     .range = {0.0, 0.5},
     .def = num(control::grid_shield_config().margin_m),
     .help = "action shield on the occupancy grid (a policy with the grid): clearance beyond "
             "the footprint, also the subgoal planner's",
     .field = &Options::grid_margin_m},
    {.key = "grid-margin-per-speed-s",
     .kind = K::kNumber,
     .flag = false,
     .unit = "s",
     .range = {0.0, 1.0},
     .def = num(control::grid_shield_config().margin_per_speed_s),
     .help = "action shield on the occupancy grid: clearance added per m/s of a rollout's "
             "speed above the floor speed (a fast pass keeps more room than a crawl)",
     .field = &Options::grid_margin_per_speed_s},
    {.key = "shield-unseen",
     .kind = K::kBool,
     .flag = false,
     .def = on(kShield.avoid_unseen),
     .help = "action shield: floor that no recent view saw free counts as contact",
     .field = &Options::shield_unseen},
    {.key = "shield-turn-in-place",
     .kind = K::kBool,
     .flag = false,
     .def = on(kShield.turn_in_place_when_blocked),
     .help = "action shield: when no action is contact-free, try the turns at v = 0 first",
     .field = &Options::shield_turn_in_place},
    {.key = "shield-keep-turn",
     .kind = K::kBool,
     .flag = false,
     .def = on(kShield.keep_turn_direction_when_blocked),
     .help = "action shield: when blocked, keep the sense the robot already turns in (off: the "
             "best-Q turn afresh each decision)",
     .field = &Options::shield_keep_turn},
    {.key = "shield-stop-when-blocked",
     .kind = K::kBool,
     .flag = false,
     .def = on(kShield.stop_when_blocked),
     .help = "action shield: when no action and no turn in place is contact-free, stop (off: "
             "drive the action whose contact comes latest at the floor speed)",
     .field = &Options::shield_stop_when_blocked},
    {.key = "shield-only-closer",
     .kind = K::kBool,
     .flag = false,
     .def = on(kShield.contact_only_when_closer),
     .help = "action shield: a rollout touches only where it comes nearer the nearest obstacle "
             "than the robot is now (a robot already within the margin may turn in place or "
             "drive away; off: every pose within the margin touches)",
     .field = &Options::shield_only_closer},
    {.key = "shield-memory-keep-m",
     .kind = K::kNumber,
     .flag = false,
     .unit = "m",
     .range = {0.0, 2.0},
     .def = num(kShield.memory_keep_within_m),
     .help = "action shield: memory points nearer than this outlive its horizon (0: off)",
     .field = &Options::shield_memory_keep_m},
    {.key = "shield-memory-body-m",
     .kind = K::kNumber,
     .flag = false,
     .unit = "m",
     .range = {0.0, 1.0},
     .def = num(kShield.memory_body_depth_m),
     .help = "action shield: memory points also this far behind each face (0: off)",
     .field = &Options::shield_memory_body_m},
    {.key = "shield-person-stop-m",
     .kind = K::kNumber,
     .flag = false,
     .unit = "m",
     .range = {0.0, 3.0},
     .def = num(kShield.person_stop_distance_m),
     .help = "action shield: a detected person walking in the corridor ahead (the footprint "
             "+ 0.1 m a side) within this distance of the robot's front stops the robot, which "
             "then turns in place only where that is free (0: off; not on the occupancy grid, "
             "whose shield stands when blocked)",
     .field = &Options::shield_person_stop_m},
    {.key = "shield-governor",
     .kind = K::kBool,
     .flag = false,
     .def = on(app::PerceptionConfig{}.shield_governor),
     .help = "command the shield's governed speed, as the policy was selected with (off: "
             "Eq. 7's speed for the shield's action)",
     .field = &Options::shield_governor},
    // ---- DDS ----
    {.key = "dds",
     .kind = K::kBool,
     .def = on(false),
     .help = "publish telemetry and take goals and e-stops over DDS (ROS 2 topics; "
             "firmware/telemetry/dds/README.md)",
     .field = &Options::dds},
    {.key = "dds-config",
     .kind = K::kText,
     .metavar = "FILE",
     .def = text(PARALLAX_DDS_LOOPBACK_XML),
     .default_note = "the shipped loopback configuration",
     .help = "Cyclone DDS XML configuration",
     .field = &Options::dds_config},
    {.key = "dds-domain",
     .kind = K::kInteger,
     .metavar = "N",
     .range = {0.0, 232.0},
     .def = num(-1.0),
     .default_note = "$ROS_DOMAIN_ID, else 0",
     .help = "DDS domain (= ROS_DOMAIN_ID)",
     .field = &Options::dds_domain},
    {.key = "dds-arena",
     .kind = K::kNumbers,
     .count = 4,
     .metavar = "X0 Y0 X1 Y1",
     .unit = "m",
     .def = nums(0.0, 0.0, 6.0, 6.0),
     .help = "goals outside this rectangle are rejected",
     .field = &Options::dds_arena_m,
     .check = &non_empty_rectangle},
    {.key = "dds-security",
     .kind = K::kText,
     .metavar = "ENCLAVE",
     .def = text(""),
     .default_note = "none",
     .help = "DDS Security (implies --dds): authentication, access control and encryption "
             "with the SROS2 enclave directory ENCLAVE (KEYSTORE/enclaves/firmware, made by "
             "`tools/parallax keystore create`); a missing file, a private key group or "
             "others may read, or a plugin that does not load refuses the mission",
     .field = &Options::dds_security},
    {.key = "dds-security-plugins",
     .kind = K::kText,
     .metavar = "DIR",
     .def = text(PARALLAX_DDS_SECURITY_PLUGIN_DIR),
     .default_note = "where the build found Cyclone's libdds_security_auth.so",
     .help = "directory of Cyclone DDS's security plugins (libdds_security_auth, _ac, "
             "_crypto)",
     .field = &Options::dds_security_plugins},
}};

// The paper-faithful controller (tools/dqn/README.md, "deviations from the paper"): the bare
// shield (control::ShieldConfig's own defaults, with which train-dqn learns and the shipped
// policy was selected), Eq. 7's speed, sector distances from the detected boxes only.
// Whether the state has sector memory and whether the shield runs at all are the policy
// file's flags (how it was trained), not the profile's.
const std::array<ProfileValue, 11>& paper_values() {
  static constexpr control::ShieldConfig bare{};
  static const std::array<ProfileValue, 11> v = {{
      {"shield-margin-m", num(bare.margin_m)},
      {"shield-unseen", on(bare.avoid_unseen)},
      {"shield-turn-in-place", on(bare.turn_in_place_when_blocked)},
      {"shield-keep-turn", on(bare.keep_turn_direction_when_blocked)},
      {"shield-stop-when-blocked", on(bare.stop_when_blocked)},
      {"shield-only-closer", on(bare.contact_only_when_closer)},
      {"shield-memory-keep-m", num(bare.memory_keep_within_m)},
      {"shield-memory-body-m", num(bare.memory_body_depth_m)},
      {"shield-person-stop-m", num(bare.person_stop_distance_m)},
      {"shield-governor", on(false)},
      {"depth", text("objects")},
  }};
  return v;
}

}  // namespace

std::span<const Param> parameters() {
  return kTable;
}

std::span<const Profile> profiles() {
  static const std::array<Profile, 2> p = {{
      {"deployed",
       "the controller the robot runs: the table's defaults (the shield of "
       "control::deployed_shield_config(), its governed speed, fused depth)",
       {}},
      {"paper",
       "the paper-faithful controller: the bare shield (control::ShieldConfig), Eq. 7's speed, "
       "sector distances from the detected boxes only; sector memory and the shield itself "
       "follow the policy file's flags",
       paper_values()},
  }};
  return p;
}

std::span<const MetaOption> meta_options() {
  static constexpr std::array<MetaOption, 5> m = {{
      {"--config", "FILE",
       "read parameters from a JSON object of the keys below; the flags override it"},
      {"--help", "", "this text (also -h)"},
      {"--help-markdown", "", "the parameter reference as Markdown (docs/parameters.md)"},
      {"--version", "", "the version and the git commit of this build"},
      {"--self-test", "",
       "check the models and run one frame of the pipeline on a built-in image, print the "
       "stage times and exit (0: passed); opens no CAN bus, camera or DDS"},
  }};
  return m;
}

}  // namespace parallax::fw
