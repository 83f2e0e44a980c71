// Clock jitter: the time the simulator publishes to the firmware (lockstep) is the true
// tick time plus a seeded offset drawn uniformly from ± strength ms for each tick of an
// active clock_jitter fault, and never less than the time published before (a monotonic
// clock that runs unevenly, never backwards). The plant and camera keep the true time.
#pragma once

#include <cmath>
#include <vector>

#include "hal/clock.hpp"
#include "sim_hal/faults/fault_scenario.hpp"
#include "sim_hal/faults/fault_tally.hpp"
#include "sim_hal/plant/seeded_normal.hpp"

namespace parallax::sim {

class ClockJitter {
 public:
  ClockJitter(const FaultScenario& scenario, FaultTally& tally)
      : scenario_(scenario), tally_(tally) {
    for (std::size_t i = 0; i < scenario.faults.size(); ++i)
      rng_.emplace_back(fault_stream_seed(scenario, i, kClockNode));
  }

  // The time to publish for true time t_ns.
  hal::TimeNs published_ns(hal::TimeNs t_ns) {
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    hal::TimeNs out = t_ns;
    for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
      const Fault& f = scenario_.faults[i];
      if (f.kind != FaultKind::kClockJitter || !f.active(t_s)) continue;
      const double offset_ms = f.strength * (2.0 * rng_[i].uniform() - 1.0);
      out += static_cast<hal::TimeNs>(std::llround(offset_ms * 1e6));
      tally_.add(i);
    }
    out = std::max(out, last_ns_);
    last_ns_ = out;
    return out;
  }

 private:
  static constexpr int kClockNode = 11;
  const FaultScenario& scenario_;
  FaultTally& tally_;
  std::vector<SeededNormal> rng_;
  hal::TimeNs last_ns_ = 0;
};

}  // namespace parallax::sim
