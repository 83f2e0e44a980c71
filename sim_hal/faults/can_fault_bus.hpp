// A hal::CanBus in front of one of the simulator's CAN nodes (a motor controller) that
// injects the scenario's CAN faults: frame loss (random and in bursts), single-bit
// corruption, delay with jitter (order kept, like one node's transmit queue), bus-off
// episodes of the node, forged WHEEL_CMDs (a rogue node without the key flooding the bus:
// random speeds and MACs, handed to the node as if heard on the wire), and encoder glitches in the
// node's WHEEL_FB (the count is changed before the E2E protection is recomputed, as a glitching
// encoder would reach the wire).
//
// Works over any transport (user-space bus or SocketCAN), so a scenario means the same on
// both. "to_firmware" faults act on what the node sends, "from_firmware" on WHEEL_CMD and
// ESTOP frames it receives; each node decides for itself, from its own seeded stream.
// The simulator calls advance(t) once per tick before stepping the node; nothing here
// reads a real clock, so a lockstep run repeats exactly.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "hal/can_bus.hpp"
#include "sim_hal/faults/fault_scenario.hpp"
#include "sim_hal/faults/fault_tally.hpp"
#include "sim_hal/plant/seeded_normal.hpp"

namespace parallax::sim {

class CanFaultBus final : public hal::CanBus {
 public:
  // node: 0 = left motor controller, 1 = right (selects its seed and its WHEEL_FB id).
  CanFaultBus(hal::CanBus& inner, const FaultScenario& scenario, FaultTally& tally, int node);

  // Sets the time the next send()/receive() happen at and releases delayed frames due.
  void advance(hal::TimeNs now_ns);

  hal::CanStatus send(const hal::CanFrame& frame) override;
  hal::CanStatus receive(hal::CanFrame& out, hal::TimeNs timeout_ns) override;
  bool set_filters(std::span<const hal::CanFilter> filters) override {
    return inner_.set_filters(filters);
  }
  [[nodiscard]] hal::CanBusState state() const override;
  [[nodiscard]] const hal::CanCounters& counters() const override { return inner_.counters(); }
  bool recover() override { return inner_.recover(); }
  [[nodiscard]] const char* name() const override { return inner_.name(); }

 private:
  struct Held {
    hal::TimeNs due_ns;
    hal::CanFrame frame;
  };
  struct PerFault {  // one per scenario fault
    SeededNormal rng{1};
    hal::TimeNs next_burst_ns = 0;
    int burst_left_tx = 0;
    int burst_left_rx = 0;
    hal::TimeNs next_glitch_ns = 0;
    double forged_owed = 0.0;  // can_forge: frames due but not yet handed to the node
  };
  enum class Dir : std::uint8_t { kTx, kRx };

  [[nodiscard]] bool applies(const Fault& f, Dir d) const;
  // Loss, burst, corruption and delay for one frame; false when it is lost. *delay_ns
  // receives the extra delay (0: none).
  bool impair(hal::CanFrame& f, Dir d, hal::TimeNs* delay_ns);
  void glitch_encoder(hal::CanFrame& f);
  // A forged WHEEL_CMD due now (can_forge), if any.
  bool forged_frame(hal::CanFrame& out);
  [[nodiscard]] bool bus_off_now(std::size_t* which) const;

  hal::CanBus& inner_;
  const FaultScenario& scenario_;
  FaultTally& tally_;
  int node_;
  hal::TimeNs now_ns_ = 0;
  hal::TimeNs prev_advance_ns_ = -1;
  std::vector<PerFault> state_;
  std::int32_t glitch_ticks_ = 0;  // accumulated encoder offset
  std::deque<Held> tx_held_;
  std::deque<Held> rx_held_;
};

}  // namespace parallax::sim
