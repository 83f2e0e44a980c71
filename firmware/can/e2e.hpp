// End-to-end protection in the style of AUTOSAR E2E profile 1, on every safety-relevant
// frame of the Parallax bus.
//
// Frame layout (all protected messages): byte 0 = CRC, low nibble of byte 1 = alive
// counter. CRC = CRC-8/SAE-J1850 over (data id low byte, data id high byte, bytes 1..len-1),
// i.e. profile 1's "both bytes" data-id mode. The 16-bit data id comes from the DBC
// (attribute E2E_DataID) and differs per message, so a frame copied under another id fails.
//
// Differences from profile 1, on purpose: the counter uses all 16 values (0..15) rather
// than 0..14, and resynchronisation after a sequence error needs `sync_frames` frames in
// sequence (profile 1's SyncCounter) before data is accepted again.
#pragma once

#include <cstdint>

#include "hal/can_frame.hpp"

namespace parallax::can {

inline constexpr std::uint8_t kE2eCounterModulo = 16;

// Writes counter and CRC into `frame` (len must be >= 2).
void e2e_protect(hal::CanFrame& frame, std::uint16_t data_id, std::uint8_t counter);
std::uint8_t e2e_crc(const hal::CanFrame& frame, std::uint16_t data_id);

// Sender side: owns the counter of one message stream.
class E2eSender {
 public:
  explicit E2eSender(std::uint16_t data_id) : data_id_(data_id) {}
  void protect(hal::CanFrame& frame) {
    e2e_protect(frame, data_id_, counter_);
    counter_ = static_cast<std::uint8_t>((counter_ + 1U) % kE2eCounterModulo);
  }
  [[nodiscard]] std::uint8_t next_counter() const { return counter_; }

 private:
  std::uint16_t data_id_;
  std::uint8_t counter_ = 0;
};

enum class E2eStatus : std::uint8_t {
  kOk,             // CRC good, counter advanced by exactly one
  kOkSomeLost,     // CRC good, counter advanced by 2..max_delta (frames lost, data usable)
  kInitial,        // first frame after start or after resync completed: accepted
  kWrongCrc,       // rejected
  kRepeated,       // rejected: same counter as the last accepted frame
  kWrongSequence,  // rejected: counter jumped by more than max_delta
  kSyncing,        // rejected: in sequence again but not yet for sync_frames frames
  kBadLength,      // rejected: frame too short to carry CRC and counter
};

const char* to_string(E2eStatus s);
[[nodiscard]] constexpr bool e2e_accepted(E2eStatus s) {
  return s == E2eStatus::kOk || s == E2eStatus::kOkSomeLost || s == E2eStatus::kInitial;
}

struct E2eCounters {
  std::uint32_t ok = 0;
  std::uint32_t lost_frames = 0;  // sum of gaps seen in accepted or resyncing frames
  std::uint32_t wrong_crc = 0;
  std::uint32_t repeated = 0;
  std::uint32_t wrong_sequence = 0;
  std::uint32_t syncing = 0;
  std::uint32_t bad_length = 0;
  [[nodiscard]] std::uint32_t rejected() const {
    return wrong_crc + repeated + wrong_sequence + syncing + bad_length;
  }
};

struct E2eReceiverConfig {
  std::uint16_t data_id = 0;
  std::uint8_t max_delta = 3;    // largest counter step still accepted (2 lost frames)
  std::uint8_t sync_frames = 2;  // in-sequence frames needed after a sequence error
};

// Receiver side: checks one message stream.
class E2eReceiver {
 public:
  explicit E2eReceiver(E2eReceiverConfig config) : config_(config) {}

  E2eStatus check(const hal::CanFrame& frame);

  // Forget the sequence (after a feedback timeout): the next good frame is kInitial.
  void reset() { state_ = State::kWaitFirst; }

  [[nodiscard]] const E2eCounters& counters() const { return counters_; }
  [[nodiscard]] const E2eReceiverConfig& config() const { return config_; }

 private:
  enum class State : std::uint8_t { kWaitFirst, kRunning, kResync };
  E2eReceiverConfig config_;
  State state_ = State::kWaitFirst;
  std::uint8_t last_counter_ = 0;
  std::uint8_t sync_left_ = 0;
  E2eCounters counters_{};
};

}  // namespace parallax::can
