// Authenticated WHEEL_CMD in the manner of AUTOSAR SecOC (see SECOC.md for the layout, the
// freshness rules and what this does not protect against).
//
// Secured frame (8 bytes): the authentic part (wheel speeds + enable, bits 0..32), the low
// kSecOcFreshnessTxBits of a 64-bit freshness value, and the first kSecOcMacBytes of
// AES-128-CMAC(key, CAN id (4 bytes, big-endian) | authentic part (5 bytes, freshness
// bits zeroed) | full freshness value (8 bytes, big-endian)).
//
// The sender counts up from 1; the receiver rebuilds the full value from the low bits and
// its own last accepted value and accepts only a strictly newer one inside a window.
//
// Freshness synchronisation (SECOC.md, "Trips and synchronisation"): a sender started with
// start_trip(T) counts from T << kSecOcTripShift (T from non-volatile storage, one more
// per start) and sends a SECOC_SYNC frame whenever its next value is a multiple of
// kSecOcFreshnessTxModulo (every 128th value): the value's bits above the low 7, with a
// MAC over the full value. A receiver configured with require_sync accepts no command
// before an authentic sync, and takes any authentic sync newer than its last value (a
// restarted sender's higher trip) as its new last value. A stream without syncs (OP_RESET,
// operator node → firmware) is bound to the firmware's trip instead: its sender
// (SecOcTripFollower) learns the trip from the firmware's syncs, and the firmware's receiver
// (bind_trip) accepts only values of its own trip. Nothing here allocates after set_key().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/can/cmac.hpp"
#include "hal/can_frame.hpp"
#include "hal/clock.hpp"

namespace parallax::can {

using SecOcKey = CmacKey;

inline constexpr unsigned kSecOcFreshnessTxBits = 7;  // WheelCmd_Freshness
inline constexpr std::uint64_t kSecOcFreshnessTxModulo = std::uint64_t{1} << kSecOcFreshnessTxBits;
inline constexpr std::size_t kSecOcMacBytes = 3;        // WheelCmd_MAC: 24 bits
inline constexpr std::size_t kSecOcAuthenticBytes = 5;  // bytes 0..4, byte 4 masked below
inline constexpr std::uint8_t kSecOcAuthenticLastByteMask = 0x01;  // WheelCmd_Enable
inline constexpr std::size_t kSecOcMacOffset = 5;                  // bytes 5..7
// id (4) + authentic part (5) + freshness (8): the data the MAC covers.
inline constexpr std::size_t kSecOcMacInputBytes = 4 + kSecOcAuthenticBytes + 8;

// Freshness value of a trip: trip << kSecOcTripShift | frame count (< 2^30 per trip: 124
// days at 100 Hz). Trips 1 .. 2^17 - 1 keep every value below 2^47, so a sync frame's 40
// bits carry it whole.
inline constexpr unsigned kSecOcTripShift = 30;
inline constexpr std::uint32_t kSecOcMaxTrip = (std::uint32_t{1} << 17) - 1;
inline constexpr std::size_t kSecOcSyncValueBytes = 5;  // SecOcSync_Freshness: value >> 7
constexpr std::uint64_t secoc_trip_start(std::uint32_t trip) {
  return std::uint64_t{trip} << kSecOcTripShift;
}
constexpr std::uint32_t secoc_trip_of(std::uint64_t freshness) {
  return static_cast<std::uint32_t>(freshness >> kSecOcTripShift);
}

using SecOcMacInput = std::array<std::uint8_t, kSecOcMacInputBytes>;
SecOcMacInput secoc_mac_input(const hal::CanFrame& frame, std::uint64_t freshness);
// The low freshness bits carried by a secured frame.
std::uint8_t secoc_freshness_tx(const hal::CanFrame& frame);

// Sender side: owns the freshness counter of the WHEEL_CMD stream.
class SecOcSender {
 public:
  explicit SecOcSender(std::uint64_t first_freshness = 1) : next_(first_freshness) {}
  bool set_key(const SecOcKey& key) { return cmac_.set_key(key); }
  [[nodiscard]] bool keyed() const { return cmac_.keyed(); }

  // Init: counts from secoc_trip_start(trip) and sends sync frames (sync_due). trip must
  // be 1 .. kSecOcMaxTrip and higher than any earlier start's (the caller keeps it in
  // non-volatile storage); false (and nothing changed) otherwise.
  bool start_trip(std::uint32_t trip);
  [[nodiscard]] std::uint32_t trip() const { return trip_; }  // 0: no trip (no syncs)

