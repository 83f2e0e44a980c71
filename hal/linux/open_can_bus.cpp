#include "hal/linux/open_can_bus.hpp"

#include "hal/linux/socketcan_bus.hpp"
#include "hal/linux/udp_can_bus.hpp"

namespace hal::linux_backend {

OpenedCanBus open_can_bus(const std::string& spec) {
  OpenedCanBus r;
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "udp") {
    auto bus = std::make_unique<UdpCanBus>(arg);
    if (!bus->is_open()) {
      r.error = bus->error();
      return r;
    }
    r.bus = std::move(bus);
  } else if (kind == "socketcan") {
    auto bus = std::make_unique<SocketCanBus>(arg);
    if (!bus->is_open()) {
      r.error = bus->error();
      return r;
    }
    r.bus = std::move(bus);
  } else {
    r.error = "unknown CAN bus '" + spec + "' (expected udp:NAME or socketcan:IFACE)";
  }
  return r;
}

}  // namespace hal::linux_backend
