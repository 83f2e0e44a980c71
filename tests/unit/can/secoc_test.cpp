// Authenticated WHEEL_CMD (firmware/can/SECOC.md): the CMAC against RFC 4493, the secured
// layout, and the receiver's verdicts for every way a frame can be wrong.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "firmware/core/heap_monitor.hpp"

namespace parallax::can {
namespace {

constexpr CmacKey kRfcKey{0x2b, 0x7e, 0x15, 0x16, 0x28, 0xae, 0xd2, 0xa6,
                          0xab, 0xf7, 0x15, 0x88, 0x09, 0xcf, 0x4f, 0x3c};
constexpr SecOcKey kKey{0x10, 0x32, 0x54, 0x76, 0x98, 0xba, 0xdc, 0xfe,
                        0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef};

// RFC 4493 section 4: the four examples (message = prefix of this 64-byte string).
TEST(Cmac, MatchesRfc4493TestVectors) {
  const std::vector<std::uint8_t> m = {
      0x6b, 0xc1, 0xbe, 0xe2, 0x2e, 0x40, 0x9f, 0x96, 0xe9, 0x3d, 0x7e, 0x11, 0x73,
      0x93, 0x17, 0x2a, 0xae, 0x2d, 0x8a, 0x57, 0x1e, 0x03, 0xac, 0x9c, 0x9e, 0xb7,
      0x6f, 0xac, 0x45, 0xaf, 0x8e, 0x51, 0x30, 0xc8, 0x1c, 0x46, 0xa3, 0x5c, 0xe4,
      0x11, 0xe5, 0xfb, 0xc1, 0x19, 0x1a, 0x0a, 0x52, 0xef, 0xf6, 0x9f, 0x24, 0x45,
      0xdf, 0x4f, 0x9b, 0x17, 0xad, 0x2b, 0x41, 0x7b, 0xe6, 0x6c, 0x37, 0x10};
  struct Vector {
    std::size_t len;
    CmacTag tag;
  };
  const Vector vectors[] = {
      {0,
       {0xbb, 0x1d, 0x69, 0x29, 0xe9, 0x59, 0x37, 0x28, 0x7f, 0xa3, 0x7d, 0x12, 0x9b, 0x75, 0x67,
        0x46}},
      {16,
       {0x07, 0x0a, 0x16, 0xb4, 0x6b, 0x4d, 0x41, 0x44, 0xf7, 0x9b, 0xdd, 0x9d, 0xd0, 0x4a, 0x28,
        0x7c}},
      {40,
       {0xdf, 0xa6, 0x67, 0x47, 0xde, 0x9a, 0xe6, 0x30, 0x30, 0xca, 0x32, 0x61, 0x14, 0x97, 0xc8,
        0x27}},
      {64,
       {0x51, 0xf0, 0xbe, 0xbf, 0x7e, 0x3b, 0x9d, 0x92, 0xfc, 0x49, 0x74, 0x17, 0x79, 0x36, 0x3c,
        0xfe}},
  };
  Cmac cmac;
  ASSERT_TRUE(cmac.set_key(kRfcKey));
  for (const Vector& v : vectors) {
    SCOPED_TRACE(v.len);
    CmacTag tag;
    ASSERT_TRUE(cmac.compute({m.data(), v.len}, tag));
    EXPECT_EQ(tag, v.tag);
  }
}

TEST(Cmac, UnkeyedRefusesAndComputeAllocatesNothing) {
  Cmac cmac;
  CmacTag tag;
  tag.fill(0xAA);
  const std::uint8_t msg[3] = {1, 2, 3};
  EXPECT_FALSE(cmac.compute(msg, tag));
  EXPECT_EQ(tag, CmacTag{});
  ASSERT_TRUE(cmac.set_key(kKey));
  const core::HeapRegion region;
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE(cmac.compute(msg, tag));
  EXPECT_EQ(region.allocations(), 0U);
}

class SecOc : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(tx_.set_key(kKey));
    ASSERT_TRUE(rx_.set_key(kKey));
  }
  hal::CanFrame next(double left = 1.0, double right = -1.0, bool enable = true) {
    hal::CanFrame f = encode(WheelCommand{left, right, enable});
    EXPECT_TRUE(tx_.protect(f));
    return f;
  }
  SecOcSender tx_;
  SecOcReceiver rx_{ids::kWheelCmd};
};

