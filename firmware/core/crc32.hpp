// CRC-32/ISO-HDLC, the zlib/PNG/Ethernet CRC (poly 0x04C11DB7 reflected = 0xEDB88320, init
// 0xFFFFFFFF, reflect in/out, xor-out 0xFFFFFFFF; check("123456789") = 0xCBF43926). It
// protects model and policy files, so an exporter can compute it with zlib.crc32 / any zlib
// binding. Table-driven and constexpr, like firmware/can/crc8.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace parallax::core {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int b = 0; b < 8; ++b)
      c = (c & 1U) != 0 ? (0xEDB88320U ^ (c >> 1U)) : (c >> 1U);
    t[i] = c;
  }
  return t;
}
inline constexpr auto kCrc32Table = make_crc32_table();
}  // namespace detail

// Running CRC over several pieces: crc = crc32_update(kCrc32Init, a); crc32_update(crc, b)...;
// then crc32_final(crc).
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFU;
constexpr std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes)
    crc = detail::kCrc32Table[(crc ^ b) & 0xFFU] ^ (crc >> 8U);
  return crc;
}
constexpr std::uint32_t crc32_final(std::uint32_t crc) {
  return crc ^ 0xFFFFFFFFU;
}

constexpr std::uint32_t crc32_ieee(std::span<const std::uint8_t> bytes) {
  return crc32_final(crc32_update(kCrc32Init, bytes));
}

}  // namespace parallax::core
