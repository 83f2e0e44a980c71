#include "hal/linux/udp_can_bus.hpp"

#include <arpa/inet.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "hal/linux/can_error_state.hpp"
#include "hal/linux/deadline.hpp"

namespace hal::linux_backend {

namespace {

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// Sent from 127.0.0.1 by a port of the block starting at `base` (the header's single-user
// note: this keeps out stray senders, not a process that binds a free slot).
bool from_block(const sockaddr_in& from, socklen_t from_len, std::uint16_t base) {
  if (from_len != sizeof(sockaddr_in) || from.sin_family != AF_INET) return false;
  if (from.sin_addr.s_addr != htonl(INADDR_LOOPBACK)) return false;
  const unsigned port = ntohs(from.sin_port);
  return port >= base && port < static_cast<unsigned>(base) + UdpCanBus::kSlots;
}

// A socket filter (classic BPF, no privileges needed) that drops, in the kernel, a datagram
// of another bus sharing the block: the datagram's size, this format's magic and another
// tag. Such datagrams then never take room in the receive queue, nor one of receive()'s 64
// reads: a busy bus sharing the block (another HIL mission) had its datagrams queued ahead of
// this bus's frames, receive() gave up after 64 of them, and this bus's frames were read
// cycles late — a lockstep run then depended on how fast the other mission ran. Anything
// else (malformed, from outside the block) still reaches receive() and is counted there.
// A UDP socket's filter sees the packet from the UDP header (8 bytes) on.
bool attach_other_bus_filter(int fd, const std::array<std::uint8_t, UdpCanBus::kHeaderSize>& h) {
  constexpr std::uint32_t kUdpHeader = 8;
  const auto word = [&h](std::size_t at) {  // bytes at..at+3 as BPF loads them (big-endian)
    return (std::uint32_t{h[at]} << 24U) | (std::uint32_t{h[at + 1]} << 16U) |
           (std::uint32_t{h[at + 2]} << 8U) | std::uint32_t{h[at + 3]};
  };
  std::array<sock_filter, 8> code = {{
      BPF_STMT(BPF_LD | BPF_W | BPF_LEN, 0),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kUdpHeader + UdpCanBus::kDatagramSize, 0, 5),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kUdpHeader),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, word(0), 0, 3),  // not this format: keep
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kUdpHeader + 4),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, word(4), 1, 0),  // this bus's tag: keep
      BPF_STMT(BPF_RET | BPF_K, 0),                        // another bus's: drop
      BPF_STMT(BPF_RET | BPF_K, 0xFFFFFFFFU),              // keep
  }};
  const sock_fprog prog{static_cast<unsigned short>(code.size()), code.data()};
  return setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof(prog)) == 0;
}

}  // namespace

std::uint16_t UdpCanBus::base_port(const std::string& bus_name) {
  std::uint32_t h = 2166136261U;  // FNV-1a, 32 bit
  for (const char c : bus_name) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 16777619U;
  }
  return static_cast<std::uint16_t>(kPortBase + (h % kPortBlocks) * kSlots);
}

std::uint32_t UdpCanBus::bus_tag(const std::string& bus_name) {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a, 64 bit (not the block's hash)
  for (const char c : bus_name) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ULL;
  }
  return static_cast<std::uint32_t>(h ^ (h >> 32U));
}

UdpCanBus::UdpCanBus(const std::string& bus_name, UdpBusFaults faults)
    : label_("udp:" + bus_name), base_(base_port(bus_name)) {
  set_faults(faults);
  const std::uint32_t tag = bus_tag(bus_name);
  for (std::size_t i = 0; i < kMagic.size(); ++i)
    header_[i] = kMagic[i];
  for (std::size_t i = 0; i < 4; ++i)
    header_[kMagic.size() + i] = static_cast<std::uint8_t>(tag >> (8U * i));
  if (bus_name.empty()) {
    error_ = "udp bus needs a name (udp:NAME)";
    return;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = std::string("socket(AF_INET, SOCK_DGRAM): ") + std::strerror(errno);
    return;
  }
  const int rcvbuf = 1 << 20;  // ~ 1 s of a fully loaded 500 kbit/s bus
  (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  kernel_filter_ = attach_other_bus_filter(fd, header_);
  for (int s = 0; s < kSlots; ++s) {
    const sockaddr_in a = loopback(static_cast<std::uint16_t>(base_ + s));
    if (bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0) {
      slot_ = s;
      break;
    }
  }
  if (slot_ < 0) {
    error_ = "udp bus '" + bus_name + "': all " + std::to_string(kSlots) + " node slots (ports " +
             std::to_string(base_) + ".." + std::to_string(base_ + kSlots - 1) +
             ") are taken (by its nodes, those of another bus whose name has the same block, "
             "or another program)";
    close(fd);
    return;
  }
  fd_ = fd;
  state_ = CanBusState::kErrorActive;
}

UdpCanBus::~UdpCanBus() {
  if (fd_ >= 0) close(fd_);
}

void UdpCanBus::set_faults(const UdpBusFaults& faults) {
  faults_ = faults;
  rng_state_ = faults.seed;
}

double UdpCanBus::next_uniform() {  // splitmix64 → [0, 1)
  std::uint64_t z = (rng_state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  z ^= z >> 31U;
  return static_cast<double>(z >> 11U) * 0x1.0p-53;
}

bool UdpCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxCanFilters) return false;
  n_filters_ = filters.size();
  for (std::size_t i = 0; i < n_filters_; ++i)
    filters_[i] = filters[i];
  return true;
}

