// parallax-candecode: prints a candump log decoded with the Parallax DBC tables, checking
// every frame's E2E protection per stream, and a per-message summary. WHEEL_CMD is
// authenticated instead (firmware/can/SECOC.md): its freshness and MAC are shown, and
// checked when the key is given (parallax-hil leaves it in OUT/can.key).
//
//   parallax-candecode out/demo/can.log [--every N] [--can-key FILE] (see --help)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "firmware/can/candump_format.hpp"
#include "firmware/can/e2e.hpp"
#include "firmware/can/protocol.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/key_file.hpp"
#include "tools/can/describe.hpp"
#include "tools/cli/cli.hpp"

namespace can = parallax::can;

namespace {

struct Options {
  std::string log;
  long every = 1;
  std::string key_path;
};

void declare_options(CLI::App& app, Options& o) {
  namespace cli = parallax::cli;
  app.add_option("log", o.log, "candump log (e.g. out/demo/can.log)")
      ->type_name("FILE.log")
      ->required();
  cli::value(app, "--every", o.every, "print every N-th frame of a stream (and every rejected one)",
             {.min = 1});
  cli::value(app, "--can-key", o.key_path, "WHEEL_CMD key: verify the MACs (OUT/can.key)",
             {.metavar = "FILE"});
}

// Decodes and checks every line of `in`, printing them and the per-message summary; false
// when a line was not a candump line.
// Secured messages (SECOC.md): one receiver per id, each with its own freshness.
// WHEEL_CMD as a motor controller takes it: commands only after an authentic SECOC_SYNC,
// which the firmware sends first in a run and every 128th freshness value. OP_RESET as the
// firmware takes it: values of the firmware's trip only, the trip of the newest authentic
// sync (a higher trip is a restarted firmware, whose receiver starts again at the trip's
// first value); before any sync, values of trip 1 (a firmware without a trip file).
struct Auth {
  static can::SecOcReceiverConfig synced() {
    can::SecOcReceiverConfig c;
    c.require_sync = true;
    return c;
  }
  can::SecOcReceiver wheel_cmd{can::ids::kWheelCmd, synced()};
  can::SecOcReceiver operator_reset{can::ids::kOperatorReset};
  Auth() { (void)operator_reset.bind_trip(1); }
  [[nodiscard]] bool keyed() const { return wheel_cmd.keyed(); }
  bool set_key(const can::SecOcKey& key) {
    const bool cmd = wheel_cmd.set_key(key);
    return operator_reset.set_key(key) && cmd;
  }
  can::SecOcStatus verify(const hal::CanFrame& f) {
    if (f.id() == can::ids::kOperatorReset) return operator_reset.verify(f);
    if (f.id() == can::ids::kSecOcSync) {
      const can::SecOcStatus st = wheel_cmd.verify_sync(f);
      const std::uint32_t trip = can::secoc_trip_of(wheel_cmd.last_sync_freshness());
      if (st == can::SecOcStatus::kOk && trip > operator_reset.bound_trip())
        (void)operator_reset.bind_trip(trip);
      return st;
    }
    return wheel_cmd.verify(f);
  }
};

bool decode(std::istream& in, Auth& auth, const Options& o) {
  const long every = o.every;
  struct Stream {
    can::E2eReceiver rx{can::E2eReceiverConfig{}};
    long frames = 0;
    long rejected = 0;
  };
  std::map<std::uint32_t, Stream> streams;
  long line_no = 0;
  long malformed = 0;
  long unknown = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    can::CandumpRecord rec;
    if (!can::parse_candump_line(line, rec)) {
      ++malformed;
      std::fprintf(stderr, "line %ld: not a candump line: %s\n", line_no, line.c_str());
      continue;
    }
    const can::MessageSpec* m = can::find_message(rec.frame.id());
    if (m == nullptr) {
      ++unknown;
      continue;
    }
    auto [it, fresh] = streams.try_emplace(m->id);
    if (fresh) it->second.rx = can::E2eReceiver({m->e2e_data_id, 3, 2});
    Stream& s = it->second;
    bool ok = true;
    const char* check = "";
    if (m->e2e_data_id != 0) {
      const can::E2eStatus e2e = s.rx.check(rec.frame);
      ok = can::e2e_accepted(e2e);
      check = can::to_string(e2e);
    } else if (auth.keyed()) {
      const can::SecOcStatus a = auth.verify(rec.frame);
      ok = a == can::SecOcStatus::kOk;
      check = can::to_string(a);
    } else {
      check = "not verified: no --can-key";
    }
    if (!ok) ++s.rejected;
    if (s.frames++ % every == 0 || !ok) {
      std::printf("  %10.3f s  %s  [%s %s]\n", static_cast<double>(rec.time_ns) * 1e-9,
                  parallax::tools::describe_frame(rec.frame).c_str(),
                  m->e2e_data_id != 0 ? "e2e" : "secoc", check);
    }
  }
  std::printf("decoded %ld lines of %s:", line_no, o.log.c_str());
  for (const auto& [id, s] : streams) {
    std::printf(" %s %ld (%ld rejected);", std::string(can::find_message(id)->name).c_str(),
                s.frames, s.rejected);
  }
  std::printf(" unknown ids %ld, malformed lines %ld\n", unknown, malformed);
  return malformed == 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parallax::cli::Cli cli("parallax-candecode",
                         "Prints a candump log decoded with the Parallax DBC tables, checking "
                         "every frame's E2E protection (WHEEL_CMD: its MAC, with the key).");
  declare_options(cli.app(), o);
  if (argc < 2) {
    std::fputs(cli.app().help().c_str(), stderr);
    return 2;
  }
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  Auth auth;
  if (!o.key_path.empty()) {
    can::SecOcKey key{};
    std::string err;
    if (hal::load_key_file(o.key_path, key, err) != hal::KeyFileStatus::kOk || !auth.set_key(key)) {
      std::fprintf(stderr, "parallax-candecode: %s\n", err.c_str());
      return 1;
    }
  }
  std::ifstream in(o.log);
  if (!in) {
    std::fprintf(stderr, "parallax-candecode: cannot read '%s'\n", o.log.c_str());
    return 1;
  }
  return decode(in, auth, o) ? 0 : 1;
}
