// CRC-32/ISO-HDLC (zlib) against the CRC catalogue's check value and zlib's known results.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string_view>

#include "firmware/core/crc32.hpp"

namespace parallax::core {
namespace {

std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc32, CatalogueCheckValue) {
  EXPECT_EQ(crc32_ieee(bytes("123456789")), 0xCBF43926U);
}

TEST(Crc32, KnownZlibValues) {
  EXPECT_EQ(crc32_ieee(bytes("")), 0x00000000U);
  EXPECT_EQ(crc32_ieee(bytes("a")), 0xE8B7BE43U);
  EXPECT_EQ(crc32_ieee(bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339U);
}

TEST(Crc32, PiecewiseEqualsWhole) {
  const auto all = bytes("123456789");
  std::uint32_t crc = crc32_update(kCrc32Init, all.first(4));
  crc = crc32_update(crc, all.subspan(4));
  EXPECT_EQ(crc32_final(crc), 0xCBF43926U);
}

TEST(Crc32, DetectsEverySingleBitFlip) {
  std::array<std::uint8_t, 16> msg{};
  for (std::size_t i = 0; i < msg.size(); ++i)
    msg[i] = static_cast<std::uint8_t>(i * 37U);
  const std::uint32_t good = crc32_ieee(msg);
  for (unsigned bit = 0; bit < msg.size() * 8; ++bit) {
    auto m = msg;
    m[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_NE(crc32_ieee(m), good) << "bit " << bit;
  }
}

static_assert(crc32_ieee(std::array<std::uint8_t, 9>{'1', '2', '3', '4', '5', '6', '7', '8',
                                                     '9'}) == 0xCBF43926U);

}  // namespace
}  // namespace parallax::core
