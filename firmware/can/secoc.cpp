#include "firmware/can/secoc.hpp"

#include <algorithm>

#include "firmware/can/protocol.hpp"

namespace parallax::can {

namespace {

// The layout constants above are the DBC's WheelCmd_Freshness and WheelCmd_MAC.
constexpr const SignalSpec& wheel_cmd_signal(std::size_t i) {
  return sig::kWheelCmd[i];
}
static_assert(wheel_cmd_signal(3).name == "Freshness" &&
              wheel_cmd_signal(3).start_bit == 8 * (kSecOcAuthenticBytes - 1) + 1 &&
              wheel_cmd_signal(3).length == kSecOcFreshnessTxBits);
static_assert(wheel_cmd_signal(4).name == "MAC" &&
              wheel_cmd_signal(4).start_bit == 8 * kSecOcMacOffset &&
              wheel_cmd_signal(4).length == 8 * kSecOcMacBytes);

constexpr std::uint64_t kLowMask = kSecOcFreshnessTxModulo - 1;

bool frame_ok(const hal::CanFrame& f, std::uint32_t id) {
  return !f.is_error() && !f.is_remote() && !f.is_extended() && f.id() == id &&
         f.len == hal::kCanMaxDlen;
}

}  // namespace

SecOcMacInput secoc_mac_input(const hal::CanFrame& frame, std::uint64_t freshness) {
  SecOcMacInput m{};
  const std::uint32_t id = frame.id();
  for (std::size_t i = 0; i < 4; ++i)
    m[i] = static_cast<std::uint8_t>(id >> (8 * (3 - i)));
  for (std::size_t i = 0; i < kSecOcAuthenticBytes; ++i)
    m[4 + i] = frame.data[i];
  m[4 + kSecOcAuthenticBytes - 1] &= kSecOcAuthenticLastByteMask;
  for (std::size_t i = 0; i < 8; ++i)
    m[4 + kSecOcAuthenticBytes + i] = static_cast<std::uint8_t>(freshness >> (8 * (7 - i)));
  return m;
}

std::uint8_t secoc_freshness_tx(const hal::CanFrame& frame) {
  return static_cast<std::uint8_t>(frame.data[kSecOcAuthenticBytes - 1] >> 1);
}

bool SecOcSender::protect(hal::CanFrame& frame) {
  const std::uint64_t fv = next_++;
  std::uint8_t& b = frame.data[kSecOcAuthenticBytes - 1];
  b = static_cast<std::uint8_t>((b & kSecOcAuthenticLastByteMask) | ((fv & kLowMask) << 1));
  CmacTag tag;
  const bool ok = cmac_.compute(secoc_mac_input(frame, fv), tag);  // zero tag on failure
  for (std::size_t i = 0; i < kSecOcMacBytes; ++i)
    frame.data[kSecOcMacOffset + i] = tag[i];
  return ok;
}

const char* to_string(SecOcStatus s) {
  switch (s) {
    case SecOcStatus::kOk:
      return "ok";
    case SecOcStatus::kBadMac:
      return "bad_mac";
    case SecOcStatus::kReplayed:
      return "replayed";
    case SecOcStatus::kNoKey:
      return "no_key";
    case SecOcStatus::kBadFrame:
      return "bad_frame";
    case SecOcStatus::kLockedOut:
      return "locked_out";
  }
  return "?";
}

bool SecOcReceiver::mac_matches(const hal::CanFrame& frame, std::uint64_t freshness) {
  CmacTag tag;
  if (!cmac_.compute(secoc_mac_input(frame, freshness), tag)) return false;
  // Compared without an early exit, so the time taken does not tell how many bytes matched.
  std::uint8_t diff = 0;
  for (std::size_t i = 0; i < kSecOcMacBytes; ++i)
    diff = static_cast<std::uint8_t>(diff | (tag[i] ^ frame.data[kSecOcMacOffset + i]));
  return diff == 0;
}

SecOcStatus SecOcReceiver::count(SecOcStatus s) {
  switch (s) {
    case SecOcStatus::kOk:
      ++counters_.accepted;
      break;
    case SecOcStatus::kBadMac:
      ++counters_.bad_mac;
      break;
    case SecOcStatus::kReplayed:
      ++counters_.replayed;
      break;
    case SecOcStatus::kNoKey:
      ++counters_.no_key;
      break;
    case SecOcStatus::kBadFrame:
      ++counters_.bad_frame;
      break;
    case SecOcStatus::kLockedOut:
      ++counters_.locked_out;
      break;
  }
  return s;
}

SecOcStatus SecOcReceiver::verify(const hal::CanFrame& frame) {
  if (!frame_ok(frame, can_id_)) return count(SecOcStatus::kBadFrame);
  if (!cmac_.keyed()) return count(SecOcStatus::kNoKey);
  const std::uint64_t low = secoc_freshness_tx(frame);
  const std::uint64_t ahead = last_ == 0 ? config_.boot_window_frames : config_.window_frames;
  // The smallest value above last_ with these low bits, then one modulo step at a time:
  // frames lost for longer than one wrap of the low bits are still followed.
  std::uint64_t fv = (last_ & ~kLowMask) | low;
  if (fv <= last_) fv += kSecOcFreshnessTxModulo;
  for (; fv - last_ <= ahead; fv += kSecOcFreshnessTxModulo) {
    if (mac_matches(frame, fv)) {
      counters_.lost_frames += static_cast<std::uint32_t>(fv - last_ - 1);
      last_ = fv;
      return count(SecOcStatus::kOk);
    }
  }
  // Not new: an authentic frame sent before (replayed or delivered late) has the MAC of
  // an older value; anything else is forged or corrupted.
  std::uint64_t old = (last_ & ~kLowMask) | low;
  if (old > last_) old = old >= kSecOcFreshnessTxModulo ? old - kSecOcFreshnessTxModulo : 0;
  for (; old > 0 && last_ - old <= config_.window_frames; old -= kSecOcFreshnessTxModulo) {
    if (mac_matches(frame, old)) return count(SecOcStatus::kReplayed);
    if (old < kSecOcFreshnessTxModulo) break;
  }
  return count(SecOcStatus::kBadMac);
}

void SecOcReceiver::leak(hal::TimeNs now_ns) {
  const hal::TimeNs period = config_.failure_leak_ns > 0 ? config_.failure_leak_ns : 1;
  if (leak_ns_ < 0 || now_ns < leak_ns_) leak_ns_ = now_ns;
  const hal::TimeNs steps = (now_ns - leak_ns_) / period;
  if (steps <= 0) return;
  leak_ns_ += steps * period;
  failures_ -= static_cast<std::uint32_t>(std::min<hal::TimeNs>(steps, failures_));
}

SecOcStatus SecOcReceiver::verify(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (config_.failure_limit == 0) return verify(frame);
  leak(now_ns);
  // Locked out: not even the MAC is computed (a flood costs no CMACs either).
  if (locked_out(now_ns) && frame_ok(frame, can_id_)) return count(SecOcStatus::kLockedOut);
  const SecOcStatus s = verify(frame);
  if (s == SecOcStatus::kBadMac) {
    if (failures_ >= config_.failure_limit) {
      lockout_until_ns_ = now_ns + config_.lockout_ns;
      ++counters_.lockouts;
    } else {
      ++failures_;
    }
  }
  return s;
}

}  // namespace parallax::can
