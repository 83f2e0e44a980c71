// Turns SocketCAN error frames (linux/can/error.h) into the bus state and counters. Shared
// by the SocketCAN backend and the user-space bus, whose fault injector sends the same
// error frames a real controller driver would.
#pragma once

#include "hal/can_bus.hpp"

namespace hal::linux_backend {

// Applies one error frame to `state`/`counters`. Returns the new state.
CanBusState apply_error_frame(const CanFrame& err, CanBusState state, CanCounters& counters);

// Builds the error frame a driver sends when the controller goes bus-off.
CanFrame make_bus_off_error_frame();
// ... and when it has been restarted (back to error-active).
CanFrame make_restarted_error_frame();

}  // namespace hal::linux_backend