TEST_F(SecOc, RoundTripKeepsTheCommandAndCarriesFreshnessAndMac) {
  const hal::CanFrame f = next(1.25, -0.5, true);
  EXPECT_EQ(secoc_freshness_tx(f), 1U);  // the counter starts at 1
  WheelCommand out;
  ASSERT_EQ(decode(f, out), DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(out.left_omega_rad_s, 1.25);
  EXPECT_DOUBLE_EQ(out.right_omega_rad_s, -0.5);
  EXPECT_TRUE(out.enable);
  EXPECT_EQ(rx_.verify(f), SecOcStatus::kOk);
  EXPECT_EQ(rx_.last_freshness(), 1U);
  // Same command, next freshness: a different MAC.
  const hal::CanFrame g = next(1.25, -0.5, true);
  EXPECT_NE(f.data, g.data);
  EXPECT_EQ(rx_.verify(g), SecOcStatus::kOk);
  EXPECT_EQ(rx_.counters().accepted, 2U);
}

TEST_F(SecOc, WrongMacOrAnyChangedBitIsRefused) {
  for (std::size_t bit = 0; bit < 64; ++bit) {
    if (bit >= 33 && bit < 40) continue;  // freshness bits: see the replay tests
    hal::CanFrame f = next();
    f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
    EXPECT_EQ(rx_.verify(f), SecOcStatus::kBadMac) << "bit " << bit;
  }
  hal::CanFrame other_id = next();
  other_id.can_id = 0x101;  // the id is covered: the receiver refuses other ids outright,
  EXPECT_EQ(rx_.verify(other_id), SecOcStatus::kBadFrame);
  SecOcReceiver rx101(0x101);  // and a receiver of that id finds the MAC wrong
  ASSERT_TRUE(rx101.set_key(kKey));
  EXPECT_EQ(rx101.verify(other_id), SecOcStatus::kBadMac);
  EXPECT_EQ(rx_.counters().accepted, 0U);
  EXPECT_EQ(rx_.counters().bad_mac, 64U - 7U);
}

TEST_F(SecOc, WrongKeyIsRefusedAndNoKeyRefusesEverything) {
  SecOcSender rogue;
  SecOcKey other = kKey;
  other[15] ^= 1;
  ASSERT_TRUE(rogue.set_key(other));
  hal::CanFrame f = encode(WheelCommand{2.0, 2.0, true});
  rogue.protect(f);
  EXPECT_EQ(rx_.verify(f), SecOcStatus::kBadMac);
  SecOcReceiver unkeyed(ids::kWheelCmd);
  EXPECT_EQ(unkeyed.verify(next()), SecOcStatus::kNoKey);
  EXPECT_EQ(unkeyed.counters().no_key, 1U);
  SecOcSender unkeyed_tx;
  hal::CanFrame g = encode(WheelCommand{});
  EXPECT_FALSE(unkeyed_tx.protect(g));
  EXPECT_EQ(rx_.verify(g), SecOcStatus::kBadMac);
}

TEST_F(SecOc, ReplayedAndOldFramesAreRefusedAndCountedAsReplays) {
  const hal::CanFrame a = next();
  const hal::CanFrame b = next();
  ASSERT_EQ(rx_.verify(a), SecOcStatus::kOk);
  ASSERT_EQ(rx_.verify(b), SecOcStatus::kOk);
  EXPECT_EQ(rx_.verify(b), SecOcStatus::kReplayed);  // the same frame again
  EXPECT_EQ(rx_.verify(a), SecOcStatus::kReplayed);  // an older one
  // Much older (after several wraps of the low bits), still recognised as a replay.
  for (int i = 0; i < 500; ++i)
    ASSERT_EQ(rx_.verify(next()), SecOcStatus::kOk);
  EXPECT_EQ(rx_.verify(a), SecOcStatus::kReplayed);
  EXPECT_EQ(rx_.last_freshness(), 502U);
  EXPECT_EQ(rx_.counters().replayed, 3U);
  EXPECT_EQ(rx_.counters().bad_mac, 0U);
}

TEST_F(SecOc, ReorderedFramesKeepOnlyTheNewest) {
  const hal::CanFrame a = next(0.1);
  const hal::CanFrame b = next(0.2);
  const hal::CanFrame c = next(0.3);
  EXPECT_EQ(rx_.verify(c), SecOcStatus::kOk);  // b and a lost from the receiver's view...
  EXPECT_EQ(rx_.counters().lost_frames, 2U);
  EXPECT_EQ(rx_.verify(a), SecOcStatus::kReplayed);  // ...and arriving late: refused
  EXPECT_EQ(rx_.verify(b), SecOcStatus::kReplayed);
  EXPECT_EQ(rx_.last_freshness(), 3U);
}

TEST_F(SecOc, LowBitsWrapAndLongLossesInsideTheWindowAreFollowed) {
  for (int i = 0; i < 300; ++i) {  // wraps the 7 low bits twice
    const hal::CanFrame f = next();
    ASSERT_EQ(rx_.verify(f), SecOcStatus::kOk) << i;
  }
  // 200 frames lost (more than one wrap of the low bits): the next one is still accepted.
  for (int i = 0; i < 200; ++i)
    next();
  EXPECT_EQ(rx_.verify(next()), SecOcStatus::kOk);
  EXPECT_EQ(rx_.last_freshness(), 501U);
  EXPECT_EQ(rx_.counters().lost_frames, 200U);
  // Beyond the window (1024): refused (counted as a forgery: no value in the window fits).
  for (int i = 0; i < 1100; ++i)
    next();
  EXPECT_EQ(rx_.verify(next()), SecOcStatus::kBadMac);
  EXPECT_EQ(rx_.last_freshness(), 501U);
}

TEST_F(SecOc, ABootingReceiverFollowsASenderAlreadyRunning) {
  for (int i = 0; i < 3000; ++i)  // 30 s of commands before this receiver booted
    next();
  EXPECT_EQ(rx_.verify(next()), SecOcStatus::kOk);
  EXPECT_EQ(rx_.last_freshness(), 3001U);
}

TEST_F(SecOc, ProtectAndVerifyAllocateNothing) {
  const hal::CanFrame old = next();
  ASSERT_EQ(rx_.verify(old), SecOcStatus::kOk);
  const core::HeapRegion region;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(rx_.verify(next()), SecOcStatus::kOk);
    ASSERT_EQ(rx_.verify(old), SecOcStatus::kReplayed);
  }
  EXPECT_EQ(region.allocations(), 0U);
}

