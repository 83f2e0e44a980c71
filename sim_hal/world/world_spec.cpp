#include "sim_hal/world/world_spec.hpp"

namespace parallax::sim {

SpecHead parse_spec_head(const std::string& spec, const std::string& prefix,
                         const std::string& kind) {
  SpecHead out;
  if (spec.rfind(prefix, 0) != 0) {
    out.error = "\"" + spec + "\": a " + kind + " spec starts with \"" + prefix + "\"";
    return out;
  }
  const std::string rest = spec.substr(prefix.size());
  for (std::size_t pos = 0;;) {
    const std::size_t comma = rest.find(',', pos);
    out.items.push_back(
        rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (!parse_number(out.items[0], out.seed)) {
    out.error = spec + ": seed must be a non-negative integer, got \"" + out.items[0] + "\"";
  }
  return out;
}

}  // namespace parallax::sim
