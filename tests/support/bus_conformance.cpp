#include "tests/support/bus_conformance.hpp"

#include <chrono>
#include <vector>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/linux/can_error_state.hpp"
#include "hal/linux/open_can_bus.hpp"

namespace parallax::testing {

namespace can = parallax::can;
constexpr hal::TimeNs kWait = 500 * hal::kNsPerMs;

std::unique_ptr<hal::CanBus> BusConformance::open_node() {
  auto opened = hal::linux_backend::open_can_bus(GetParam().spec());
  EXPECT_TRUE(opened.bus != nullptr) << opened.error;
  return std::move(opened.bus);
}

namespace {

// Receives until a frame with `id` arrives or the wait ends.
bool receive_id(hal::CanBus& bus, std::uint32_t id, hal::CanFrame& out) {
  for (int i = 0; i < 100; ++i) {
    if (bus.receive(out, kWait) != hal::CanStatus::kOk) return false;
    if (out.id() == id) return true;
  }
  return false;
}

}  // namespace

TEST_P(BusConformance, EveryFrameReachesEveryOtherNodeButNotItself) {
  auto a = open_node();
  auto b = open_node();
  auto c = open_node();
  ASSERT_TRUE(a && b && c);
  const std::uint8_t d[] = {0xDE, 0xAD, 0xBE, 0xEF};
  ASSERT_EQ(a->send(hal::make_frame(0x321, d, 4)), hal::CanStatus::kOk);
  for (hal::CanBus* rx : {b.get(), c.get()}) {
    hal::CanFrame f;
    ASSERT_TRUE(receive_id(*rx, 0x321, f)) << rx->name();
    EXPECT_EQ(f.len, 4);
    EXPECT_EQ(f.data[0], 0xDE);
    EXPECT_EQ(f.data[3], 0xEF);
  }
  hal::CanFrame f;
  EXPECT_EQ(a->receive(f, 50 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(a->counters().tx_frames, 1U);
}

TEST_P(BusConformance, FramesKeepOrderAndContent) {
  auto a = open_node();
  auto b = open_node();
  ASSERT_TRUE(a && b);
  for (std::uint8_t i = 0; i < 50; ++i) {
    const std::uint8_t d[] = {i, static_cast<std::uint8_t>(~i)};
    ASSERT_EQ(a->send(hal::make_frame(0x200, d, 2)), hal::CanStatus::kOk);
  }
  for (std::uint8_t i = 0; i < 50; ++i) {
    hal::CanFrame f;
    ASSERT_TRUE(receive_id(*b, 0x200, f));
    EXPECT_EQ(f.data[0], i);
    EXPECT_EQ(f.data[1], static_cast<std::uint8_t>(~i));
  }
}

TEST_P(BusConformance, AcceptanceFiltersApply) {
  auto a = open_node();
  auto b = open_node();
  ASSERT_TRUE(a && b);
  const hal::CanFilter only_feedback[] = {{0x180, 0x7F0}};  // 0x180..0x18F
  ASSERT_TRUE(b->set_filters(only_feedback));
  const std::uint8_t d[] = {1};
  a->send(hal::make_frame(0x100, d, 1));
  a->send(hal::make_frame(0x181, d, 1));
  hal::CanFrame f;
  ASSERT_EQ(b->receive(f, kWait), hal::CanStatus::kOk);
  EXPECT_EQ(f.id(), 0x181U);
  EXPECT_EQ(b->receive(f, 50 * hal::kNsPerMs), hal::CanStatus::kTimeout);
}

TEST_P(BusConformance, ReceiveHonoursTimeout) {
  auto a = open_node();
  ASSERT_TRUE(a);
  hal::CanFrame f;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(a->receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(95));
  // a sanity bound, not a speed target (the machine may be loaded): a receive that ignores
  // its timeout and blocks, or waits for the next frame, fails here
  EXPECT_LT(waited, std::chrono::milliseconds(1000));
  EXPECT_EQ(a->receive(f, 0), hal::CanStatus::kTimeout);  // poll
}

constexpr can::SecOcKey kBusTestKey{0xb0, 0x5c, 0x0f, 0xf1, 0xce, 0x00, 0x11, 0x22,
                                    0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xaa};

TEST_P(BusConformance, CodecAndAuthenticationOverTheBus) {
  auto a = open_node();
  auto b = open_node();
  ASSERT_TRUE(a && b);
  can::SecOcSender tx;
  can::SecOcReceiver auth(can::ids::kWheelCmd);
  ASSERT_TRUE(tx.set_key(kBusTestKey) && auth.set_key(kBusTestKey));
  can::CanInbox<1> inbox({can::ids::kWheelCmd});
  for (int i = 0; i < 20; ++i) {
    hal::CanFrame f = can::encode(can::WheelCommand{0.1 * i, -0.2 * i, true});
    tx.protect(f);
    ASSERT_EQ(a->send(f), hal::CanStatus::kOk);
    hal::CanFrame r;
    ASSERT_TRUE(receive_id(*b, can::ids::kWheelCmd, r));
    ASSERT_EQ(inbox.accept(r, i).verdict, can::RxVerdict::kAccepted);
    ASSERT_EQ(auth.verify(r), can::SecOcStatus::kOk);
    can::WheelCommand cmd;
    ASSERT_EQ(can::decode(r, cmd), can::DecodeStatus::kOk);
    EXPECT_NEAR(cmd.left_omega_rad_s, 0.1 * i, 1e-9);
    EXPECT_NEAR(cmd.right_omega_rad_s, -0.2 * i, 1e-9);
  }
}

// A rogue node on the bus (firmware/can/SECOC.md): its forged commands (wrong key, guessed
// MAC) and its replays of commands it recorded are refused and counted by kind, while the
// genuine stream is accepted without a loss.
TEST_P(BusConformance, RogueNodeForgedAndReplayedWheelCommandsAreRefusedAndCounted) {
  auto fw = open_node();
  auto rogue = open_node();
  auto mc = open_node();
  ASSERT_TRUE(fw && rogue && mc);
  can::SecOcSender tx;
  can::SecOcSender wrong_key;
  can::SecOcKey other = kBusTestKey;
  other[7] ^= 0x01;
  can::SecOcReceiver auth(can::ids::kWheelCmd);
  ASSERT_TRUE(tx.set_key(kBusTestKey) && wrong_key.set_key(other) && auth.set_key(kBusTestKey));
  std::vector<hal::CanFrame> recorded;
  int genuine = 0, forged = 0, replayed = 0;
  for (int i = 0; i < 30; ++i) {
    hal::CanFrame f = can::encode(can::WheelCommand{0.5, 0.5, true});
    tx.protect(f);
    ASSERT_EQ(fw->send(f), hal::CanStatus::kOk);
    ++genuine;
    recorded.push_back(f);
    hal::CanFrame g = can::encode(can::WheelCommand{20.0, -20.0, true});
    wrong_key.protect(g);
    ASSERT_EQ(rogue->send(g), hal::CanStatus::kOk);
    ++forged;
    ASSERT_EQ(rogue->send(recorded[static_cast<std::size_t>(i) / 2]), hal::CanStatus::kOk);
    ++replayed;
    for (int k = 0; k < 3; ++k) {
      hal::CanFrame r;
      ASSERT_TRUE(receive_id(*mc, can::ids::kWheelCmd, r));
      const can::SecOcStatus s = auth.verify(r);
      can::WheelCommand cmd;
      ASSERT_EQ(can::decode(r, cmd), can::DecodeStatus::kOk);
      if (s == can::SecOcStatus::kOk) {
        EXPECT_EQ(cmd.left_omega_rad_s, 0.5);
      }
    }
  }
  EXPECT_EQ(auth.counters().accepted, static_cast<std::uint32_t>(genuine));
  EXPECT_EQ(auth.counters().lost_frames, 0U);
  EXPECT_EQ(auth.counters().bad_mac, static_cast<std::uint32_t>(forged));
  EXPECT_EQ(auth.counters().replayed, static_cast<std::uint32_t>(replayed));
}

// The acceptance check: a frame with a flipped bit, a repeated counter or an
// unknown id is rejected and counted, whatever the transport.
TEST_P(BusConformance, FlippedBitRepeatedCounterAndUnknownIdAreRejectedAndCounted) {
  auto a = open_node();
  auto b = open_node();
  ASSERT_TRUE(a && b);
  can::E2eSender tx(can::e2e_data_id(can::ids::kWheelFbLeft));
  can::CanInbox<2> inbox({can::ids::kWheelFbLeft, can::ids::kWheelFbRight});
  hal::CanFrame good = can::encode(can::WheelFeedback{1234, 1.5, {}}, can::Wheel::kLeft);
  tx.protect(good);
  hal::CanFrame next = can::encode(can::WheelFeedback{1240, 1.5, {}}, can::Wheel::kLeft);
  tx.protect(next);
  hal::CanFrame flipped = next;
  flipped.data[3] ^= 0x20;
  const std::uint8_t d[] = {0, 0, 0, 0, 0, 0, 0, 0};
  const hal::CanFrame unknown = hal::make_frame(0x555, d, 8);
  // good, repeated, flipped, unknown, then the intact next frame
  for (const hal::CanFrame& f : {good, good, flipped, unknown, next}) {
    ASSERT_EQ(a->send(f), hal::CanStatus::kOk);
  }
  std::vector<can::RxResult> results;
  for (int i = 0; i < 5; ++i) {
    hal::CanFrame r;
    ASSERT_EQ(b->receive(r, kWait), hal::CanStatus::kOk);
    results.push_back(inbox.accept(r, i));
  }
  EXPECT_EQ(results[0].verdict, can::RxVerdict::kAccepted);
  EXPECT_EQ(results[1].e2e, can::E2eStatus::kRepeated);
  EXPECT_EQ(results[2].e2e, can::E2eStatus::kWrongCrc);
  EXPECT_EQ(results[3].verdict, can::RxVerdict::kUnknownId);
  EXPECT_EQ(results[4].verdict, can::RxVerdict::kAccepted);
  const auto& c = inbox.counters();
  EXPECT_EQ(c.accepted, 2U);
  EXPECT_EQ(c.e2e_rejected, 2U);
  EXPECT_EQ(c.unknown_id, 1U);
  EXPECT_EQ(inbox.stream(0).e2e.counters().repeated, 1U);
  EXPECT_EQ(inbox.stream(0).e2e.counters().wrong_crc, 1U);
}

TEST_P(BusConformance, BusOffErrorFrameStopsSendingUntilRecovered) {
  if (!GetParam().error_frames_loop_back) GTEST_SKIP() << "transport cannot inject error frames";
  auto a = open_node();
  auto b = open_node();
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->send(hal::linux_backend::make_bus_off_error_frame()), hal::CanStatus::kOk);
  hal::CanFrame f;
  EXPECT_EQ(b->receive(f, 200 * hal::kNsPerMs), hal::CanStatus::kTimeout);  // not data
  EXPECT_EQ(b->state(), hal::CanBusState::kBusOff);
  EXPECT_EQ(b->counters().bus_off_events, 1U);
  EXPECT_EQ(b->counters().rx_error_frames, 1U);
  const std::uint8_t d[] = {1};
  EXPECT_EQ(b->send(hal::make_frame(0x100, d, 1)), hal::CanStatus::kBusOff);
  EXPECT_EQ(b->counters().tx_dropped, 1U);
  EXPECT_TRUE(b->recover());
  EXPECT_EQ(b->state(), hal::CanBusState::kErrorActive);
  EXPECT_EQ(b->send(hal::make_frame(0x100, d, 1)), hal::CanStatus::kOk);
}

TEST_P(BusConformance, RefusesInvalidFrames) {
  auto a = open_node();
  ASSERT_TRUE(a);
  hal::CanFrame f;
  f.can_id = 0x100;
  f.len = 9;
  EXPECT_EQ(a->send(f), hal::CanStatus::kInvalidFrame);
  const hal::CanFilter too_many[hal::kMaxCanFilters + 1] = {};
  EXPECT_FALSE(a->set_filters(too_many));
}

}  // namespace parallax::testing
