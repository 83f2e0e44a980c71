#include "firmware/can/e2e.hpp"

#include <span>

#include "firmware/can/crc8.hpp"

namespace parallax::can {

std::uint8_t e2e_crc(const hal::CanFrame& frame, std::uint16_t data_id) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                    static_cast<std::uint8_t>(data_id >> 8U)};
  std::uint8_t crc = crc8_update(kCrc8Init, id_bytes);
  const std::size_t len = frame.len > hal::kCanMaxDlen ? hal::kCanMaxDlen : frame.len;
  if (len > 1) crc = crc8_update(crc, std::span(frame.data).subspan(1, len - 1));
  return crc8_final(crc);
}

void e2e_protect(hal::CanFrame& frame, std::uint16_t data_id, std::uint8_t counter) {
  frame.data[1] = static_cast<std::uint8_t>((frame.data[1] & 0xF0U) | (counter & 0x0FU));
  frame.data[0] = e2e_crc(frame, data_id);
}

E2eStatus E2eReceiver::check(const hal::CanFrame& frame) {
  if (frame.len < 2 || frame.len > hal::kCanMaxDlen) {
    ++counters_.bad_length;
    return E2eStatus::kBadLength;
  }
  if (frame.data[0] != e2e_crc(frame, config_.data_id)) {
    ++counters_.wrong_crc;
    return E2eStatus::kWrongCrc;
  }
  const std::uint8_t counter = frame.data[1] & 0x0FU;
  const auto delta =
      static_cast<std::uint8_t>((counter + kE2eCounterModulo - last_counter_) % kE2eCounterModulo);
  switch (state_) {
    case State::kWaitFirst:
      state_ = State::kRunning;
      last_counter_ = counter;
      ++counters_.ok;
      return E2eStatus::kInitial;
    case State::kRunning:
      if (delta == 0) {
        ++counters_.repeated;
        return E2eStatus::kRepeated;
      }
      last_counter_ = counter;
      if (delta > config_.max_delta) {
        ++counters_.wrong_sequence;
        state_ = config_.sync_frames > 0 ? State::kResync : State::kRunning;
        sync_left_ = config_.sync_frames;
        return E2eStatus::kWrongSequence;
      }
      ++counters_.ok;
      counters_.lost_frames += delta - 1U;
      return delta == 1 ? E2eStatus::kOk : E2eStatus::kOkSomeLost;
    case State::kResync:
      if (delta == 0) {
        ++counters_.repeated;
        return E2eStatus::kRepeated;
      }
      last_counter_ = counter;
      if (delta > config_.max_delta) {  // still jumping: start the resync over
        ++counters_.wrong_sequence;
        sync_left_ = config_.sync_frames;
        return E2eStatus::kWrongSequence;
      }
      counters_.lost_frames += delta - 1U;
      if (--sync_left_ == 0) {
        state_ = State::kRunning;
        ++counters_.ok;
        return E2eStatus::kInitial;
      }
      ++counters_.syncing;
      return E2eStatus::kSyncing;
  }
  return E2eStatus::kWrongSequence;
}

const char* to_string(E2eStatus s) {
  switch (s) {
    case E2eStatus::kOk:
      return "ok";
    case E2eStatus::kOkSomeLost:
      return "ok-some-lost";
    case E2eStatus::kInitial:
      return "initial";
    case E2eStatus::kWrongCrc:
      return "wrong-crc";
    case E2eStatus::kRepeated:
      return "repeated";
    case E2eStatus::kWrongSequence:
      return "wrong-sequence";
    case E2eStatus::kSyncing:
      return "syncing";
    case E2eStatus::kBadLength:
      return "bad-length";
  }
  return "?";
}

}  // namespace parallax::can
