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
// SECOC_SYNC: the announced value's bits 7..46 in bytes 0..4, the MAC where WHEEL_CMD has it.
static_assert(sig::kSecOcSync[0].name == "Freshness" && sig::kSecOcSync[0].start_bit == 0 &&
              sig::kSecOcSync[0].length == 8 * kSecOcSyncValueBytes);
static_assert(sig::kSecOcSync[1].name == "MAC" &&
              sig::kSecOcSync[1].start_bit == 8 * kSecOcMacOffset &&
              sig::kSecOcSync[1].length == 8 * kSecOcMacBytes);
static_assert(kSecOcSyncValueBytes == kSecOcMacOffset);
static_assert(secoc_trip_start(kSecOcMaxTrip + 1) >> kSecOcFreshnessTxBits ==
              std::uint64_t{1} << (8 * kSecOcSyncValueBytes));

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

std::uint64_t secoc_sync_freshness(const hal::CanFrame& frame) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < kSecOcSyncValueBytes; ++i)
    v |= std::uint64_t{frame.data[i]} << (8 * i);
  return v << kSecOcFreshnessTxBits;
}

bool SecOcSender::start_trip(std::uint32_t trip) {
  if (trip == 0 || trip > kSecOcMaxTrip) return false;
  trip_ = trip;
  next_ = secoc_trip_start(trip);
  return true;
}

bool SecOcSender::in_trip(std::uint64_t fv) const {
  return trip_ == 0 || secoc_trip_of(fv) == trip_;
}

bool SecOcSender::sync_due() const {
  return trip_ != 0 && (next_ & kLowMask) == 0;
}

bool SecOcSender::protect(hal::CanFrame& frame) {
  const std::uint64_t fv = next_++;
  std::uint8_t& b = frame.data[kSecOcAuthenticBytes - 1];
  b = static_cast<std::uint8_t>((b & kSecOcAuthenticLastByteMask) | ((fv & kLowMask) << 1));
  CmacTag tag{};
  // A value past the trip's end would be the next start's: never used (zero tag).
  const bool ok = in_trip(fv) && cmac_.compute(secoc_mac_input(frame, fv), tag);
  if (!ok) tag.fill(0);  // zero tag on failure
  for (std::size_t i = 0; i < kSecOcMacBytes; ++i)
    frame.data[kSecOcMacOffset + i] = tag[i];
  return ok;
}

bool SecOcSender::make_sync(hal::CanFrame& frame) {
  const std::uint64_t fv = next_++;
  frame = hal::CanFrame{};
  frame.can_id = ids::kSecOcSync;
  frame.len = hal::kCanMaxDlen;
  const std::uint64_t announced = fv >> kSecOcFreshnessTxBits;
  for (std::size_t i = 0; i < kSecOcSyncValueBytes; ++i)
    frame.data[i] = static_cast<std::uint8_t>(announced >> (8 * i));
  CmacTag tag{};
  // Only a value whose low bits are 0 can be announced whole; sync_due() says when.
  const bool ok =
      (fv & kLowMask) == 0 && in_trip(fv) && cmac_.compute(secoc_mac_input(frame, fv), tag);
  if (!ok) tag.fill(0);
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
    case SecOcStatus::kNotSynced:
      return "not_synced";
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
    case SecOcStatus::kNotSynced:
      ++counters_.not_synced;
      break;
  }
  return s;
}

