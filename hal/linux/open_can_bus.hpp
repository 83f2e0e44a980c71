// Opens a CAN bus from its configuration string, so the firmware and every tool select
// the transport the same way:
//   udp:NAME          the user-space bus (any host, no privileges)
//   socketcan:IFACE   a SocketCAN interface (can0, vcan0)
#pragma once

#include <memory>
#include <string>

#include "hal/can_bus.hpp"

namespace hal::linux_backend {

struct OpenedCanBus {
  std::unique_ptr<CanBus> bus;  // null on failure
  std::string error;            // why it failed, for the user
};

OpenedCanBus open_can_bus(const std::string& spec);

}  // namespace hal::linux_backend
