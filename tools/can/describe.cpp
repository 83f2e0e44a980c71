#include "tools/can/describe.hpp"

#include <cmath>
#include <cstdio>

#include "firmware/can/protocol.hpp"

namespace parallax::tools {

std::string describe_frame(const hal::CanFrame& f) {
  char buf[64];
  if (f.is_error()) {
    std::snprintf(buf, sizeof(buf), "ERROR-FRAME    class=0x%08X", f.can_id & hal::kCanEffMask);
    return buf;
  }
  const can::MessageSpec* m = can::find_message(f.id());
  if (m == nullptr || f.is_extended()) {
    std::snprintf(buf, sizeof(buf), "UNKNOWN 0x%03X  len=%u", f.id(), f.len);
    return buf;
  }
  std::snprintf(buf, sizeof(buf), "%-14.*s", static_cast<int>(m->name.size()), m->name.data());
  std::string out = buf;
  if (f.len != m->dlc) {
    std::snprintf(buf, sizeof(buf), " wrong length %u (DBC says %u)", f.len, m->dlc);
    return out + buf;
  }
  can::Payload data = f.data;
  for (const auto& s : m->signals) {
    if (s.name == "CRC") continue;
    const std::int64_t raw = can::raw_to_int(can::extract_raw(data, s), s);
    const double v = static_cast<double>(raw) * s.factor + s.offset;
    if (s.name == "MAC") {  // bytes, not a quantity (firmware/can/SECOC.md)
      std::snprintf(buf, sizeof(buf), " MAC=%02X%02X%02X", f.data[5], f.data[6], f.data[7]);
    } else if (std::fabs(s.factor - 1.0) < 1e-12 && s.offset == 0.0) {
      std::snprintf(buf, sizeof(buf), " %.*s=%lld%.*s", static_cast<int>(s.name.size()),
                    s.name.data(), static_cast<long long>(raw), static_cast<int>(s.unit.size()),
                    s.unit.data());
    } else {
      std::snprintf(buf, sizeof(buf), " %.*s=%.3f%.*s", static_cast<int>(s.name.size()),
                    s.name.data(), v, static_cast<int>(s.unit.size()), s.unit.data());
    }
    out += buf;
  }
  return out;
}

}  // namespace parallax::tools
