// SocketCAN backend: one non-blocking CAN_RAW socket bound to an interface (can0, vcan0).
// Error frames are subscribed to and turned into the bus state; bus-off is left by
// re-opening the socket once the driver has restarted the controller (restart-ms, set by
// the system integrator with `ip link set can0 type can restart-ms 100`).
#pragma once

#include <array>
#include <string>

#include "hal/can_bus.hpp"

namespace hal::linux_backend {

class SocketCanBus final : public CanBus {
 public:
  // Opens `ifname`. On failure the bus is kClosed and error() says why (for example
  // "AF_CAN is not supported by this kernel (no CAN support; use the udp: bus)").
  explicit SocketCanBus(const std::string& ifname);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& error() const { return error_; }

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, TimeNs timeout_ns) override;
  bool set_filters(std::span<const CanFilter> filters) override;
  [[nodiscard]] CanBusState state() const override { return state_; }
  [[nodiscard]] const CanCounters& counters() const override { return counters_; }
  bool recover() override;
  [[nodiscard]] const char* name() const override { return label_.c_str(); }

 private:
  bool open_socket();
  bool apply_filters();

  std::string ifname_;
  std::string label_;
  std::string error_;
  int fd_ = -1;
  CanBusState state_ = CanBusState::kClosed;
  CanCounters counters_{};
  std::array<CanFilter, kMaxCanFilters> filters_{};
  std::size_t n_filters_ = 0;
};

}  // namespace hal::linux_backend
