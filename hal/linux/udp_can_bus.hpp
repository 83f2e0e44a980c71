// The user-space virtual CAN bus, for hosts whose kernel has no CAN (no vcan possible).
//
// Wire: every node of bus NAME binds one UDP port on 127.0.0.1 in a block of kSlots ports
// derived from NAME (FNV-1a), and sends each frame as one 16-byte datagram holding the raw
// `struct can_frame` bytes to every other port of the block. So every frame reaches every
// other node, a node never hears itself (like SocketCAN without CAN_RAW_RECV_OWN_MSGS),
// nothing needs privileges, and tcpdump/tshark on lo can watch the bus.
//
// Fault injection (for tests and the fault matrix): per-frame loss and single-bit
// corruption at the sender, from a seeded generator, so a run is repeatable. Error frames
// (bus-off, restarted) travel like data frames and drive every receiver's state, just as a
// SocketCAN driver's would.
//
// Single-user: the bus is a development and test transport for one user's processes on one
// host, like the vcan interface it stands in for (any local user may open a CAN_RAW socket
// on vcan0). A receiver takes datagrams only from 127.0.0.1 and from a port of its own
// bus's block (anything else is dropped and counted in rx_foreign), so a stray or random
// sender on the host is not heard. But UDP carries no sender identity: a local process of
// any user that binds a free slot of the block is a node — it hears every frame and can send
// any, an error frame that puts every node bus-off included. On a host shared with
// untrusted users, run the simulated robot in its own network namespace or VM (the vcan VM
// of tools/parallax vcan-vm). The authenticated commands (SecOC) keep such a node from
// driving the wheels (only WHEEL_CMD is authenticated), not from stopping the robot (ESTOP,
// bus-off) or feeding it false wheel feedback.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hal/can_bus.hpp"

namespace hal::linux_backend {

struct UdpBusFaults {
  double loss_rate = 0.0;     // probability a sent frame reaches no one
  double corrupt_rate = 0.0;  // probability one random payload bit is flipped
  std::uint64_t seed = 1;
};

// What only this transport counts (the CanCounters are the firmware's view).
struct UdpBusCounters {
  std::uint64_t injected_losses = 0;
  std::uint64_t injected_corruptions = 0;
  std::uint64_t rx_foreign = 0;  // datagrams from outside the bus's port block, dropped
};

class UdpCanBus final : public CanBus {
 public:
  static constexpr int kSlots = 16;                   // nodes per bus
  static constexpr std::uint16_t kPortBase = 10000;   // below Linux's ephemeral range
  static constexpr std::uint16_t kPortBlocks = 1400;  // ports 10000..32399

  explicit UdpCanBus(const std::string& bus_name, UdpBusFaults faults = {});
  ~UdpCanBus() override;
  UdpCanBus(const UdpCanBus&) = delete;
  UdpCanBus& operator=(const UdpCanBus&) = delete;

  // First port of bus `name`'s block (documented so other tools can join the bus).
  static std::uint16_t base_port(const std::string& bus_name);

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] int slot() const { return slot_; }
  void set_faults(const UdpBusFaults& faults);
  // Injected faults and refused senders (UdpBusCounters).
  [[nodiscard]] const UdpBusCounters& fault_counters() const { return fault_counters_; }

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, TimeNs timeout_ns) override;
  bool set_filters(std::span<const CanFilter> filters) override;
  [[nodiscard]] CanBusState state() const override { return state_; }
  [[nodiscard]] const CanCounters& counters() const override { return counters_; }
  bool recover() override;
  [[nodiscard]] const char* name() const override { return label_.c_str(); }

 private:
  [[nodiscard]] bool passes_filters(const CanFrame& f) const;
  double next_uniform();

  std::string label_;
  std::string error_;
  std::uint16_t base_ = 0;
  int slot_ = -1;
  int fd_ = -1;
  CanBusState state_ = CanBusState::kClosed;
  CanCounters counters_{};
  UdpBusFaults faults_{};
  UdpBusCounters fault_counters_{};
  std::uint64_t rng_state_ = 0;
  std::array<CanFilter, kMaxCanFilters> filters_{};
  std::size_t n_filters_ = 0;
};

}  // namespace hal::linux_backend
