// The receive side of a node: classifies every incoming frame as unknown, malformed, E2E
// rejected or accepted, counts each, and keeps one E2E receiver per expected stream.
// Capacity (the number of streams) is in the type; nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/can/e2e.hpp"
#include "firmware/can/protocol.hpp"
#include "hal/can_frame.hpp"
#include "hal/clock.hpp"

namespace parallax::can {

enum class RxVerdict : std::uint8_t {
  kAccepted,
  kUnknownId,    // not a stream this node listens to (or not in the protocol)
  kBadFrame,     // error / remote / extended frame
  kWrongLength,  // DLC differs from the DBC
  kE2eRejected,  // see the E2eStatus
};

struct RxResult {
  RxVerdict verdict = RxVerdict::kUnknownId;
  E2eStatus e2e = E2eStatus::kOk;
  std::size_t stream = 0;  // index into the id list, valid unless kUnknownId / kBadFrame
};

struct InboxCounters {
  std::uint32_t accepted = 0;
  std::uint32_t unknown_id = 0;
  std::uint32_t bad_frame = 0;
  std::uint32_t wrong_length = 0;
  std::uint32_t e2e_rejected = 0;
  std::uint32_t decode_errors = 0;  // reported by the consumer (out-of-range signals)
};

template <std::size_t N>
class CanInbox {
 public:
  struct Stream {
    const MessageSpec* spec = nullptr;
    E2eReceiver e2e{E2eReceiverConfig{}};
    hal::TimeNs last_accepted_ns = -1;  // -1: never
  };

  // `ids` must all be protocol messages; an unknown one is a programming error caught by
  // the unit tests (its stream simply never accepts).
  explicit CanInbox(const std::array<std::uint32_t, N>& ids, std::uint8_t max_delta = 3) {
    for (std::size_t i = 0; i < N; ++i) {
      streams_[i].spec = find_message(ids[i]);
      const std::uint16_t data_id = streams_[i].spec != nullptr ? streams_[i].spec->e2e_data_id : 0;
      streams_[i].e2e = E2eReceiver(E2eReceiverConfig{data_id, max_delta, 2});
    }
  }

  RxResult accept(const hal::CanFrame& f, hal::TimeNs now_ns) {
    RxResult r;
    if (f.is_error() || f.is_remote() || f.is_extended()) {
      ++counters_.bad_frame;
      r.verdict = RxVerdict::kBadFrame;
      return r;
    }
    for (std::size_t i = 0; i < N; ++i) {
      Stream& s = streams_[i];
      if (s.spec == nullptr || s.spec->id != f.id()) continue;
      r.stream = i;
      if (f.len != s.spec->dlc) {
        ++counters_.wrong_length;
        r.verdict = RxVerdict::kWrongLength;
        return r;
      }
      // A message without an E2E data id (WHEEL_CMD) is authenticated by its consumer.
      r.e2e = s.spec->e2e_data_id != 0 ? s.e2e.check(f) : E2eStatus::kOk;
      if (!e2e_accepted(r.e2e)) {
        ++counters_.e2e_rejected;
        r.verdict = RxVerdict::kE2eRejected;
        return r;
      }
      s.last_accepted_ns = now_ns;
      ++counters_.accepted;
      r.verdict = RxVerdict::kAccepted;
      return r;
    }
    ++counters_.unknown_id;
    r.verdict = RxVerdict::kUnknownId;
    return r;
  }

  void note_decode_error() { ++counters_.decode_errors; }

  // True when stream `i` accepted a frame within `max_age_ns` of `now_ns`.
  [[nodiscard]] bool fresh(std::size_t i, hal::TimeNs now_ns, hal::TimeNs max_age_ns) const {
    const hal::TimeNs t = streams_[i].last_accepted_ns;
    return t >= 0 && now_ns - t <= max_age_ns;
  }

  [[nodiscard]] const InboxCounters& counters() const { return counters_; }
  [[nodiscard]] const Stream& stream(std::size_t i) const { return streams_[i]; }
  Stream& stream(std::size_t i) { return streams_[i]; }

 private:
  std::array<Stream, N> streams_{};
  InboxCounters counters_{};
};

}  // namespace parallax::can