SecOcStatus SecOcReceiver::verify(const hal::CanFrame& frame) {
  if (!frame_ok(frame, can_id_)) return count(SecOcStatus::kBadFrame);
  if (!cmac_.keyed()) return count(SecOcStatus::kNoKey);
  // Not synchronised: refused without a CMAC (no candidate is known to be of this trip).
  if (config_.require_sync && !synced_) return count(SecOcStatus::kNotSynced);
  const std::uint64_t low = secoc_freshness_tx(frame);
  const std::uint64_t ahead = last_ == 0 ? config_.boot_window_frames : config_.window_frames;
  // The smallest value above last_ with these low bits, then one modulo step at a time:
  // frames lost for longer than one wrap of the low bits are still followed.
  std::uint64_t fv = (last_ & ~kLowMask) | low;
  if (fv <= last_) fv += kSecOcFreshnessTxModulo;
  for (; fv - last_ <= ahead && fv < end_; fv += kSecOcFreshnessTxModulo) {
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
  for (; old > floor_ && last_ - old <= config_.window_frames; old -= kSecOcFreshnessTxModulo) {
    if (mac_matches(frame, old)) return count(SecOcStatus::kReplayed);
    if (old < kSecOcFreshnessTxModulo) break;
  }
  return count(SecOcStatus::kBadMac);
}

bool SecOcReceiver::bind_trip(std::uint32_t trip) {
  if (trip == 0 || trip > kSecOcMaxTrip) return false;
  bound_trip_ = trip;
  floor_ = secoc_trip_start(trip);
  end_ = secoc_trip_start(trip + 1);
  last_ = floor_;  // nothing of this trip accepted yet: its first value + 1 is the earliest
  return true;
}

void SecOcReceiver::leak(hal::TimeNs now_ns) {
  const hal::TimeNs period = config_.failure_leak_ns > 0 ? config_.failure_leak_ns : 1;
  if (leak_ns_ < 0 || now_ns < leak_ns_) leak_ns_ = now_ns;
  const hal::TimeNs steps = (now_ns - leak_ns_) / period;
  if (steps <= 0) return;
  leak_ns_ += steps * period;
  failures_ -= static_cast<std::uint32_t>(std::min<hal::TimeNs>(steps, failures_));
}

SecOcStatus SecOcReceiver::verify_sync(const hal::CanFrame& frame) {
  if (!frame_ok(frame, ids::kSecOcSync)) return count(SecOcStatus::kBadFrame);
  if (!cmac_.keyed()) return count(SecOcStatus::kNoKey);
  // One candidate: the frame carries the value whole (its low bits are 0).
  const std::uint64_t fv = secoc_sync_freshness(frame);
  if (!mac_matches(frame, fv)) return count(SecOcStatus::kBadMac);
  // An earlier sync (this trip's or an earlier trip's), or one of a trip this receiver
  // knows to be over: a replay.
  if (fv <= last_ || fv < config_.sync_floor) return count(SecOcStatus::kReplayed);
  last_ = fv;
  last_sync_ = fv;
  synced_ = true;
  ++counters_.syncs;
  return SecOcStatus::kOk;
}

SecOcStatus SecOcReceiver::verify_sync(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (config_.failure_limit == 0) return verify_sync(frame);
  leak(now_ns);
  if (locked_out(now_ns) && frame_ok(frame, ids::kSecOcSync)) {
    // Only a sync can bring back a receiver that lost more than the window (its sender's
    // commands fail their MACs and keep it locked out): one is checked per interval.
    if (now_ns < next_locked_sync_check_ns_) return count(SecOcStatus::kLockedOut);
    next_locked_sync_check_ns_ = now_ns + config_.lockout_sync_check_ns;
  }
  return limited(verify_sync(frame), now_ns);
}

SecOcStatus SecOcReceiver::verify(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (config_.failure_limit == 0) return verify(frame);
  leak(now_ns);
  // Locked out: not even the MAC is computed (a flood costs no CMACs either).
  if (locked_out(now_ns) && frame_ok(frame, can_id_)) return count(SecOcStatus::kLockedOut);
  return limited(verify(frame), now_ns);
}

// Attempt limiting: a bad MAC that finds the bucket full starts a lockout.
SecOcStatus SecOcReceiver::limited(SecOcStatus s, hal::TimeNs now_ns) {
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

SecOcTripFollower::SecOcTripFollower() : sync_(ids::kSecOcSync) {}

bool SecOcTripFollower::hear(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (frame.is_error() || frame.id() != ids::kSecOcSync) return false;
  if (sync_.verify_sync(frame, now_ns) != SecOcStatus::kOk) return false;
  const std::uint32_t trip = secoc_trip_of(sync_.last_sync_freshness());
  if (trip == trip_) return false;
  // A newer trip: the firmware restarted, and its receiver counts from the trip's first.
  trip_ = trip;
  sender_.set_next_freshness(secoc_trip_start(trip) + 1);
  return true;
}

void SecOcTripFollower::resume_after(std::uint64_t last) {
  if (trip_ != 0 && secoc_trip_of(last) == trip_ && last + 1 > sender_.next_freshness())
    sender_.set_next_freshness(last + 1);
}

bool SecOcTripFollower::protect(hal::CanFrame& frame) {
  if (trip_ != 0 && secoc_trip_of(sender_.next_freshness()) == trip_) return sender_.protect(frame);
  // No trip known yet, or past the trip's end (the next trip's values): a zero MAC, which no
  // receiver accepts, as an unkeyed sender's.
  for (std::size_t i = 0; i < kSecOcMacBytes; ++i)
    frame.data[kSecOcMacOffset + i] = 0;
  return false;
}

}  // namespace parallax::can
