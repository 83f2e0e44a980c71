// parallax-candecode: prints a candump log decoded with the Parallax DBC tables, checking
// every frame's E2E protection per stream, and a per-message summary. WHEEL_CMD is
// authenticated instead (firmware/can/SECOC.md): its freshness and MAC are shown, and
// checked when the key is given (parallax-hil leaves it in OUT/can.key).
//
//   parallax-candecode out/demo/can.log [--every N] [--can-key FILE]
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

namespace can = parallax::can;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: parallax-candecode FILE.log [--every N] [--can-key FILE]\n");
    return 2;
  }
  long every = 1;
  std::string key_path;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--every") {
      every = std::max(1L, std::atol(argv[i + 1]));
    } else if (a == "--can-key") {
      key_path = argv[i + 1];
    } else {
      std::fprintf(stderr, "parallax-candecode: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  can::SecOcReceiver auth(can::ids::kWheelCmd);
  if (!key_path.empty()) {
    can::SecOcKey key{};
    std::string err;
    if (hal::load_key_file(key_path, key, err) != hal::KeyFileStatus::kOk || !auth.set_key(key)) {
      std::fprintf(stderr, "parallax-candecode: %s\n", err.c_str());
      return 1;
    }
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "parallax-candecode: cannot read '%s'\n", argv[1]);
    return 1;
  }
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
  std::printf("decoded %ld lines of %s:", line_no, argv[1]);
  for (const auto& [id, s] : streams) {
    std::printf(" %s %ld (%ld rejected);", std::string(can::find_message(id)->name).c_str(),
                s.frames, s.rejected);
  }
  std::printf(" unknown ids %ld, malformed lines %ld\n", unknown, malformed);
  return malformed == 0 ? 0 : 1;
}
