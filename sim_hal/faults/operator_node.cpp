#include "sim_hal/faults/operator_node.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/can/messages.hpp"

namespace parallax::sim {

OperatorNode::OperatorNode(hal::CanBus& bus, const FaultScenario& scenario, FaultTally& tally)
    : bus_(bus), tally_(tally), estop_e2e_(can::e2e_data_id(can::ids::kEStop)) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    const Fault& f = scenario.faults[i];
    if (f.kind == FaultKind::kOperatorEstop) {
      pending_.push_back({i, f.start_s, true, true});
      pending_.push_back({i, f.end_s, true, false});
    } else if (f.kind == FaultKind::kOperatorReset) {
      pending_.push_back({i, f.start_s, false, true});
    }
  }
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Pending& a, const Pending& b) { return a.at_s < b.at_s; });
}

bool OperatorNode::needed(const FaultScenario& scenario) {
  return std::any_of(scenario.faults.begin(), scenario.faults.end(),
                     [](const Fault& f) { return is_operator_action(f.kind); });
}

void OperatorNode::send(const Pending& p) {
  hal::CanFrame f;
  if (p.estop) {
    f = can::encode(can::EStop{p.latch, can::EStopReason::kOperator, kNodeId});
    estop_e2e_.protect(f);
  } else {
    f = can::encode(can::OperatorReset{true, kNodeId});
    (void)reset_secoc_.protect(f);  // unkeyed: zero MAC, refused by the firmware
  }
  if (bus_.send(f) == hal::CanStatus::kOk) {
    ++sent_;
    tally_.add(p.fault_index);
  } else {
    ++failed_;
  }
}

void OperatorNode::hear(hal::TimeNs now_ns) {
  hal::CanFrame f;
  // Bounded: one 10 ms cycle of the firmware's traffic is a few frames; the rest waits.
  for (int k = 0; k < 64 && bus_.receive(f, 0) == hal::CanStatus::kOk; ++k)
    (void)reset_secoc_.hear(f, now_ns);
}

void OperatorNode::step(double t_s) {
  hear(static_cast<hal::TimeNs>(std::llround(t_s * 1e9)));
  // A keyed node's reset waits for the firmware's trip; the other actions go on time.
  const bool reset_ready = !reset_secoc_.keyed() || reset_secoc_.trip() != 0;
  auto it = pending_.begin();
  while (it != pending_.end() && it->at_s <= t_s) {
    if (!it->estop && !reset_ready) {
      ++it;
      continue;
    }
    send(*it);
    it = pending_.erase(it);
  }
}

}  // namespace parallax::sim
