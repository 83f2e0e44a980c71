// parallax-fw's parameters: one table (fw_params.cpp) declares each parameter once — name,
// type, unit, range, default, help — and the command-line parser, the configuration-file
// reader (--config FILE, JSON), --help, the docs page (--help-markdown > docs/parameters.md)
// and the run report's echo of the configuration are all generated from it. Profiles are
// named sets of values from the same table (--profile deployed|paper).
//
// Precedence: table default < profile < configuration file < command line. Every value is
// checked (type, finite, range, choices) wherever it comes from, and a bad one is refused
// with a message naming its key, never silently replaced. Init time only (allocates; the
// file is parsed without exceptions).
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace parallax::fw {

// The values of every parameter. The members carry no defaults of their own (only zero):
// the constructor takes them from the table, so that a default is written in one place.
struct Options {
  Options();

  std::string profile{};
  // Board (hal::BoardConfig).
  std::string can{};
  std::string clock{};
  std::string camera{};
  double clock_timeout_ms{};
  double attach_timeout_s{};
  std::string can_key{};
  std::string secoc_trip_file{};  // the SecOC trip counter (firmware/can/SECOC.md); empty: trip 1
  bool secoc_no_trip{};           // a SocketCAN bus without a trip file (tests only)
  // Models.
  std::string models{};
  std::string detector{};
  std::string policy{};
  std::string calibration{};
  // Mission.
  std::array<double, 3> start{};  // x_m, y_m, yaw_rad (world frame)
  std::array<double, 2> goal{};   // x_m, y_m
  double goal_radius_m{};
  double duration_s{};
  double clock_reattach_s{};
  double test_perception_stall_at_s{};  // test only: app::PerceptionConfig::test_stall_at_ns
  double test_perception_stall_s{};
  double feedback_timeout_ms{};
  // Output.
  std::string report{};
  std::string telemetry{};
  std::string grid_dir{};  // the occupancy grid's files; empty: --report's directory
  double grid_snapshot_every_s{};
  bool quiet{};
  // Execution.
  bool realtime{};
  bool band_helper{};
  int detect_workers{};         // 0: the detector on the perception thread alone
  int cpu_wakeup_latency_us{};  // with realtime: the PM QoS cap held; < 0: none
  bool hold_until_reset{};      // start latched in SAFE_STOP until an operator reset
  // Perception and the controller (the profile's group).
  std::string depth{};   // fused | objects
  std::string memory{};  // policy | on | off
  std::string people{};  // policy | on | off (tracked people, a policy on the grid)
  bool walks{};          // with tracked people: the walk memory in the shield's forecast
  double shield_margin_m{};
  double grid_margin_m{};
  double grid_margin_per_speed_s{};
  bool shield_unseen{};
  bool shield_turn_in_place{};
  bool shield_keep_turn{};
  bool shield_stop_when_blocked{};
  bool shield_only_closer{};
  double shield_memory_keep_m{};
  double shield_memory_body_m{};
  double shield_person_stop_m{};
  bool shield_governor{};
  // DDS (ROS 2 topics, firmware/telemetry/dds/README.md).
  bool dds{};
  std::string dds_config{};
  int dds_domain{};  // -1: $ROS_DOMAIN_ID, else 0 (resolved by parse_options)
  std::array<double, 4> dds_arena_m{};
  std::string dds_security{};  // an SROS2 enclave directory; empty: no DDS Security
  std::string dds_security_plugins{};
};

enum class ParamKind : unsigned char {
  kBool,     // file: true/false; command line: a flag without value that sets the opposite
             // of the default (--KEY when the default is off, --no-KEY when it is on)
  kNumber,   // one finite number
  kInteger,  // one whole number
  kNumbers,  // `count` finite numbers (file: an array)
  kText,     // a non-empty string (a path, a spec)
  kChoice,   // one of `choices` ("a|b|c")
};

// A closed or open interval; numbers must also be finite.
struct Range {
  double lo = -1e308;
  double hi = 1e308;
  bool lo_open = false;
  bool hi_open = false;
};

// A parameter's value in transit (bool and integer as numbers, choices as text).
struct Value {
  std::array<double, 4> num{};
  std::string text;
};

using Field = std::variant<bool Options::*, int Options::*, double Options::*,
                           std::string Options::*, std::array<double, 2> Options::*,
                           std::array<double, 3> Options::*, std::array<double, 4> Options::*>;

struct Param {
  std::string_view key{};  // the file's key; the flag is --key (or --no-key, see kBool)
  ParamKind kind = ParamKind::kText;
  bool flag = true;  // also a command-line option (false: file and profiles only)
  int count = 1;     // numbers per value (kNumbers; 1 otherwise)
  std::string_view metavar{};
  std::string_view unit{};
  Range range{};
  std::string_view choices{};
  Value def{};
  // Shown for the default where it is resolved at start-up or depends on the build.
  std::string_view default_note{};
  bool required = false;
  std::string_view help{};
  Field field{};
  // A check beyond the range (e.g. a non-empty rectangle); null: none.
  bool (*check)(const Value& v, std::string& why) = nullptr;
};

struct ProfileValue {
  std::string_view key;
  Value value;
};
struct Profile {
  std::string_view name;
  std::string_view help;
  std::span<const ProfileValue> values;  // over the table's defaults
};

// The table and the profiles (fw_params.cpp).
std::span<const Param> parameters();
std::span<const Profile> profiles();
const Param* find_param(std::string_view key);
const Profile* find_profile(std::string_view name);

// The options that are not parameters (what they do is not a value of the run).
struct MetaOption {
  std::string_view flag;
  std::string_view metavar;
  std::string_view help;
};
std::span<const MetaOption> meta_options();

// The command line's flag for `p` ("" when it has none).
std::string flag_of(const Param& p);

// kVersion: --version was given (nothing else is read). kSelfTest: --self-test, with the
// options filled as for a mission except that none is required (start and goal are the
// self-test's own) and the SocketCAN trip check is skipped (the self-test opens no bus).
enum class ParseResult { kOk, kHelp, kHelpMarkdown, kVersion, kSelfTest, kError };

// Fills `o` from the profile, the --config file and the flags, then resolves the defaults
// that depend on the environment or on other values (model paths under --models, the CAN
// key from $PARALLAX_CAN_KEY, the DDS domain from $ROS_DOMAIN_ID). On kError `error` names
// the key or option and says why. A SocketCAN bus (--can socketcan:IFACE) without
// --secoc-trip-file is an error unless --secoc-no-trip is given (firmware/can/SECOC.md).
ParseResult parse_options(int argc, char** argv, Options& o, std::string& error);

// Applies a named profile's values to `o`; false for an unknown name.
bool apply_profile(std::string_view name, Options& o);

// Reads a configuration file (a JSON object of table keys) into `o`, checking every value.
bool apply_config_file(const std::string& path, Options& o, std::string& error);
// The same for the file's content already in memory; `name` stands for its path in the
// messages (the fuzz harness and tests).
bool apply_config_text(std::string_view text, const std::string& name, Options& o,
                       std::string& error);

// --help text and the docs page (docs/parameters.md), both from the table.
std::string usage_text();
std::string parameters_markdown();

// The parameters' effective values as one JSON object (the run report's "parameters").
std::string parameters_json(const Options& o);

// Checks and converts a value for `p` (shared by the flags, the file and the profiles).
// `why` gets the reason without the key ("must be in [0, 2]").
bool check_value(const Param& p, const Value& v, std::string& why);
void set_value(Options& o, const Param& p, const Value& v);
Value get_value(const Options& o, const Param& p);
// The value as the docs and --help write it ("0.1", "on", "0 0 6 6").
std::string value_text(const Param& p, const Value& v);

}  // namespace parallax::fw
