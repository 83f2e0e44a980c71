// CRC-8/SAE-J1850 against published check values: the CRC catalogue's check for
// "123456789" and the AUTOSAR SWS CRC Library's Crc_CalculateCRC8 test table.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/can/crc8.hpp"

namespace parallax::can {
namespace {

TEST(Crc8J1850, CatalogueCheckValue) {
  const std::array<std::uint8_t, 9> msg{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8_j1850(msg), 0x4B);
}

struct Vector {
  std::vector<std::uint8_t> data;
  std::uint8_t crc;
};

TEST(Crc8J1850, AutosarCrcLibraryTable) {
  const std::vector<Vector> table{
      {{0x00, 0x00, 0x00, 0x00}, 0x59},
      {{0xF2, 0x01, 0x83}, 0x37},
      {{0x0F, 0xAA, 0x00, 0x55}, 0x79},
      {{0x00, 0xFF, 0x55, 0x11}, 0xB8},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB},
      {{0x92, 0x6B, 0x55}, 0x8C},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74},
  };
  for (const auto& v : table)
    EXPECT_EQ(crc8_j1850(v.data), v.crc);
}

TEST(Crc8J1850, PiecewiseEqualsWhole) {
  const std::array<std::uint8_t, 6> a{1, 2, 3, 4, 5, 6};
  std::uint8_t crc = crc8_update(kCrc8Init, std::span(a).first(2));
  crc = crc8_update(crc, std::span(a).subspan(2));
  EXPECT_EQ(crc8_final(crc), crc8_j1850(a));
}

TEST(Crc8J1850, DetectsEverySingleBitFlip) {
  std::array<std::uint8_t, 8> msg{0x10, 0x20, 0x30, 0x40, 0x50, 0x60, 0x70, 0x80};
  const std::uint8_t good = crc8_j1850(msg);
  for (unsigned bit = 0; bit < 64; ++bit) {
    auto m = msg;
    m[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_NE(crc8_j1850(m), good) << "bit " << bit;
  }
}

static_assert(crc8_j1850(std::array<std::uint8_t, 0>{}) == 0x00, "empty message");

}  // namespace
}  // namespace parallax::can