// SECOC.md, "Forgery rate": a flood of forged frames at the bus rate (~4000 frames/s) gets
// about ten MAC checks a second once the failure bucket is full, not 4000; a genuine frame
// arriving during a lockout is refused too (the flood is then a denial of service, which the
// controllers report and the firmware's supervisor stops on), and traffic is accepted again
// once the lockout ends.
TEST_F(SecOc, AttemptLimitingCapsAForgeryFloodToAboutTenChecksASecond) {
  constexpr hal::TimeNs kFloodGap = 250'000;  // 4000 frames/s
  hal::TimeNs t = 0;
  ASSERT_EQ(rx_.verify(next(), t), SecOcStatus::kOk);
  SecOcSender forger;
  SecOcKey wrong = kKey;
  wrong[0] ^= 0x80;
  ASSERT_TRUE(forger.set_key(wrong));
  std::uint32_t refused_genuine = 0;
  for (int i = 0; i < 40'000; ++i) {  // 10 s
    t += kFloodGap;
    hal::CanFrame f = encode(WheelCommand{5.0, 5.0, true});
    forger.protect(f);
    ASSERT_NE(rx_.verify(f, t), SecOcStatus::kOk) << i;
    if (i % 40 == 0 && rx_.verify(next(), t) == SecOcStatus::kLockedOut) ++refused_genuine;
  }
  const SecOcCounters& c = rx_.counters();
  // 17 to fill the bucket, then 11 per lockout cycle (1 s lockout, 10 leak out meanwhile).
  EXPECT_LE(c.bad_mac, 17U + 11U * 10U);
  EXPECT_GE(c.bad_mac, 17U);
  EXPECT_GE(c.locked_out, 39'000U);
  EXPECT_GE(c.lockouts, 9U);
  EXPECT_GT(refused_genuine, 0U);
  // The flood stops: after the lockout the sender's next frame is accepted (its freshness
  // is within the window).
  t += 2 * hal::kNsPerS;
  EXPECT_FALSE(rx_.locked_out(t));
  EXPECT_EQ(rx_.verify(next(), t), SecOcStatus::kOk);
}

TEST_F(SecOc, CorruptionBelowTheLeakRateNeverLocksOut) {
  hal::TimeNs t = 0;
  for (int i = 0; i < 6000; ++i) {  // 60 s at 100 Hz, every 20th frame corrupted: 5/s
    t += 10 * hal::kNsPerMs;
    hal::CanFrame f = next();
    if (i % 20 == 19) {
      f.data[0] ^= 0x01;
      EXPECT_EQ(rx_.verify(f, t), SecOcStatus::kBadMac);
    } else {
      ASSERT_EQ(rx_.verify(f, t), SecOcStatus::kOk) << i;
    }
  }
  EXPECT_EQ(rx_.counters().lockouts, 0U);
  EXPECT_EQ(rx_.counters().locked_out, 0U);
}

TEST(SecOcLimits, LimitZeroTurnsAttemptLimitingOff) {
  SecOcReceiverConfig cfg;
  cfg.failure_limit = 0;
  SecOcReceiver rx(ids::kWheelCmd, cfg);
  ASSERT_TRUE(rx.set_key(kKey));
  hal::CanFrame f = encode(WheelCommand{});
  for (int i = 0; i < 1000; ++i)
    EXPECT_EQ(rx.verify(f, i), SecOcStatus::kBadMac);
  EXPECT_EQ(rx.counters().lockouts, 0U);
}

}  // namespace
}  // namespace parallax::can
