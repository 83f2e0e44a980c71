// libFuzzer harness: the CAN receive paths, frame by frame, as the control task and the
// emulated motor controllers run them (CanInbox: unknown id, bad frame, DLC, E2E CRC and
// counter; the SecOC verification of WHEEL_CMD; then the message decoders), plus the
// candump line parser and formatter.
//
// Input: records of 17 bytes. Byte 0 is a control byte: bit 0 set = reseal the frame (the
// E2E CRC for its id; for WHEEL_CMD the SecOC freshness and MAC, with the freshness
// advanced by bits 1..7, 0 = the same value again, i.e. a replay), so mutations reach the
// counter and freshness logic and the decoders, which a CRC or a MAC would otherwise hide;
// bits 1..7 = time advance in ms. Bytes 1..16 are the raw `struct can_frame` (id with
// flags, len — any value, also > 8 — and data). The whole input is also given to the
// candump parser as text.
//
// Invariants checked (a violation traps, so libFuzzer reports it as a crash): every frame
// gets exactly one verdict and one counter; an accepted frame is a standard data frame of
// the DBC length with a correct CRC (E2E messages); a WHEEL_CMD is accepted only with the
// MAC of a strictly newer freshness value; a decoded signal lies within its DBC limits; a
// parsed candump line formats back to the same frame.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/candump_format.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/protocol.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/can_frame.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

namespace can = parallax::can;

// A decoded value must lie within its signal's DBC limits (protocol.hpp).
bool within_dbc(std::uint32_t id, std::string_view signal, double value) {
  const can::SignalSpec* s = can::find_signal(*can::find_message(id), signal);
  return s != nullptr && std::isfinite(value) && value >= s->min - 1e-9 && value <= s->max + 1e-9;
}

void check_feedback(const hal::CanFrame& f, can::Wheel wheel) {
  can::WheelFeedback fb;
  if (can::decode(f, wheel, fb) == can::DecodeStatus::kOk) {
    FUZZ_CHECK(within_dbc(can::feedback_id(wheel), "Omega", fb.omega_rad_s));
  }
}

void check_command(const hal::CanFrame& f) {
  can::WheelCommand c;
  if (can::decode(f, c) == can::DecodeStatus::kOk) {
    FUZZ_CHECK(within_dbc(can::ids::kWheelCmd, "LeftOmega", c.left_omega_rad_s));
    FUZZ_CHECK(within_dbc(can::ids::kWheelCmd, "RightOmega", c.right_omega_rad_s));
  }
}

void check_others(const hal::CanFrame& f) {
  can::McHeartbeat hb;
  if (can::decode(f, can::Wheel::kLeft, hb) == can::DecodeStatus::kOk ||
      can::decode(f, can::Wheel::kRight, hb) == can::DecodeStatus::kOk) {
    FUZZ_CHECK(static_cast<unsigned>(hb.state) <= 3U);
  }
  can::EStop e;
  if (can::decode(f, e) == can::DecodeStatus::kOk) {
    FUZZ_CHECK(static_cast<unsigned>(e.reason) <= 4U);
  }
}

// One accepted frame must satisfy what the inbox promised.
void check_accepted(const hal::CanFrame& f) {
  FUZZ_CHECK(!f.is_error() && !f.is_remote() && !f.is_extended());
  const can::MessageSpec* spec = can::find_message(f.id());
  FUZZ_CHECK(spec != nullptr);
  FUZZ_CHECK(f.len == spec->dlc);
  if (spec->e2e_data_id != 0) FUZZ_CHECK(can::e2e_crc(f, spec->e2e_data_id) == f.data[0]);
}

std::uint32_t verdict_total(const can::InboxCounters& c) {
  return c.accepted + c.unknown_id + c.bad_frame + c.wrong_length + c.e2e_rejected;
}

// Formats `rec`, parses the line back and requires the same record.
void check_candump_exact(const can::CandumpRecord& rec) {
  char line[can::kCandumpLineMax];
  const std::size_t n = can::format_candump_line(line, sizeof line, rec.time_ns,
                                                 std::string_view(rec.iface), rec.frame);
  FUZZ_CHECK(n > 0 && n < sizeof line);
  can::CandumpRecord back;
  FUZZ_CHECK(can::parse_candump_line(std::string_view(line, n), back));
  FUZZ_CHECK(back.time_ns == rec.time_ns);
  FUZZ_CHECK(std::string_view(back.iface) == std::string_view(rec.iface));
  FUZZ_CHECK(back.frame.can_id == rec.frame.can_id);
  FUZZ_CHECK(back.frame.len == rec.frame.len);
  FUZZ_CHECK(std::memcmp(back.frame.data.data(), rec.frame.data.data(), rec.frame.len) == 0);
}

