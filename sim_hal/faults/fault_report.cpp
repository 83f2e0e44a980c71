#include <nlohmann/json.hpp>

#include "sim_hal/faults/fault_tally.hpp"

namespace parallax::sim {

std::string fault_report_json(const FaultScenario& s, const FaultTally& tally) {
  nlohmann::ordered_json j;
  j["file"] = s.source;
  j["seed"] = s.seed;
  j["applied"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    const Fault& f = s.faults[i];
    nlohmann::ordered_json a;
    a["kind"] = to_string(f.kind);
    a["start_s"] = f.start_s;
    a["end_s"] = f.end_s;
    a["strength"] = f.strength;
    a["target"] = to_string(f.target);
    if (f.kind == FaultKind::kCanBurst || f.kind == FaultKind::kEncoderGlitch)
      a["period_s"] = f.period_s;
    if (f.kind == FaultKind::kCanDelay) a["jitter_ms"] = f.jitter_ms;
    a["count"] = i < tally.counts.size() ? tally.counts[i] : 0;
    a["counted"] = count_unit(f.kind);
    j["applied"].push_back(a);
  }
  return j.dump();
}

}  // namespace parallax::sim
