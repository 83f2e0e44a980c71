#include <gtest/gtest.h>

#include "firmware/can/e2e.hpp"

namespace parallax::can {
namespace {

constexpr std::uint16_t kId = 0x0B00;

hal::CanFrame payload(std::uint8_t seed) {
  hal::CanFrame f;
  f.can_id = 0x100;
  f.len = 8;
  for (std::uint8_t i = 0; i < 8; ++i)
    f.data[i] = static_cast<std::uint8_t>(seed + 17 * i);
  return f;
}

TEST(E2e, ProtectedFrameIsAccepted) {
  E2eSender tx(kId);
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  tx.protect(f);
  EXPECT_EQ(rx.check(f), E2eStatus::kInitial);
  for (int i = 0; i < 40; ++i) {  // wraps the 4-bit counter twice
    f = payload(static_cast<std::uint8_t>(i));
    tx.protect(f);
    EXPECT_EQ(rx.check(f), E2eStatus::kOk) << i;
  }
  EXPECT_EQ(rx.counters().ok, 41U);
  EXPECT_EQ(rx.counters().rejected(), 0U);
}

TEST(E2e, CrcCoversDataIdAndUpperNibbleOfCounterByte) {
  hal::CanFrame f = payload(3);
  e2e_protect(f, kId, 5);
  EXPECT_EQ(f.data[1] & 0x0F, 5);
  EXPECT_NE(e2e_crc(f, kId), e2e_crc(f, kId + 1));  // a frame under another id fails
  hal::CanFrame g = f;
  g.data[1] ^= 0x10;  // flag bits in the counter byte are protected
  EXPECT_NE(e2e_crc(g, kId), f.data[0]);
}

TEST(E2e, RejectsEveryFlippedBitAndCountsIt) {
  E2eSender tx(kId);
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(7);
  tx.protect(f);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  std::uint32_t flips = 0;
  for (unsigned bit = 0; bit < 64; ++bit) {
    hal::CanFrame g = payload(8);
    tx.protect(g);
    g.data[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_EQ(rx.check(g), E2eStatus::kWrongCrc) << "bit " << bit;
    ++flips;
  }
  EXPECT_EQ(rx.counters().wrong_crc, flips);
}

TEST(E2e, RejectsRepeatedCounter) {
  E2eSender tx(kId);
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  tx.protect(f);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  EXPECT_EQ(rx.check(f), E2eStatus::kRepeated);
  EXPECT_EQ(rx.check(f), E2eStatus::kRepeated);
  EXPECT_EQ(rx.counters().repeated, 2U);
  hal::CanFrame g = payload(2);
  tx.protect(g);
  EXPECT_EQ(rx.check(g), E2eStatus::kOk);
}

TEST(E2e, AcceptsSmallGapsAndCountsLostFrames) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  e2e_protect(f, kId, 14);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  e2e_protect(f, kId, 1);  // 14 -> 1 across the wrap: delta 3, two lost
  EXPECT_EQ(rx.check(f), E2eStatus::kOkSomeLost);
  EXPECT_EQ(rx.counters().lost_frames, 2U);
}

TEST(E2e, RejectsJumpBeyondMaxDeltaThenResynchronises) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  e2e_protect(f, kId, 0);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  e2e_protect(f, kId, 5);  // delta 5 > 3
  EXPECT_EQ(rx.check(f), E2eStatus::kWrongSequence);
  e2e_protect(f, kId, 6);
  EXPECT_EQ(rx.check(f), E2eStatus::kSyncing);
  e2e_protect(f, kId, 7);
  EXPECT_EQ(rx.check(f), E2eStatus::kInitial);
  e2e_protect(f, kId, 8);
  EXPECT_EQ(rx.check(f), E2eStatus::kOk);
  EXPECT_EQ(rx.counters().wrong_sequence, 1U);
  EXPECT_EQ(rx.counters().syncing, 1U);
}

// A second jump while resynchronising starts the resync over: the frames in sequence
// before it do not count towards sync_frames.
TEST(E2e, ASecondJumpDuringResyncStartsItOver) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  const auto check = [&](std::uint8_t counter) {
    e2e_protect(f, kId, counter);
    return rx.check(f);
  };
  ASSERT_EQ(check(0), E2eStatus::kInitial);
  EXPECT_EQ(check(5), E2eStatus::kWrongSequence);
  EXPECT_EQ(check(6), E2eStatus::kSyncing);  // one of the two in-sequence frames
  EXPECT_EQ(check(12), E2eStatus::kWrongSequence);
  EXPECT_EQ(check(13), E2eStatus::kSyncing);  // again two needed
  EXPECT_EQ(check(14), E2eStatus::kInitial);
  EXPECT_EQ(check(15), E2eStatus::kOk);
  EXPECT_EQ(rx.counters().wrong_sequence, 2U);
  EXPECT_EQ(rx.counters().syncing, 2U);
}