bool UdpCanBus::passes_filters(const CanFrame& f) const {
  if (n_filters_ == 0) return true;
  for (std::size_t i = 0; i < n_filters_; ++i) {
    if (filters_[i].accepts(f)) return true;
  }
  return false;
}

CanStatus UdpCanBus::send(const CanFrame& frame) {
  if (fd_ < 0) return CanStatus::kClosed;
  if (frame.len > kCanMaxDlen) return CanStatus::kInvalidFrame;
  if (state_ == CanBusState::kBusOff && !frame.is_error()) {
    ++counters_.tx_dropped;
    return CanStatus::kBusOff;
  }
  CanFrame wire = frame;
  if (faults_.loss_rate > 0.0 && next_uniform() < faults_.loss_rate) {
    ++fault_counters_.injected_losses;
    ++counters_.tx_frames;  // the sender believes it went out, as on a real bus
    return CanStatus::kOk;
  }
  if (faults_.corrupt_rate > 0.0 && wire.len > 0 && next_uniform() < faults_.corrupt_rate) {
    const auto bit = static_cast<unsigned>(next_uniform() * wire.len * 8);
    wire.data[bit / 8] = static_cast<std::uint8_t>(wire.data[bit / 8] ^ (1U << (bit % 8)));
    ++fault_counters_.injected_corruptions;
  }
  std::array<std::uint8_t, kDatagramSize> datagram{};
  std::memcpy(datagram.data(), header_.data(), kHeaderSize);
  std::memcpy(datagram.data() + kHeaderSize, &wire, sizeof(wire));
  // One system call for the kSlots − 1 datagrams (sendmmsg): a call per slot cost the
  // control task most of its cycle. An unbound slot answers with ICMP port-unreachable, which
  // an unconnected UDP socket does not report: sending to empty slots is free of errors.
  std::array<sockaddr_in, kSlots> to{};
  std::array<iovec, kSlots> iov{};
  std::array<mmsghdr, kSlots> msgs{};
  unsigned n = 0;
  for (int s = 0; s < kSlots; ++s) {
    if (s == slot_) continue;
    to[n] = loopback(static_cast<std::uint16_t>(base_ + s));
    iov[n] = {datagram.data(), datagram.size()};
    msgs[n].msg_hdr.msg_name = &to[n];
    msgs[n].msg_hdr.msg_namelen = sizeof(sockaddr_in);
    msgs[n].msg_hdr.msg_iov = &iov[n];
    msgs[n].msg_hdr.msg_iovlen = 1;
    ++n;
  }
  // sendmmsg stops at the first datagram that fails (none should, see above); the rest
  // then go one call each, so a failure never silences the slots after it.
  const int sent = sendmmsg(fd_, msgs.data(), n, 0);
  for (unsigned i = sent < 0 ? 0U : static_cast<unsigned>(sent); i < n; ++i)
    (void)sendmsg(fd_, &msgs[i].msg_hdr, 0);
  ++counters_.tx_frames;
  return CanStatus::kOk;
}

CanStatus UdpCanBus::receive(CanFrame& out, TimeNs timeout_ns) {
  if (fd_ < 0) return CanStatus::kClosed;
  const Deadline deadline(timeout_ns);
  for (int i = 0; i < 64; ++i) {  // bounded, as in the SocketCAN backend
    std::array<std::uint8_t, 64> buf{};
    sockaddr_in from{};
    socklen_t from_len = sizeof(from);
    const ssize_t n =
        recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNREFUSED) {
        ++counters_.io_errors;
        return CanStatus::kIoError;
      }
      if (!deadline.wait_readable(fd_)) return CanStatus::kTimeout;
      continue;
    }
    if (!from_block(from, from_len, base_)) {
      ++fault_counters_.rx_foreign;
      continue;
    }
    if (n != static_cast<ssize_t>(kDatagramSize) ||
        std::memcmp(buf.data(), kMagic.data(), kMagic.size()) != 0) {
      ++counters_.rx_malformed;
      continue;
    }
    if (std::memcmp(buf.data() + kMagic.size(), header_.data() + kMagic.size(),
                    kHeaderSize - kMagic.size()) != 0) {
      ++fault_counters_.rx_other_bus;  // a bus sharing the block: not ours, not an error
      continue;
    }
    CanFrame f;
    std::memcpy(&f, buf.data() + kHeaderSize, sizeof(f));
    if (f.len > kCanMaxDlen) {
      ++counters_.rx_malformed;
      continue;
    }
    if (f.is_error()) {
      state_ = apply_error_frame(f, state_, counters_);
      continue;
    }
    if (!passes_filters(f)) {
      ++counters_.rx_filtered;
      continue;
    }
    ++counters_.rx_frames;
    out = f;
    return CanStatus::kOk;
  }
  return CanStatus::kTimeout;
}

bool UdpCanBus::recover() {
  if (fd_ < 0) return false;
  if (state_ == CanBusState::kBusOff) ++counters_.recoveries;
  state_ = CanBusState::kErrorActive;
  return true;
}

}  // namespace hal::linux_backend
