// How often each fault of a scenario acted (frames lost, bits flipped, ms stalled, ...),
// indexed like FaultScenario::faults; the injectors add to it and the simulator's report
// lists it (fault_report.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim_hal/faults/fault_scenario.hpp"

namespace parallax::sim {

struct FaultTally {
  std::vector<std::uint64_t> counts;
  explicit FaultTally(std::size_t n = 0) : counts(n, 0) {}
  void add(std::size_t fault_index, std::uint64_t n = 1) {
    if (fault_index < counts.size()) counts[fault_index] += n;
  }
};

// {"file", "seed", "applied": [{kind, start_s, end_s, strength, target, count, counted}]}
std::string fault_report_json(const FaultScenario& s, const FaultTally& tally);

}  // namespace parallax::sim
