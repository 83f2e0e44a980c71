// The bit-packing kernel against hand-worked DBC examples in both byte orders.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/can/signal.hpp"

namespace parallax::can {
namespace {

constexpr SignalSpec spec(std::uint8_t start, std::uint8_t len, ByteOrder o, bool sgn,
                          double factor = 1, double offset = 0, double mn = -1e18,
                          double mx = 1e18) {
  return SignalSpec{"s", start, len, o, sgn, factor, offset, mn, mx, ""};
}

TEST(Signal, IntelAcrossBytes) {
  Payload d{};
  const auto s = spec(4, 12, ByteOrder::kLittleEndian, false);
  insert_raw(d, s, 0xABC);
  EXPECT_EQ(d[0], 0xC0);
  EXPECT_EQ(d[1], 0xAB);
  EXPECT_EQ(extract_raw(d, s), 0xABCU);
  EXPECT_EQ(bytes_needed(s), 2);
}

TEST(Signal, MotorolaWholeBytes) {
  Payload d{};
  const auto s = spec(7, 16, ByteOrder::kBigEndian, false);
  insert_raw(d, s, 0x1234);
  EXPECT_EQ(d[0], 0x12);
  EXPECT_EQ(d[1], 0x34);
  EXPECT_EQ(extract_raw(d, s), 0x1234U);
}

TEST(Signal, MotorolaSawtooth) {
  Payload d{};
  const auto s = spec(3, 12, ByteOrder::kBigEndian, false);  // bits 3..0 of byte 0, byte 1
  insert_raw(d, s, 0xABC);
  EXPECT_EQ(d[0], 0x0A);
  EXPECT_EQ(d[1], 0xBC);
  EXPECT_EQ(extract_raw(d, s), 0xABCU);
  EXPECT_EQ(bytes_needed(s), 2);
}

TEST(Signal, InsertLeavesOtherBitsAlone) {
  Payload d;
  d.fill(0xFF);
  const auto s = spec(8, 4, ByteOrder::kLittleEndian, false);
  insert_raw(d, s, 0x0);
  EXPECT_EQ(d[1], 0xF0);
  EXPECT_EQ(d[0], 0xFF);
  EXPECT_EQ(d[2], 0xFF);
}

TEST(Signal, SignedValuesSignExtend) {
  Payload d{};
  const auto s = spec(16, 16, ByteOrder::kLittleEndian, true, 0.001, 0, -30, 30);
  ASSERT_TRUE(encode_physical(d, s, -1.234));
  EXPECT_EQ(d[2], 0x2E);  // -1234 = 0xFB2E
  EXPECT_EQ(d[3], 0xFB);
  double v = 0;
  ASSERT_TRUE(decode_physical(d, s, v));
  EXPECT_NEAR(v, -1.234, 1e-12);
}

TEST(Signal, EncodeSaturatesAtDbcLimitsAndSaysSo) {
  Payload d{};
  const auto s = spec(16, 16, ByteOrder::kLittleEndian, true, 0.001, 0, -30, 30);
  EXPECT_FALSE(encode_physical(d, s, 45.0));
  double v = 0;
  ASSERT_TRUE(decode_physical(d, s, v));
  EXPECT_DOUBLE_EQ(v, 30.0);
  EXPECT_FALSE(encode_physical(d, s, std::numeric_limits<double>::quiet_NaN()));
  ASSERT_TRUE(decode_physical(d, s, v));
  EXPECT_DOUBLE_EQ(v, 0.0);  // NaN goes out as zero, never as garbage
  EXPECT_FALSE(encode_physical(d, s, -std::numeric_limits<double>::infinity()));
}

TEST(Signal, DecodeFlagsValuesOutsideLimits) {
  Payload d{};
  const auto s = spec(16, 16, ByteOrder::kLittleEndian, true, 0.001, 0, -30, 30);
  insert_raw(d, s, static_cast<std::uint64_t>(31000));  // 31 rad/s on the wire
  double v = 0;
  EXPECT_FALSE(decode_physical(d, s, v));
}

TEST(Signal, OffsetAndFullWidth) {
  Payload d{};
  const auto s = spec(0, 64, ByteOrder::kLittleEndian, false);
  insert_raw(d, s, 0x0123456789ABCDEFULL);
  EXPECT_EQ(extract_raw(d, s), 0x0123456789ABCDEFULL);
  EXPECT_EQ(d[0], 0xEF);
  const auto t = spec(0, 8, ByteOrder::kLittleEndian, false, 0.5, -40, -40, 87.5);
  Payload e{};
  ASSERT_TRUE(encode_physical(e, t, 20.0));
  EXPECT_EQ(e[0], 120);  // (20 + 40) / 0.5
}

}  // namespace
}  // namespace parallax::can