// The frame as a SocketCAN socket would deliver it and candump -L would print it: id bits
// under the mask of its kind, error frames without the RTR/EFF bits, remote frames empty.
hal::CanFrame canonical(hal::CanFrame f) {
  hal::CanFrame c;
  if (f.is_error()) {
    c.can_id = f.can_id & (hal::kCanErrFlag | hal::kCanEffMask);
  } else if (f.is_extended()) {
    c.can_id = f.can_id & (hal::kCanEffFlag | hal::kCanRtrFlag | hal::kCanEffMask);
  } else {
    c.can_id = f.can_id & (hal::kCanRtrFlag | hal::kCanSffMask);
  }
  if (!c.is_remote()) {
    c.len = f.len;
    c.data = f.data;
  }
  return c;
}

// Any line the parser accepts must format, and its canonical form must round-trip exactly.
void fuzz_candump_text(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    can::CandumpRecord rec;
    if (can::parse_candump_line(text.substr(start, end - start), rec)) {
      FUZZ_CHECK(rec.frame.len <= hal::kCanMaxDlen);
      FUZZ_CHECK(rec.time_ns >= 0);
      rec.frame = canonical(rec.frame);
      check_candump_exact(rec);
    }
    start = end + 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The firmware's inbox (control task) and a motor controller's (WHEEL_CMD).
  can::CanInbox<5> firmware({can::ids::kWheelFbLeft, can::ids::kWheelFbRight, can::ids::kEStop,
                             can::ids::kHeartbeatLeft, can::ids::kHeartbeatRight});
  can::CanInbox<2> motor({can::ids::kWheelCmd, can::ids::kEStop});
  constexpr can::SecOcKey kKey{0x2B, 0x7E, 0x15, 0x16, 0x28, 0xAE, 0xD2, 0xA6,
                               0xAB, 0xF7, 0x15, 0x88, 0x09, 0xCF, 0x4F, 0x3C};
  can::SecOcReceiver secoc(can::ids::kWheelCmd);
  FUZZ_CHECK(secoc.set_key(kKey));
  std::uint64_t sealed_freshness = 0;  // the freshness of the last WHEEL_CMD resealed here
  hal::TimeNs now_ns = 0;
  std::uint32_t frames = 0;
  std::uint32_t commands = 0;

  constexpr std::size_t kRecord = 1 + sizeof(hal::CanFrame);
  for (std::size_t off = 0; off + kRecord <= size; off += kRecord) {
    const std::uint8_t control = data[off];
    hal::CanFrame f;
    std::memcpy(&f, data + off + 1, sizeof f);
    now_ns += static_cast<hal::TimeNs>(control >> 1U) * 1'000'000;
    if ((control & 1U) != 0 && f.len >= 2 && f.len <= hal::kCanMaxDlen) {
      if (f.id() == can::ids::kWheelCmd) {
        sealed_freshness = std::max<std::uint64_t>(1, sealed_freshness + (control >> 1U));
        can::SecOcSender sender(sealed_freshness);
        FUZZ_CHECK(sender.set_key(kKey));
        FUZZ_CHECK(sender.protect(f));
      } else {
        f.data[0] = can::e2e_crc(f, can::e2e_data_id(f.id()));
      }
    }
    ++frames;

    const can::RxResult r = firmware.accept(f, now_ns);
    if (r.verdict == can::RxVerdict::kAccepted) {
      check_accepted(f);
      FUZZ_CHECK(r.stream < 5);
      if (r.stream < 2) check_feedback(f, r.stream == 0 ? can::Wheel::kLeft : can::Wheel::kRight);
      check_others(f);
    }
    const can::RxResult m = motor.accept(f, now_ns);
    if (m.verdict == can::RxVerdict::kAccepted) {
      check_accepted(f);
      if (f.id() == can::ids::kWheelCmd) {
        ++commands;
        const std::uint64_t before = secoc.last_freshness();
        const can::SecOcStatus st = secoc.verify(f);
        FUZZ_CHECK(can::to_string(st)[0] != '\0');
        if (st == can::SecOcStatus::kOk) {
          FUZZ_CHECK(secoc.last_freshness() > before);
          check_command(f);
        } else {
          FUZZ_CHECK(secoc.last_freshness() == before);
        }
      } else {
        check_others(f);
      }
    }
    // The decoders must also be safe on frames the inbox refused.
    check_feedback(f, can::Wheel::kLeft);
    check_command(f);
    check_others(f);

    // Any frame the bus can deliver (len <= 8) must log and parse back exactly.
    if (f.len <= hal::kCanMaxDlen) {
      can::CandumpRecord rec;
      rec.time_ns = now_ns;
      std::memcpy(rec.iface, "vcan0", 6);
      rec.frame = canonical(f);
      check_candump_exact(rec);
    }
  }
  FUZZ_CHECK(verdict_total(firmware.counters()) == frames);
  FUZZ_CHECK(verdict_total(motor.counters()) == frames);
  FUZZ_CHECK(secoc.counters().accepted + secoc.counters().rejected() == commands);

  fuzz_candump_text(data, size);
  return 0;
}
