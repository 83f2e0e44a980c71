// The simulator's operator node: the scenario's operator actions (FAULTS.md) as CAN frames
// from a node of its own, the stand-in for an operator panel on the robot's bus.
//   operator_estop  ESTOP Latch=1 (reason OPERATOR) at start_s, Latch=0 at end_s;
//   operator_reset  one OP_RESET (Request=1) at start_s, authenticated with the CAN key
//                   (firmware/can/SECOC.md); without a key it goes out with a zero MAC,
//                   which the firmware refuses.
// Each frame is sent once, at the first tick at or after its time; nothing reads a real
// clock, so a lockstep run repeats exactly.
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
  // Init: the CAN key for OP_RESET. False if the cipher refused it.
  bool set_key(const can::SecOcKey& key) { return reset_secoc_.set_key(key); }
  // Sends what is due at t_s.
  void step(double t_s);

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

  hal::CanBus& bus_;
  FaultTally& tally_;
  std::vector<Pending> pending_;  // in scenario order; sent ones are removed
  can::E2eSender estop_e2e_;
  can::SecOcSender reset_secoc_;
  std::uint32_t sent_ = 0;
  std::uint32_t failed_ = 0;
};

}  // namespace parallax::sim
