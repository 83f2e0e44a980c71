// The simulator's operator node: the scenario's operator actions (FAULTS.md) as CAN frames
// from a node of its own, the stand-in for an operator panel on the robot's bus.
//   operator_estop  ESTOP Latch=1 (reason OPERATOR) at start_s, Latch=0 at end_s;
//   operator_reset  one OP_RESET (Request=1) at start_s, authenticated with the CAN key
//                   and numbered in the firmware's current trip, which the node learns
//                   from the firmware's SECOC_SYNC frames on its bus (firmware/can/SECOC.md,
//                   "OP_RESET freshness"): a keyed node holds a reset until it has heard an
//                   authentic sync (at most one sync period, 1.27 s, once the firmware
//                   runs). Without a key it goes out on time with a zero MAC, which the
//                   firmware refuses.
// Each frame is sent once, at the first tick at or after its time (a reset: and after the
// first sync); nothing reads a real clock, so a lockstep run repeats exactly.
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/can/e2e.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/can_bus.hpp"
#include "sim_hal/faults/fault_scenario.hpp"
#include "sim_hal/faults/fault_tally.hpp"

namespace parallax::sim {

class OperatorNode {
 public:
  static constexpr std::uint8_t kNodeId = 0x0F;  // EStop_Source / OpReset_Source

  OperatorNode(hal::CanBus& bus, const FaultScenario& scenario, FaultTally& tally);

  // True when the scenario has any operator action (else the node need not exist).
  static bool needed(const FaultScenario& scenario);
  // Init: the CAN key for OP_RESET and for checking the firmware's syncs. False if the
  // cipher refused it.
  bool set_key(const can::SecOcKey& key) { return reset_secoc_.set_key(key); }
  // Hears what arrived on the bus (the firmware's syncs), then sends what is due at t_s.
  void step(double t_s);
  // The firmware's trip, from its last authentic sync (0: none heard).
  [[nodiscard]] std::uint32_t firmware_trip() const { return reset_secoc_.trip(); }

  [[nodiscard]] std::uint32_t frames_sent() const { return sent_; }
  [[nodiscard]] std::uint32_t send_failures() const { return failed_; }

 private:
  struct Pending {
    std::size_t fault_index;
    double at_s;
    bool estop;  // false: OP_RESET
    bool latch;  // ESTOP: engage (true) or release
  };
  void send(const Pending& p);
  void hear(hal::TimeNs now_ns);

  hal::CanBus& bus_;
  FaultTally& tally_;
  std::vector<Pending> pending_;  // in scenario order; sent ones are removed
  can::E2eSender estop_e2e_;
  can::SecOcTripFollower reset_secoc_;
  std::uint32_t sent_ = 0;
  std::uint32_t failed_ = 0;
};

}  // namespace parallax::sim