// A repeated counter during resync is rejected and does not count as a frame in sequence.
TEST(E2e, ARepeatedCounterDuringResyncIsRejectedAndDoesNotCount) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  const auto check = [&](std::uint8_t counter) {
    e2e_protect(f, kId, counter);
    return rx.check(f);
  };
  ASSERT_EQ(check(0), E2eStatus::kInitial);
  EXPECT_EQ(check(5), E2eStatus::kWrongSequence);
  EXPECT_EQ(check(6), E2eStatus::kSyncing);
  EXPECT_EQ(check(6), E2eStatus::kRepeated);
  EXPECT_EQ(check(6), E2eStatus::kRepeated);
  EXPECT_EQ(check(7), E2eStatus::kInitial);  // the second in-sequence frame, not the fourth
  EXPECT_EQ(rx.counters().repeated, 2U);
  EXPECT_EQ(rx.counters().syncing, 1U);
}

// max_delta is the largest step accepted; one more is a sequence error, and its gap is
// not counted as lost frames (they may never have existed).
TEST(E2e, AGapOfExactlyMaxDeltaPlusOneIsASequenceError) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  e2e_protect(f, kId, 14);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  e2e_protect(f, kId, 2);  // 14 -> 2 across the wrap: delta 4 = max_delta + 1
  EXPECT_EQ(rx.check(f), E2eStatus::kWrongSequence);
  EXPECT_EQ(rx.counters().wrong_sequence, 1U);
  EXPECT_EQ(rx.counters().lost_frames, 0U);
}

// sync_frames = 0: no resynchronisation phase; the jumping frame is rejected, and the next
// frame in sequence with it is accepted at once.
TEST(E2e, WithSyncFramesZeroTheFrameAfterAJumpIsAcceptedAtOnce) {
  E2eReceiver rx({kId, 3, 0});
  hal::CanFrame f = payload(1);
  const auto check = [&](std::uint8_t counter) {
    e2e_protect(f, kId, counter);
    return rx.check(f);
  };
  ASSERT_EQ(check(0), E2eStatus::kInitial);
  EXPECT_EQ(check(5), E2eStatus::kWrongSequence);
  EXPECT_EQ(check(6), E2eStatus::kOk);
  EXPECT_EQ(check(7), E2eStatus::kOk);
  EXPECT_EQ(rx.counters().syncing, 0U);
}

TEST(E2e, RejectsShortFrames) {
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f;
  f.can_id = 0x100;
  f.len = 1;
  EXPECT_EQ(rx.check(f), E2eStatus::kBadLength);
  f.len = 9;
  EXPECT_EQ(rx.check(f), E2eStatus::kBadLength);
  EXPECT_EQ(rx.counters().bad_length, 2U);
}

TEST(E2e, ResetMakesNextFrameInitial) {
  E2eSender tx(kId);
  E2eReceiver rx({kId, 3, 2});
  hal::CanFrame f = payload(1);
  tx.protect(f);
  ASSERT_EQ(rx.check(f), E2eStatus::kInitial);
  rx.reset();
  for (int i = 0; i < 7; ++i)
    tx.protect(f);  // a long silence
  EXPECT_EQ(rx.check(f), E2eStatus::kInitial);
}

}  // namespace
}  // namespace parallax::can