  // Writes the freshness bits and the MAC into an encoded WHEEL_CMD and advances the
  // counter. Unkeyed (or mbed TLS failed), or past the end of the trip's values: the MAC is
  // left zero, which no receiver accepts, and false is returned for the caller to count.
  bool protect(hal::CanFrame& frame);
  // True when the next value is a sync's (a trip's first, then every 128th): send
  // make_sync()'s frame before the next protect().
  [[nodiscard]] bool sync_due() const;
  // The SECOC_SYNC frame for the next value, which it uses up. False as for protect().
  bool make_sync(hal::CanFrame& frame);
  [[nodiscard]] std::uint64_t next_freshness() const { return next_; }
  // The next value protect() uses (a sender without a trip: SecOcTripFollower below).
  void set_next_freshness(std::uint64_t fv) { next_ = fv; }

 private:
  bool in_trip(std::uint64_t fv) const;

  Cmac cmac_;
  std::uint64_t next_;
  std::uint32_t trip_ = 0;
};

// The value a SECOC_SYNC frame announces (its 40 bits << 7).
std::uint64_t secoc_sync_freshness(const hal::CanFrame& frame);

enum class SecOcStatus : std::uint8_t {
  kOk,         // MAC right for a freshness value newer than the last accepted one
  kBadMac,     // no freshness value in the window makes the MAC right: forged or corrupted
  kReplayed,   // the MAC is right for an already-used (older) freshness value
  kNoKey,      // this receiver has no key: every command is refused
  kBadFrame,   // not a data frame of the secured id and length
  kLockedOut,  // refused unchecked: too many bad MACs recently (attempt limiting)
  kNotSynced,  // refused unchecked: no authentic sync yet (require_sync)
};
const char* to_string(SecOcStatus s);

struct SecOcCounters {
  std::uint32_t accepted = 0;
  std::uint32_t lost_frames = 0;  // freshness values skipped between accepted frames
  std::uint32_t bad_mac = 0;
  std::uint32_t replayed = 0;
  std::uint32_t no_key = 0;
  std::uint32_t bad_frame = 0;
  std::uint32_t locked_out = 0;  // frames refused unchecked during a lockout
  std::uint32_t lockouts = 0;    // lockouts begun
  std::uint32_t syncs = 0;       // sync frames accepted (bad or old ones count above)
  // Commands refused while waiting for the first sync (require_sync): what a restarted
  // receiver refuses until the sender's next sync, expected, not counted as rejected.
  std::uint32_t not_synced = 0;
  [[nodiscard]] std::uint32_t rejected() const {
    return bad_mac + replayed + no_key + bad_frame + locked_out;
  }
};

struct SecOcReceiverConfig {
  // Largest step of the freshness value still accepted (frames lost in between), and how
  // far back a MAC is tried to tell a replay from a forgery. 1024 = 10.24 s at 100 Hz.
  std::uint32_t window_frames = 1024;
  // Before the first accepted frame: how far ahead of 0 the sender may already be (a
  // controller that boots while the firmware runs). 16384 = 164 s at 100 Hz.
  std::uint32_t boot_window_frames = 16384;
  // Attempt limiting (timed verify() only; SECOC.md, "Forgery rate"): bad MACs fill a leaky
  // bucket, one leaks out per failure_leak_ns; a bad MAC that finds more than failure_limit
  // in it starts a lockout of lockout_ns during which every frame is refused unchecked
  // (kLockedOut). Sustained, a forger gets about one guess per failure_leak_ns (10/s)
  // instead of the bus rate (~4000 frames/s); genuine traffic never fills it (corruption
  // below 10 frames/s). failure_limit 0 turns limiting off.
  std::uint32_t failure_limit = 16;
  hal::TimeNs failure_leak_ns = 100 * hal::kNsPerMs;
  hal::TimeNs lockout_ns = hal::kNsPerS;
  // During a lockout one SECOC_SYNC per this interval is still checked (one CMAC each): a
  // receiver that lost more than the window refuses the sender's commands as bad MACs and
  // locks itself out, and only a sync can bring it back. A forger flooding syncs gets at
  // most one guess per interval at 2^-24 each.
  hal::TimeNs lockout_sync_check_ns = 500 * hal::kNsPerMs;
  // Accept commands only after an authentic sync (then boot_window_frames is unused): a
  // restarted receiver cannot be walked through a recorded session from value 0.
  bool require_sync = false;
  // Syncs below this value are refused as replays (kReplayed): one more than the last sync
  // this receiver accepted before it restarted, kept in its non-volatile storage (0: none
  // kept; then a recorded earlier sync is taken until the sender's next one).
  std::uint64_t sync_floor = 0;
};

// Receiver side: keeps its own freshness (the last accepted value) for one stream.
class SecOcReceiver {
 public:
  explicit SecOcReceiver(std::uint32_t can_id, SecOcReceiverConfig config = {})
      : can_id_(can_id), config_(config) {}
  bool set_key(const SecOcKey& key) { return cmac_.set_key(key); }
  [[nodiscard]] bool keyed() const { return cmac_.keyed(); }

