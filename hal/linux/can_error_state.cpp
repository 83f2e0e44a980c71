#include "hal/linux/can_error_state.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace hal::linux_backend {

CanBusState apply_error_frame(const CanFrame& err, CanBusState state, CanCounters& counters) {
  ++counters.rx_error_frames;
  const std::uint32_t cls = err.can_id & CAN_ERR_MASK;
  if ((cls & CAN_ERR_BUSOFF) != 0U) {
    if (state != CanBusState::kBusOff) ++counters.bus_off_events;
    return CanBusState::kBusOff;
  }
  if ((cls & CAN_ERR_RESTARTED) != 0U) {
    ++counters.recoveries;
    return CanBusState::kErrorActive;
  }
  if ((cls & CAN_ERR_CRTL) != 0U && err.len >= 2) {
    const std::uint8_t ctrl = err.data[1];
    if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      return CanBusState::kErrorPassive;
    }
    if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0U) {
      return CanBusState::kErrorWarning;
    }
    if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0U) return CanBusState::kErrorActive;
  }
  return state;
}

CanFrame make_bus_off_error_frame() {
  CanFrame f;
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  f.len = CAN_ERR_DLC;
  return f;
}

CanFrame make_restarted_error_frame() {
  CanFrame f;
  f.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  f.len = CAN_ERR_DLC;
  return f;
}

}  // namespace hal::linux_backend
