// CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, reflect no, xor-out 0xFF; check("123456789") =
// 0x4B), the CRC of AUTOSAR's E2E profile 1 and of its Crc_CalculateCRC8. Table-driven,
// constexpr, so the table lives in flash and the function is usable in static_asserts.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace parallax::can {

namespace detail {
constexpr std::array<std::uint8_t, 256> make_crc8_j1850_table() {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned c = i;
    for (int b = 0; b < 8; ++b)
      c = (c & 0x80U) != 0 ? ((c << 1U) ^ 0x1DU) : (c << 1U);
    t[i] = static_cast<std::uint8_t>(c & 0xFFU);
  }
  return t;
}
inline constexpr auto kCrc8J1850Table = make_crc8_j1850_table();
}  // namespace detail

// Running CRC over several pieces: crc = crc8_update(crc8_init, a); crc8_update(crc, b)...;
// then crc8_final(crc).
inline constexpr std::uint8_t kCrc8Init = 0xFF;
constexpr std::uint8_t crc8_update(std::uint8_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes)
    crc = detail::kCrc8J1850Table[crc ^ b];
  return crc;
}
constexpr std::uint8_t crc8_final(std::uint8_t crc) {
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

constexpr std::uint8_t crc8_j1850(std::span<const std::uint8_t> bytes) {
  return crc8_final(crc8_update(kCrc8Init, bytes));
}

}  // namespace parallax::can
