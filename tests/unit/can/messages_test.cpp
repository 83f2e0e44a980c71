// The typed codec: round trips of every message, scaling on the wire, DLC/id/range
// rejection, and the inbox's classification and counters.
#include <gtest/gtest.h>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/messages.hpp"

namespace parallax::can {
namespace {

TEST(Codec, WheelCommandRoundTripAndWireScaling) {
  WheelCommand c{1.25, -0.5, true};
  hal::CanFrame f = encode(c);
  EXPECT_EQ(f.can_id, ids::kWheelCmd);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[0] | (f.data[1] << 8), 1250);
  EXPECT_EQ(static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8)), -500);
  EXPECT_EQ(f.data[4], 0x01);  // Enable at bit 32; freshness and MAC come from SecOcSender
  EXPECT_EQ(f.data[5] | f.data[6] | f.data[7], 0);
  WheelCommand out;
  ASSERT_EQ(decode(f, out), DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(out.left_omega_rad_s, 1.25);
  EXPECT_DOUBLE_EQ(out.right_omega_rad_s, -0.5);
  EXPECT_TRUE(out.enable);
}

TEST(Codec, WheelCommandClampsAndReports) {
  bool clamped = false;
  hal::CanFrame f = encode(WheelCommand{99.0, 0.0, true}, &clamped);
  EXPECT_TRUE(clamped);
  WheelCommand out;
  ASSERT_EQ(decode(f, out), DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(out.left_omega_rad_s, 30.0);
}

TEST(Codec, FeedbackRoundTripBothWheels) {
  for (const Wheel w : {Wheel::kLeft, Wheel::kRight}) {
    WheelFeedback fb;
    fb.encoder_ticks = -2000000123;
    fb.omega_rad_s = 12.345;
    fb.faults.command_timeout = true;
    fb.faults.encoder = true;
    hal::CanFrame f = encode(fb, w);
    EXPECT_EQ(f.can_id, feedback_id(w));
    WheelFeedback out;
    ASSERT_EQ(decode(f, w, out), DecodeStatus::kOk);
    EXPECT_EQ(out.encoder_ticks, fb.encoder_ticks);
    EXPECT_NEAR(out.omega_rad_s, 12.345, 1e-9);
    EXPECT_TRUE(out.faults.command_timeout);
    EXPECT_FALSE(out.faults.e2e_error);
    EXPECT_FALSE(out.faults.stall);
    EXPECT_TRUE(out.faults.encoder);
    // The other wheel's decoder refuses it.
    const Wheel other = w == Wheel::kLeft ? Wheel::kRight : Wheel::kLeft;
    EXPECT_EQ(decode(f, other, out), DecodeStatus::kWrongId);
  }
}

TEST(Codec, HeartbeatAndEStopRoundTrip) {
  McHeartbeat hb{McState::kBraking, 7, 3, 65000};
  McHeartbeat hb_out;
  ASSERT_EQ(decode(encode(hb, Wheel::kRight), Wheel::kRight, hb_out), DecodeStatus::kOk);
  EXPECT_EQ(hb_out.state, McState::kBraking);
  EXPECT_EQ(hb_out.e2e_errors, 7);
  EXPECT_EQ(hb_out.command_timeouts, 3);
  EXPECT_EQ(hb_out.uptime_s, 65000);
  EStop e{true, EStopReason::kCollision, 9};
  hal::CanFrame f = encode(e);
  EXPECT_EQ(f.len, 4);
  EStop e_out;
  ASSERT_EQ(decode(f, e_out), DecodeStatus::kOk);
  EXPECT_TRUE(e_out.latch);
  EXPECT_EQ(e_out.reason, EStopReason::kCollision);
  EXPECT_EQ(e_out.source_node, 9);
}

TEST(Codec, RejectsWrongLengthIdAndKind) {
  hal::CanFrame f = encode(WheelCommand{1, 1, true});
  WheelCommand out;
  f.len = 7;
  EXPECT_EQ(decode(f, out), DecodeStatus::kWrongLength);
  f.len = 8;
  f.can_id = 0x101;
  EXPECT_EQ(decode(f, out), DecodeStatus::kWrongId);
  f.can_id = ids::kWheelCmd | hal::kCanEffFlag;
  EXPECT_EQ(decode(f, out), DecodeStatus::kBadFrame);
  f.can_id = ids::kWheelCmd | hal::kCanRtrFlag;
  EXPECT_EQ(decode(f, out), DecodeStatus::kBadFrame);
}

TEST(Codec, RejectsOutOfRangeSignalOnTheWire) {
  hal::CanFrame f = encode(WheelCommand{0, 0, true});
  f.data[2] = 0x30;  // 0x7530 = 30000 -> 30.000 ok
  f.data[3] = 0x75;
  WheelCommand out;
  EXPECT_EQ(decode(f, out), DecodeStatus::kOk);
  f.data[2] = 0x31;  // 30.001 rad/s: outside [-30, 30]
  EXPECT_EQ(decode(f, out), DecodeStatus::kOutOfRange);
  McHeartbeat hb;
  hal::CanFrame h = encode(McHeartbeat{}, Wheel::kLeft);
  h.data[1] = static_cast<std::uint8_t>(h.data[1] | 0xF0);  // state 15 is not defined
  EXPECT_EQ(decode(h, Wheel::kLeft, hb), DecodeStatus::kOutOfRange);
}

TEST(Inbox, ClassifiesAndCountsEveryRejection) {
  CanInbox<2> inbox({ids::kWheelFbLeft, ids::kWheelFbRight});
  E2eSender tx(e2e_data_id(ids::kWheelFbLeft));
  hal::CanFrame f = encode(WheelFeedback{}, Wheel::kLeft);
  tx.protect(f);
  EXPECT_EQ(inbox.accept(f, 0).verdict, RxVerdict::kAccepted);
  // repeated counter
  RxResult r = inbox.accept(f, 1);
  EXPECT_EQ(r.verdict, RxVerdict::kE2eRejected);
  EXPECT_EQ(r.e2e, E2eStatus::kRepeated);
  // flipped bit
  hal::CanFrame g = encode(WheelFeedback{}, Wheel::kLeft);
  tx.protect(g);
  g.data[5] ^= 0x04;
  r = inbox.accept(g, 2);
  EXPECT_EQ(r.e2e, E2eStatus::kWrongCrc);
  // unknown id, protocol message not listened to, wrong length, error frame
  hal::CanFrame u;
  u.can_id = 0x123;
  u.len = 8;
  EXPECT_EQ(inbox.accept(u, 3).verdict, RxVerdict::kUnknownId);
  EXPECT_EQ(inbox.accept(encode(WheelCommand{}), 3).verdict, RxVerdict::kUnknownId);
  hal::CanFrame s = encode(WheelFeedback{}, Wheel::kRight);
  s.len = 6;
  EXPECT_EQ(inbox.accept(s, 4).verdict, RxVerdict::kWrongLength);
  hal::CanFrame e;
  e.can_id = hal::kCanErrFlag | 0x40;
  EXPECT_EQ(inbox.accept(e, 5).verdict, RxVerdict::kBadFrame);
  const auto& c = inbox.counters();
  EXPECT_EQ(c.accepted, 1U);
  EXPECT_EQ(c.e2e_rejected, 2U);
  EXPECT_EQ(c.unknown_id, 2U);
  EXPECT_EQ(c.wrong_length, 1U);
  EXPECT_EQ(c.bad_frame, 1U);
}

TEST(Inbox, FreshnessFollowsLastAcceptedFrame) {
  CanInbox<1> inbox({ids::kWheelFbLeft});
  EXPECT_FALSE(inbox.fresh(0, 0, 200));
  E2eSender tx(e2e_data_id(ids::kWheelFbLeft));
  hal::CanFrame f = encode(WheelFeedback{}, Wheel::kLeft);
  tx.protect(f);
  ASSERT_EQ(inbox.accept(f, 1000).verdict, RxVerdict::kAccepted);
  EXPECT_TRUE(inbox.fresh(0, 1200, 200));
  EXPECT_FALSE(inbox.fresh(0, 1201, 200));
}

}  // namespace
}  // namespace parallax::can