  // Verifies one received frame at now_ns (never decreasing), with attempt limiting.
  SecOcStatus verify(const hal::CanFrame& frame, hal::TimeNs now_ns);
  // The same without a clock and without attempt limiting (offline decoding, tests).
  SecOcStatus verify(const hal::CanFrame& frame);
  // A SECOC_SYNC frame, the same ways. kOk: authentic and newer than the last value, which
  // it becomes (a higher trip resets the window there); kReplayed: authentic but not newer
  // (or below the floor); kBadMac: forged or corrupted (attempt limiting counts it).
  SecOcStatus verify_sync(const hal::CanFrame& frame, hal::TimeNs now_ns);
  SecOcStatus verify_sync(const hal::CanFrame& frame);
  [[nodiscard]] bool synced() const { return synced_; }
  // The value of the last accepted sync (0: none); its trip is what a receiver persists.
  [[nodiscard]] std::uint64_t last_sync_freshness() const { return last_sync_; }

  // Init, for a stream without syncs whose sender numbers its frames within the trip of
  // this receiver's own node (the firmware's OP_RESET receiver; SECOC.md, "OP_RESET
  // freshness"): accepts only values of `trip` above its first, counting from that first
  // (the window, not the boot window, applies), and looks for replays no further back. A
  // frame recorded in an earlier run carries an earlier trip's value: never accepted.
  // False (nothing changed) for trip 0 or above kSecOcMaxTrip.
  bool bind_trip(std::uint32_t trip);
  [[nodiscard]] std::uint32_t bound_trip() const { return bound_trip_; }  // 0: none

  [[nodiscard]] std::uint64_t last_freshness() const { return last_; }
  [[nodiscard]] bool locked_out(hal::TimeNs now_ns) const { return now_ns < lockout_until_ns_; }
  [[nodiscard]] const SecOcCounters& counters() const { return counters_; }

 private:
  bool mac_matches(const hal::CanFrame& frame, std::uint64_t freshness);
  SecOcStatus count(SecOcStatus s);
  void leak(hal::TimeNs now_ns);
  SecOcStatus limited(SecOcStatus s, hal::TimeNs now_ns);

  std::uint32_t can_id_;
  SecOcReceiverConfig config_;
  Cmac cmac_;
  std::uint64_t last_ = 0;  // 0: nothing accepted yet (the sender starts at 1)
  std::uint64_t last_sync_ = 0;
  // bind_trip: values at or below floor_ or at or above end_ are never tried.
  std::uint32_t bound_trip_ = 0;
  std::uint64_t floor_ = 0;
  std::uint64_t end_ = ~std::uint64_t{0};
  bool synced_ = false;
  SecOcCounters counters_{};
  std::uint32_t failures_ = 0;  // the attempt-limiting bucket
  hal::TimeNs leak_ns_ = -1;    // time of the last leak step (-1: no timed verify yet)
  hal::TimeNs lockout_until_ns_ = -1;
  hal::TimeNs next_locked_sync_check_ns_ = -1;  // lockout_sync_check_ns
};

// The operator node's side of OP_RESET (SECOC.md, "OP_RESET freshness"): its values are
// trip << 30 | m in the firmware's current trip T, learnt from the firmware's authentic
// SECOC_SYNC frames (the newest heard; a forged or older one is refused), m = 1, 2, ...
// within T. So the firmware, whose OP_RESET receiver is bound to its own trip, refuses
// every frame recorded in an earlier run of its own, and needs nothing kept for it.
class SecOcTripFollower {
 public:
  SecOcTripFollower();
  bool set_key(const SecOcKey& key) {
    const bool rx = sync_.set_key(key);
    return sender_.set_key(key) && rx;
  }
  [[nodiscard]] bool keyed() const { return sender_.keyed(); }
  // A frame heard on the bus at now_ns (never decreasing): an authentic SECOC_SYNC newer than
  // any heard before gives the firmware's trip. True when that trip changed.
  bool hear(const hal::CanFrame& frame, hal::TimeNs now_ns);
  [[nodiscard]] std::uint32_t trip() const { return trip_; }  // 0: no authentic sync yet
  // The last value used (a counter kept across runs): the next one follows it if it is of
  // the current trip; otherwise the trip's first value + 1 is next. Call after hear().
  void resume_after(std::uint64_t last);
  // Writes the freshness bits and the MAC into an encoded frame with the next value of the
  // current trip. False (zero MAC, refused) without a trip or a key.
  bool protect(hal::CanFrame& frame);
  // The value the next protect() uses (0: no trip yet).
  [[nodiscard]] std::uint64_t next_freshness() const {
    return trip_ == 0 ? 0 : sender_.next_freshness();
  }
  [[nodiscard]] const SecOcCounters& sync_counters() const { return sync_.counters(); }

 private:
  SecOcReceiver sync_;  // verify_sync only: the firmware's syncs
  SecOcSender sender_;
  std::uint32_t trip_ = 0;
};

}  // namespace parallax::can
