// The CAN transport the firmware sees. Backends: SocketCAN (hal/linux, real or vcan
// interfaces) and the user-space UDP bus (hal/linux, for hosts without kernel CAN). The
// firmware cannot tell them apart except by the configuration string that opened them.
#pragma once

#include <cstdint>
#include <span>

#include "hal/can_frame.hpp"
#include "hal/clock.hpp"

namespace hal {

// ISO 11898 fault confinement states, as the controller reports them.
enum class CanBusState : std::uint8_t {
  kErrorActive,   // normal operation
  kErrorWarning,  // an error counter passed 96
  kErrorPassive,  // an error counter passed 127
  kBusOff,        // transmit error counter passed 255: the node has left the bus
  kClosed,        // not open (or failed to open)
};

const char* to_string(CanBusState s);

enum class CanStatus : std::uint8_t {
  kOk,
  kTimeout,       // receive: nothing arrived in time
  kWouldBlock,    // send: transmit queue full, frame not sent (counted)
  kBusOff,        // send refused while bus-off
  kInvalidFrame,  // send: dlc > 8 or id out of range
  kIoError,       // the OS reported an error (counted, errno kept)
  kClosed,
};

const char* to_string(CanStatus s);

struct CanCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;        // data frames delivered to the caller
  std::uint64_t rx_filtered = 0;      // frames dropped by the acceptance filters
  std::uint64_t rx_error_frames = 0;  // error frames seen (bus errors, controller state)
  std::uint64_t rx_malformed = 0;     // datagrams / frames that were not a valid CAN frame
  std::uint64_t tx_dropped = 0;       // send attempts that did not reach the bus
  std::uint64_t io_errors = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t recoveries = 0;
};

inline constexpr std::size_t kMaxCanFilters = 16;

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Never blocks. A frame that cannot be queued is dropped and counted.
  virtual CanStatus send(const CanFrame& frame) = 0;

  // Waits at most timeout_ns (0 = poll) for a data frame that passes the filters.
  // Error frames update state() and counters() and are not returned.
  virtual CanStatus receive(CanFrame& out, TimeNs timeout_ns) = 0;

  // Replaces the acceptance filters (at most kMaxCanFilters); an empty set accepts all.
  virtual bool set_filters(std::span<const CanFilter> filters) = 0;

  [[nodiscard]] virtual CanBusState state() const = 0;
  [[nodiscard]] virtual const CanCounters& counters() const = 0;

  // Attempts to leave bus-off (re-open the channel). True when the bus is usable again.
  virtual bool recover() = 0;

  // Name of the channel as given in the configuration, for logs ("vcan0", "udp:robot").
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hal
