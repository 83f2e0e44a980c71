// WHEEL_CMD freshness across restarts (firmware/can/SECOC.md, "Trips and synchronisation"):
// a sender that starts each run with a higher trip and sends SECOC_SYNC every 128th value,
// receivers that accept commands only after a sync. Simulated time: one command every
// 10 ms (the control period), restarts at t = 3 s and t = 600 s, either end or both.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "firmware/can/messages.hpp"
#include "firmware/can/protocol.hpp"
#include "firmware/can/secoc.hpp"
#include "firmware/core/heap_monitor.hpp"

namespace parallax::can {
namespace {

constexpr SecOcKey kKey{0x10, 0x32, 0x54, 0x76, 0x98, 0xba, 0xdc, 0xfe,
                        0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef};
constexpr hal::TimeNs kPeriodNs = 10 * hal::kNsPerMs;
// The stated bound (SECOC.md): a restarted receiver accepts the sender's commands at the
// latest after its next sync, 128 freshness values = 127 commands (1.27 s at 100 Hz) away.
constexpr int kSyncBoundCommands = 127;

SecOcReceiverConfig synced_config(std::uint64_t floor = 0) {
  SecOcReceiverConfig c;
  c.require_sync = true;
  c.sync_floor = floor;
  return c;
}

// The firmware's side: one session (trip) of a sender.
struct Sender {
  explicit Sender(std::uint32_t trip) {
    EXPECT_TRUE(tx.set_key(kKey));
    EXPECT_TRUE(tx.start_trip(trip));
  }
  // One control cycle: the sync when due, then the command.
  std::vector<hal::CanFrame> cycle() {
    std::vector<hal::CanFrame> out;
    if (tx.sync_due()) {
      hal::CanFrame s;
      EXPECT_TRUE(tx.make_sync(s));
      out.push_back(s);
    }
    hal::CanFrame c = encode(WheelCommand{1.0, 1.0, true});
    EXPECT_TRUE(tx.protect(c));
    out.push_back(c);
    return out;
  }
  SecOcSender tx;
};

// A motor controller's side.
struct Receiver {
  explicit Receiver(SecOcReceiverConfig c = synced_config()) : rx(ids::kWheelCmd, c) {
    EXPECT_TRUE(rx.set_key(kKey));
  }
  // Returns the command's verdict (syncs are verified on the way).
  SecOcStatus take(const hal::CanFrame& f, hal::TimeNs t) {
    if (f.id() == ids::kSecOcSync) {
      last_sync = rx.verify_sync(f, t);
      return last_sync;
    }
    return rx.verify(f, t);
  }
  SecOcReceiver rx;
  SecOcStatus last_sync = SecOcStatus::kBadFrame;
};

struct Outcome {
  int commands = 0;
  int accepted = 0;
  std::optional<int> first_accepted;  // index of the first accepted command
  int refused_after_first = 0;        // genuine commands refused once one was accepted
};

// Cycles from t_ns for n cycles, every frame to the receiver (and to *record if given).
Outcome drive(Sender& s, Receiver& r, hal::TimeNs& t_ns, int n,
              std::vector<hal::CanFrame>* record = nullptr) {
  Outcome run;
  for (int i = 0; i < n; ++i, t_ns += kPeriodNs) {
    for (const hal::CanFrame& f : s.cycle()) {
      if (record != nullptr) record->push_back(f);
      const SecOcStatus st = r.take(f, t_ns);
      if (f.id() != ids::kWheelCmd) continue;
      if (st == SecOcStatus::kOk) {
        ++run.accepted;
        if (!run.first_accepted) run.first_accepted = run.commands;
      } else if (run.first_accepted) {
        ++run.refused_after_first;
      }
      ++run.commands;
    }
  }
  return run;
}

int cycles_for(double seconds) {
  return static_cast<int>(seconds * 100.0 + 0.5);
}

class SecOcRestart : public ::testing::TestWithParam<double> {};

// The receiver restarts (a motor controller power-cycled) while the sender runs on. Before
// the fix a receiver tried values 1..16384 only: at 600 s (value 60 000) it refused every
// genuine command as bad_mac until the sender restarted too.
TEST_P(SecOcRestart, AReceiverRestartedAtTAcceptsCommandsWithinOneSyncPeriod) {
  const double restart_s = GetParam();
  Sender s(1);
  Receiver r1;
  hal::TimeNs t = 0;
  const Outcome before = drive(s, r1, t, cycles_for(restart_s));
  EXPECT_EQ(before.first_accepted, 0);  // the first frame of a trip is a sync
  EXPECT_EQ(before.accepted, before.commands);
  Receiver r2;  // the restart: nothing kept
  const Outcome after = drive(s, r2, t, cycles_for(3.0));
  ASSERT_TRUE(after.first_accepted.has_value());
  EXPECT_LE(*after.first_accepted, kSyncBoundCommands);
  EXPECT_EQ(after.refused_after_first, 0);
  EXPECT_EQ(r2.rx.counters().not_synced, static_cast<std::uint32_t>(*after.first_accepted));
  EXPECT_EQ(r2.rx.counters().bad_mac, 0U);  // waiting is not an attack: nothing rejected
  EXPECT_EQ(r2.rx.counters().rejected(), 0U);
}

// The sender restarts (the firmware restarted, its trip counter one higher from its
// non-volatile storage) while the receiver runs on: the new trip's first frame is a sync,
// the receiver takes it, and the very first command of the new session is accepted.
// Before the fix a restarted sender started again at 1 and was refused as a replay.
TEST_P(SecOcRestart, ASenderRestartedAtTWithAHigherTripIsAcceptedAtOnce) {
  const double restart_s = GetParam();
  Sender s1(7);
  Receiver r;
  hal::TimeNs t = 0;
  std::vector<hal::CanFrame> session1;
  (void)drive(s1, r, t, cycles_for(restart_s), &session1);
  Sender s2(8);
  const Outcome after = drive(s2, r, t, cycles_for(3.0));
  EXPECT_EQ(after.first_accepted, 0);
  EXPECT_EQ(after.accepted, after.commands);
  EXPECT_EQ(r.rx.counters().rejected(), 0U);
  // The earlier session replayed to the running receiver: nothing of it accepted.
  const SecOcCounters before = r.rx.counters();
  for (const hal::CanFrame& f : session1)
    EXPECT_NE(r.take(f, t), SecOcStatus::kOk);
  EXPECT_EQ(r.rx.counters().accepted, before.accepted);
  EXPECT_EQ(r.rx.counters().syncs, before.syncs);
  // (Its commands are too far back to be told from forgeries: bad_mac, then locked out.)
  EXPECT_EQ(r.rx.counters().rejected() - before.rejected(), session1.size());
  // The first sync, then once locked out at most one sync per check interval.
  EXPECT_GE(r.rx.counters().replayed - before.replayed, 1U);
  EXPECT_LE(r.rx.counters().replayed - before.replayed, 2U);
}

// Both ends restart together (the whole robot power-cycled): the receiver waits for the
// new trip's first sync, which comes first.
TEST_P(SecOcRestart, BothEndsRestartedAtTAreInStepAtOnce) {
  const double restart_s = GetParam();
  Sender s1(3);
  Receiver r1;
  hal::TimeNs t = 0;
  (void)drive(s1, r1, t, cycles_for(restart_s));
  Sender s2(4);
  Receiver r2(synced_config(r1.rx.last_sync_freshness() + 1));
  const Outcome after = drive(s2, r2, t, cycles_for(3.0));
  EXPECT_EQ(after.first_accepted, 0);
  EXPECT_EQ(after.accepted, after.commands);
}

INSTANTIATE_TEST_SUITE_P(At3sAnd600s, SecOcRestart, ::testing::Values(3.0, 600.0));

// A recorded earlier session, replayed in order (syncs and commands) after both ends
// restarted. A receiver that keeps the value of its last accepted sync (sync_floor = that
// + 1, in its non-volatile storage) refuses all of it, and takes the genuine sender's
// next trip at once. Before the fix a restarted receiver accepted the recording's first
// 164 s in order and then refused the genuine sender.
TEST(SecOcReplay, AnEarlierSessionReplayedAfterARestartIsNeverAccepted) {
  Sender s1(1);
  Receiver r1;
  hal::TimeNs t = 0;
  std::vector<hal::CanFrame> recorded;
  (void)drive(s1, r1, t, cycles_for(20.0), &recorded);
  const std::uint64_t kept = r1.rx.last_sync_freshness();
  EXPECT_EQ(secoc_trip_of(kept), 1U);

  Sender s2(2);
  Receiver fresh(synced_config(kept + 1));
  for (const hal::CanFrame& f : recorded) {
    EXPECT_NE(fresh.take(f, t), SecOcStatus::kOk);
    t += hal::kNsPerMs;
  }
  EXPECT_EQ(fresh.rx.counters().accepted, 0U);
  EXPECT_EQ(fresh.rx.counters().syncs, 0U);
  EXPECT_GT(fresh.rx.counters().replayed, 0U);  // the recorded syncs: authentic but old
  // Genuine traffic afterwards is accepted at once, and the recording is still refused.
  const Outcome genuine = drive(s2, fresh, t, 50);
  EXPECT_EQ(genuine.first_accepted, 0);
  EXPECT_EQ(genuine.accepted, genuine.commands);
  for (const hal::CanFrame& f : recorded)
    EXPECT_NE(fresh.take(f, t), SecOcStatus::kOk);
  EXPECT_EQ(fresh.rx.counters().accepted, 50U);
}

// A receiver restarted without a kept trip cannot tell an old trip's sync from the
// current one's: the exposure ends with the sender's next sync (the bound above), after
// which nothing recorded is accepted again.
TEST(SecOcReplay, WithoutAKeptTripTheExposureEndsAtTheNextGenuineSync) {
  Sender s1(1);
  Receiver r1;
  hal::TimeNs t = 0;
  std::vector<hal::CanFrame> recorded;
  (void)drive(s1, r1, t, cycles_for(5.0), &recorded);
  Sender s2(2);
  Receiver r2;                         // no floor
  (void)r2.take(recorded.front(), t);  // the recording's sync, taken
  EXPECT_TRUE(r2.rx.synced());
  const Outcome genuine = drive(s2, r2, t, kSyncBoundCommands + 1);
  EXPECT_EQ(genuine.first_accepted, 0);  // trip 2's first sync is higher: taken at once
  for (const hal::CanFrame& f : recorded)
    EXPECT_NE(r2.take(f, t), SecOcStatus::kOk);
}

TEST(SecOcSync, LostSyncsAndCommandsAreFollowedAndForgedSyncsRefused) {
  Sender s(1);
  Receiver r;
  hal::TimeNs t = 0;
  int accepted = 0;
  for (int i = 0; i < 1000; ++i, t += kPeriodNs) {
    for (const hal::CanFrame& f : s.cycle()) {
      // Every second sync and every 7th command lost on the bus.
      if (f.id() == ids::kSecOcSync && i > 0 && (i / 127) % 2 == 1) continue;
      if (f.id() == ids::kWheelCmd && i % 7 == 3) continue;
      if (r.take(f, t) == SecOcStatus::kOk && f.id() == ids::kWheelCmd) ++accepted;
    }
  }
  EXPECT_EQ(accepted, 1000 - 143);
  EXPECT_EQ(r.rx.counters().rejected(), 0U);
  // A forged sync (wrong MAC) far ahead is refused and moves nothing.
  hal::CanFrame forged;
  Sender rogue(kSecOcMaxTrip);
  SecOcKey other = kKey;
  other[0] ^= 1;
  ASSERT_TRUE(rogue.tx.set_key(other));
  ASSERT_TRUE(rogue.tx.make_sync(forged));
  const std::uint64_t last = r.rx.last_freshness();
  EXPECT_EQ(r.take(forged, t), SecOcStatus::kBadMac);
  EXPECT_EQ(r.rx.last_freshness(), last);
  // Without require_sync a receiver behaves as before (counts from 0, boot window).
  SecOcReceiver legacy(ids::kWheelCmd);
  ASSERT_TRUE(legacy.set_key(kKey));
  SecOcSender plain;
  ASSERT_TRUE(plain.set_key(kKey));
  EXPECT_FALSE(plain.sync_due());
  hal::CanFrame c = encode(WheelCommand{});
  ASSERT_TRUE(plain.protect(c));
  EXPECT_EQ(legacy.verify(c), SecOcStatus::kOk);
}

TEST(SecOcSync, TripLimitsAndNoAllocation) {
  SecOcSender tx;
  EXPECT_FALSE(tx.start_trip(0));
  EXPECT_FALSE(tx.start_trip(kSecOcMaxTrip + 1));
  ASSERT_TRUE(tx.set_key(kKey));
  ASSERT_TRUE(tx.start_trip(5));
  EXPECT_TRUE(tx.sync_due());
  EXPECT_EQ(tx.next_freshness(), secoc_trip_start(5));
  Receiver r;
  const core::HeapRegion region;
  hal::TimeNs t = 0;
  for (int i = 0; i < 300; ++i, t += kPeriodNs) {
    if (tx.sync_due()) {
      hal::CanFrame s;
      ASSERT_TRUE(tx.make_sync(s));
      ASSERT_EQ(r.take(s, t), SecOcStatus::kOk);
    }
    hal::CanFrame c = encode(WheelCommand{});
    ASSERT_TRUE(tx.protect(c));
    ASSERT_EQ(r.take(c, t), SecOcStatus::kOk);
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(r.rx.counters().syncs, 3U);  // values 0, 128, 256 of the trip
  // A sync out of turn (low bits not 0) is refused by the sender itself.
  hal::CanFrame s;
  EXPECT_FALSE(tx.make_sync(s));
}

// Frames lost for longer than the window (20 s here, 2000 values): the genuine commands
// that follow fail their MAC and lock the receiver out (attempt limiting), which then
// refuses even the sender's syncs unchecked. One sync per lockout_sync_check_ns is still
// checked, so the next sync resynchronises the receiver: commands are accepted again within
// one sync period + one check interval + the rest of the lockout (1.27 + 0.5 + 1 s).
TEST(SecOcSync, AfterALossLongerThanTheWindowTheNextSyncResynchronisesDespiteTheLockout) {
  for (const double restart_s : {3.0, 600.0}) {
    SCOPED_TRACE(restart_s);
    Sender s(1);
    Receiver r;
    hal::TimeNs t = 0;
    (void)drive(s, r, t, cycles_for(restart_s));
    Receiver off_bus;  // the frames of the next 20 s reach nobody we check
    (void)drive(s, off_bus, t, 2000);
    const Outcome back = drive(s, r, t, cycles_for(10.0));
    ASSERT_TRUE(back.first_accepted.has_value());
    EXPECT_LE(*back.first_accepted, 127 + 50 + 100 + 1);
    EXPECT_EQ(back.refused_after_first, 0);
    EXPECT_GT(r.rx.counters().lockouts, 0U);
  }
}

// OP_RESET (SECOC.md, "OP_RESET freshness"): the operator numbers its resets in the
// firmware's trip, learnt from the firmware's syncs; the firmware's receiver, bound to its
// own trip, refuses a reset recorded in an earlier run (before, its receiver counted from 0
// in every run and took such a frame once as new).
struct Operator {
  Operator() { EXPECT_TRUE(node.set_key(kKey)); }
  // A node on the bus: hears every frame of n of the firmware's cycles.
  void listen(Sender& firmware, hal::TimeNs& t_ns, int n) {
    for (int i = 0; i < n; ++i, t_ns += kPeriodNs) {
      for (const hal::CanFrame& f : firmware.cycle())
        (void)node.hear(f, t_ns);
    }
  }
  hal::CanFrame reset() {
    hal::CanFrame f = encode(OperatorReset{true, 0x0F});
    EXPECT_TRUE(node.protect(f));
    return f;
  }
  SecOcTripFollower node;
};

// The firmware's OP_RESET receiver in a run of trip `trip` (ControlTask::set_command_trip).
struct ResetReceiver {
  explicit ResetReceiver(std::uint32_t trip) {
    EXPECT_TRUE(rx.set_key(kKey));
    EXPECT_TRUE(rx.bind_trip(trip));
  }
  SecOcReceiver rx{ids::kOperatorReset};
};

TEST(SecOcOperatorReset, AResetOfTripTIsRefusedAtTripTPlusOneAndAFreshOneAccepted) {
  for (const double restart_s : {3.0, 600.0}) {
    SCOPED_TRACE(restart_s);
    Operator op;
    hal::TimeNs t = 0;
    Sender run1(7);
    ResetReceiver fw1(7);
    op.listen(run1, t, cycles_for(restart_s));
    EXPECT_EQ(op.node.trip(), 7U);
    const hal::CanFrame recorded = op.reset();
    EXPECT_EQ(fw1.rx.verify(recorded, t), SecOcStatus::kOk);
    EXPECT_EQ(fw1.rx.verify(recorded, t), SecOcStatus::kReplayed);  // within the run: a replay

    // The firmware restarts with trip 8: its receiver refuses the recorded frame, early in
    // the run and late, and takes the operator's next reset once the operator heard a sync
    // (the run's first frame; a node that joins later waits at most one sync period).
    Sender run2(8);
    ResetReceiver fw2(8);
    EXPECT_NE(fw2.rx.verify(recorded, t), SecOcStatus::kOk);
    op.listen(run2, t, 1);
    EXPECT_EQ(op.node.trip(), 8U);
    const hal::CanFrame fresh = op.reset();
    EXPECT_EQ(secoc_trip_of(op.node.next_freshness()), 8U);
    op.listen(run2, t, cycles_for(restart_s));
    EXPECT_NE(fw2.rx.verify(recorded, t), SecOcStatus::kOk);
    EXPECT_EQ(fw2.rx.verify(fresh, t), SecOcStatus::kOk);
    EXPECT_NE(fw2.rx.verify(recorded, t), SecOcStatus::kOk);
    EXPECT_EQ(fw2.rx.verify(op.reset(), t), SecOcStatus::kOk);  // and the one after
    EXPECT_EQ(fw2.rx.counters().accepted, 2U);
    // A reset numbered from 1 without a trip (as the operator node did before) is refused.
    SecOcSender untripped;
    ASSERT_TRUE(untripped.set_key(kKey));
    hal::CanFrame old_style = encode(OperatorReset{true, 0x0F});
    ASSERT_TRUE(untripped.protect(old_style));
    EXPECT_EQ(fw2.rx.verify(old_style, t), SecOcStatus::kBadMac);
  }
}

// The operator's side: only an authentic sync newer than the last heard moves its trip (a
// forged one, or a replayed sync of an earlier run, does not); no trip, no authentic reset.
TEST(SecOcOperatorReset, TheOperatorFollowsOnlyTheNewestAuthenticSync) {
  Operator op;
  hal::CanFrame f = encode(OperatorReset{true, 0x0F});
  EXPECT_FALSE(op.node.protect(f));  // no sync heard: zero MAC
  EXPECT_EQ(op.node.next_freshness(), 0U);
  ResetReceiver fw(1);
  EXPECT_EQ(fw.rx.verify(f), SecOcStatus::kBadMac);

  Sender run1(2);
  const std::vector<hal::CanFrame> first = run1.cycle();  // trip 2's sync and a command
  ASSERT_EQ(first.size(), 2U);
  Sender run2(3);
  hal::TimeNs t = 0;
  op.listen(run2, t, 1);
  EXPECT_EQ(op.node.trip(), 3U);
  EXPECT_FALSE(op.node.hear(first[0], t));  // the earlier run's sync, replayed
  EXPECT_EQ(op.node.trip(), 3U);
  Sender rogue(kSecOcMaxTrip);
  SecOcKey other = kKey;
  other[0] ^= 1;
  ASSERT_TRUE(rogue.tx.set_key(other));
  hal::CanFrame forged;
  ASSERT_TRUE(rogue.tx.make_sync(forged));
  EXPECT_FALSE(op.node.hear(forged, t));
  EXPECT_EQ(op.node.trip(), 3U);
  // A counter kept across runs (parallax-cannode's file) continues within the same trip and
  // is ignored for another one.
  op.node.resume_after(secoc_trip_start(3) + 40);
  EXPECT_EQ(op.node.next_freshness(), secoc_trip_start(3) + 41);
  op.node.resume_after(secoc_trip_start(2) + 900);
  EXPECT_EQ(op.node.next_freshness(), secoc_trip_start(3) + 41);
}

// The firmware's receiver counts from its trip's first value with the normal window: 8
// candidates per frame (not the boot window's 128), so the 1024th reset of a trip is the
// last one a fresh receiver can take, and values of another trip are never tried.
TEST(SecOcOperatorReset, TheBoundReceiverTakesOnlyItsTripsValuesWithinTheWindow) {
  SecOcReceiver unbound(ids::kOperatorReset);
  EXPECT_FALSE(unbound.bind_trip(0));
  EXPECT_FALSE(unbound.bind_trip(kSecOcMaxTrip + 1));
  EXPECT_EQ(unbound.bound_trip(), 0U);
  const auto frame = [](std::uint64_t fv) {
    SecOcSender tx(fv);
    EXPECT_TRUE(tx.set_key(kKey));
    hal::CanFrame f = encode(OperatorReset{true, 0x0F});
    EXPECT_TRUE(tx.protect(f));
    return f;
  };
  const std::uint64_t start = secoc_trip_start(5);
  ResetReceiver fw(5);
  EXPECT_EQ(fw.rx.bound_trip(), 5U);
  EXPECT_EQ(fw.rx.verify(frame(start)), SecOcStatus::kBadMac);  // the trip's first: never used
  EXPECT_EQ(fw.rx.verify(frame(start + 1025)), SecOcStatus::kBadMac);  // beyond the window
  EXPECT_EQ(fw.rx.verify(frame(secoc_trip_start(4) + 1)), SecOcStatus::kBadMac);
  EXPECT_EQ(fw.rx.verify(frame(secoc_trip_start(6) + 1)), SecOcStatus::kBadMac);
  EXPECT_EQ(fw.rx.verify(frame(start + 1024)), SecOcStatus::kOk);
  EXPECT_EQ(fw.rx.counters().lost_frames, 1023U);
  EXPECT_EQ(fw.rx.verify(frame(start + 1000)), SecOcStatus::kReplayed);
}

}  // namespace
}  // namespace parallax::can
