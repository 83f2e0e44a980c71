// The user-space virtual CAN bus, for hosts whose kernel has no CAN (no vcan possible).
//
// Wire: every node of bus NAME binds one UDP port on 127.0.0.1 in a block of kSlots ports
// derived from NAME (base_port: FNV-1a 32 mod kPortBlocks), and sends each frame as one
// 24-byte datagram to every other port of the block:
//
//   bytes 0..3    magic "PXC" and the format version (1): 50 58 43 01
//   bytes 4..7    the bus tag, bus_tag(NAME), little-endian: FNV-1a 64 of NAME, its two
//                 halves xor-ed (a hash independent of the block's)
//   bytes 8..23   the raw `struct can_frame` bytes (can_id in host byte order, as SocketCAN)
//
// So every frame reaches every other node, a node never hears itself (like SocketCAN without
// CAN_RAW_RECV_OWN_MSGS), nothing needs privileges, and tcpdump/tshark on lo can watch the
// bus. There are kPortBlocks blocks only, so two buses with different names can share one
// (m25469 and m25472 do): the tag tells them apart. A socket filter drops a datagram whose
// tag is not its own bus's in the kernel, so that a busy bus sharing the block neither fills
// this node's receive queue nor delays its frames (it did: a lockstep mission's run changed
// with the speed of another mission sharing its block); should the filter not attach
// (kernel_filter() false), receive() drops them and counts them in rx_other_bus (not a CAN
// error: another bus's frame, not a broken one). One of another size, magic or version is
// rx_malformed. Buses that
// share a block do share its kSlots ports: together they hold at most kSlots nodes, and the
// node that finds no free port is not opened (error() says so). Two names with the same block
// and the same tag (about one pair in 2^32 of those sharing a block) would still hear each
// other.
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
// sender on the host is not heard. But UDP carries no sender identity, and the tag is a
// name's hash, not a secret: a local process of any user that binds a free slot of the
// block is a node — it hears every frame and can send any, an error frame that puts every
// node bus-off included. On a host shared with untrusted users, run the simulated
// robot in its own network namespace or VM (the vcan VM of tools/parallax vcan-vm). The
// authenticated commands (SecOC) keep such a node from driving the wheels (only WHEEL_CMD
// is authenticated), not from stopping the robot (ESTOP, bus-off) or feeding it false wheel
// feedback.
#pragma once

#include <array>
#include <cstddef>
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
  // Datagrams of another bus sharing the block that reached receive(), dropped (0 while the
  // kernel filter drops them first, UdpCanBus::kernel_filter()).
  std::uint64_t rx_other_bus = 0;
};

class UdpCanBus final : public CanBus {
 public:
  static constexpr int kSlots = 16;                   // nodes per block (its buses share them)
  static constexpr std::uint16_t kPortBase = 10000;   // below Linux's ephemeral range
  static constexpr std::uint16_t kPortBlocks = 1400;  // ports 10000..32399
  // The datagram (header comment): kHeaderSize bytes of magic and tag, then the frame.
  static constexpr std::array<std::uint8_t, 4> kMagic = {0x50, 0x58, 0x43, 0x01};  // "PXC" v1
  static constexpr std::size_t kHeaderSize = 8;
  static constexpr std::size_t kDatagramSize = kHeaderSize + sizeof(CanFrame);  // 24

  explicit UdpCanBus(const std::string& bus_name, UdpBusFaults faults = {});
  ~UdpCanBus() override;
  UdpCanBus(const UdpCanBus&) = delete;
  UdpCanBus& operator=(const UdpCanBus&) = delete;

  // First port of bus `name`'s block (documented so other tools can join the bus).
  static std::uint16_t base_port(const std::string& bus_name);
  // The tag every datagram of bus `name` carries (bytes 4..7, little-endian).
  static std::uint32_t bus_tag(const std::string& bus_name);

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] int slot() const { return slot_; }
  // The socket filter that drops other buses' datagrams in the kernel is attached.
  [[nodiscard]] bool kernel_filter() const { return kernel_filter_; }
  void set_faults(const UdpBusFaults& faults);
  // Injected faults, refused senders and other buses' datagrams (UdpBusCounters).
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
  std::array<std::uint8_t, kHeaderSize> header_{};  // magic and this bus's tag
  int slot_ = -1;
  int fd_ = -1;
  bool kernel_filter_ = false;
  CanBusState state_ = CanBusState::kClosed;
  CanCounters counters_{};
  UdpBusFaults faults_{};
  UdpBusCounters fault_counters_{};
  std::uint64_t rng_state_ = 0;
  std::array<CanFilter, kMaxCanFilters> filters_{};
  std::size_t n_filters_ = 0;
};

}  // namespace hal::linux_backend
