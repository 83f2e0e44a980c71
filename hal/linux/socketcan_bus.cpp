#include "hal/linux/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hal/linux/can_error_state.hpp"
#include "hal/linux/deadline.hpp"

namespace hal::linux_backend {

static_assert(sizeof(CanFrame) == sizeof(can_frame));
static_assert(offsetof(CanFrame, can_id) == offsetof(can_frame, can_id));
static_assert(offsetof(CanFrame, len) == offsetof(can_frame, len));
static_assert(offsetof(CanFrame, data) == offsetof(can_frame, data));

SocketCanBus::SocketCanBus(const std::string& ifname)
    : ifname_(ifname), label_("socketcan:" + ifname) {
  open_socket();
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) close(fd_);
}

bool SocketCanBus::open_socket() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  state_ = CanBusState::kClosed;
  if (ifname_.empty() || ifname_.size() >= IFNAMSIZ) {
    error_ = "invalid CAN interface name '" + ifname_ + "'";
    return false;
  }
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error_ = (errno == EAFNOSUPPORT)
                 ? "AF_CAN is not supported by this kernel (no CAN support; use the udp: bus)"
                 : std::string("socket(PF_CAN): ") + std::strerror(errno);
    return false;
  }
  const unsigned idx = if_nametoindex(ifname_.c_str());
  if (idx == 0) {
    error_ = "CAN interface '" + ifname_ + "' not found (is it up? ip link add dev " + ifname_ +
             " type vcan)";
    close(fd);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    error_ = "bind(" + ifname_ + "): " + std::strerror(errno);
    close(fd);
    return false;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0) {
    error_ = std::string("CAN_RAW_ERR_FILTER: ") + std::strerror(errno);
    close(fd);
    return false;
  }
  fd_ = fd;
  state_ = CanBusState::kErrorActive;
  error_.clear();
  return apply_filters();
}

bool SocketCanBus::apply_filters() {
  if (fd_ < 0) return false;
  std::array<can_filter, kMaxCanFilters> kf{};
  std::size_t n = n_filters_;
  if (n == 0) {  // SocketCAN's empty list means "receive nothing"; ours means "all".
    kf[0] = {0, 0};
    n = 1;
  } else {
    for (std::size_t i = 0; i < n; ++i)
      kf[i] = {filters_[i].id, filters_[i].mask};
  }
  const auto bytes = static_cast<socklen_t>(n * sizeof(can_filter));
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), bytes) != 0) {
    error_ = std::string("CAN_RAW_FILTER: ") + std::strerror(errno);
    return false;
  }
  return true;
}

bool SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxCanFilters) return false;
  n_filters_ = filters.size();
  for (std::size_t i = 0; i < n_filters_; ++i)
    filters_[i] = filters[i];
  return fd_ < 0 || apply_filters();
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  if (fd_ < 0) return CanStatus::kClosed;
  if (frame.len > kCanMaxDlen) return CanStatus::kInvalidFrame;
  if (state_ == CanBusState::kBusOff) {
    ++counters_.tx_dropped;
    return CanStatus::kBusOff;
  }
  const ssize_t n = write(fd_, &frame, sizeof(frame));
  if (n == static_cast<ssize_t>(sizeof(frame))) {
    ++counters_.tx_frames;
    return CanStatus::kOk;
  }
  ++counters_.tx_dropped;
  if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) return CanStatus::kWouldBlock;
  ++counters_.io_errors;
  return CanStatus::kIoError;
}

CanStatus SocketCanBus::receive(CanFrame& out, TimeNs timeout_ns) {
  if (fd_ < 0) return CanStatus::kClosed;
  const Deadline deadline(timeout_ns);
  // Bounded: error frames and filtered frames do not end the wait, but at most this many
  // are consumed per call so a babbling bus cannot hold the caller.
  for (int i = 0; i < 64; ++i) {
    CanFrame f;
    const ssize_t n = read(fd_, &f, sizeof(f));
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        ++counters_.io_errors;
        return CanStatus::kIoError;
      }
      if (!deadline.wait_readable(fd_)) return CanStatus::kTimeout;
      continue;
    }
    if (n != static_cast<ssize_t>(sizeof(f)) || f.len > kCanMaxDlen) {
      ++counters_.rx_malformed;
      continue;
    }
    if (f.is_error()) {
      state_ = apply_error_frame(f, state_, counters_);
      continue;
    }
    ++counters_.rx_frames;
    out = f;
    return CanStatus::kOk;
  }
  return CanStatus::kTimeout;
}

bool SocketCanBus::recover() {
  if (!open_socket()) return false;
  ++counters_.recoveries;
  return true;
}

}  // namespace hal::linux_backend
