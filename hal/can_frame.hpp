// A classic CAN frame with exactly the memory layout of Linux's `struct can_frame`
// (linux/can.h), so SocketCAN, the user-space bus and candump logs all carry the same 16
// bytes. The Linux backend static_asserts the equivalence.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace hal {

// Flags in the top bits of can_id, as in linux/can.h.
inline constexpr std::uint32_t kCanEffFlag = 0x80000000U;  // 29-bit extended id
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000U;  // remote transmission request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // error frame (from the driver)
inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFU;
inline constexpr std::size_t kCanMaxDlen = 8;

struct alignas(8) CanFrame {
  std::uint32_t can_id = 0;  // 11/29-bit id plus the flags above
  std::uint8_t len = 0;      // payload length, 0..8
  std::uint8_t pad = 0;
  std::uint8_t res0 = 0;
  std::uint8_t len8_dlc = 0;  // unused here (classic CAN only)
  std::array<std::uint8_t, kCanMaxDlen> data{};

  [[nodiscard]] constexpr bool is_extended() const { return (can_id & kCanEffFlag) != 0; }
  [[nodiscard]] constexpr bool is_error() const { return (can_id & kCanErrFlag) != 0; }
  [[nodiscard]] constexpr bool is_remote() const { return (can_id & kCanRtrFlag) != 0; }
  [[nodiscard]] constexpr std::uint32_t id() const {
    return can_id & (is_extended() ? kCanEffMask : kCanSffMask);
  }
};
static_assert(sizeof(CanFrame) == 16, "CanFrame must match struct can_frame");
static_assert(offsetof(CanFrame, data) == 8, "CanFrame must match struct can_frame");

// An acceptance filter with SocketCAN's semantics: a frame passes when
// (frame.can_id & mask) == (id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;

  [[nodiscard]] constexpr bool accepts(const CanFrame& f) const {
    return (f.can_id & mask) == (id & mask);
  }
};

// Builds a standard-id data frame; payload longer than 8 bytes is cut at 8.
constexpr CanFrame make_frame(std::uint32_t id, const std::uint8_t* payload, std::size_t n) {
  CanFrame f;
  f.can_id = id & kCanSffMask;
  f.len = static_cast<std::uint8_t>(n > kCanMaxDlen ? kCanMaxDlen : n);
  for (std::size_t i = 0; i < f.len; ++i)
    f.data[i] = payload[i];
  return f;
}

}  // namespace hal
