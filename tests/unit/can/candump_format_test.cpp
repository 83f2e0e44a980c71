#include <gtest/gtest.h>

#include <string>

#include "firmware/can/candump_format.hpp"

namespace parallax::can {
namespace {

std::string line_of(hal::TimeNs t, const hal::CanFrame& f, const char* iface = "vcan0") {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump_line(buf, sizeof(buf), t, iface, f);
  return std::string(buf, n);
}

TEST(Candump, StandardFrameMatchesCandumpL) {
  const std::uint8_t d[] = {0x01, 0x02, 0xAB, 0xCD};
  const hal::CanFrame f = hal::make_frame(0x100, d, 4);
  EXPECT_EQ(line_of(1436509052249713000LL, f), "(1436509052.249713) vcan0 100#0102ABCD\n");
}

TEST(Candump, ExtendedRemoteErrorAndEmpty) {
  hal::CanFrame e;
  e.can_id = 0x1234567 | hal::kCanEffFlag;
  e.len = 1;
  e.data[0] = 0xFF;
  EXPECT_EQ(line_of(1000000, e), "(0.001000) vcan0 01234567#FF\n");
  hal::CanFrame r;
  r.can_id = 0x7FF | hal::kCanRtrFlag;
  EXPECT_EQ(line_of(0, r), "(0.000000) vcan0 7FF#R\n");
  hal::CanFrame z;
  z.can_id = 0x080;
  EXPECT_EQ(line_of(0, z), "(0.000000) vcan0 080#\n");
  hal::CanFrame err;
  err.can_id = hal::kCanErrFlag | 0x40;
  err.len = 8;
  EXPECT_EQ(line_of(0, err), "(0.000000) vcan0 20000040#0000000000000000\n");
}

TEST(Candump, ParseRoundTrip) {
  const std::uint8_t d[] = {1, 2, 3, 4, 5, 6, 7, 8};
  const hal::CanFrame f = hal::make_frame(0x181, d, 8);
  CandumpRecord rec;
  ASSERT_TRUE(parse_candump_line(line_of(123456789000LL, f, "udpbus"), rec));
  EXPECT_EQ(rec.time_ns, 123456789000LL);
  EXPECT_STREQ(rec.iface, "udpbus");
  EXPECT_EQ(rec.frame.can_id, 0x181U);
  EXPECT_EQ(rec.frame.len, 8);
  EXPECT_EQ(rec.frame.data, f.data);
  ASSERT_TRUE(parse_candump_line("(1.000002) can0 1ABCDEF0#00", rec));
  EXPECT_TRUE(rec.frame.is_extended());
  EXPECT_EQ(rec.frame.id(), 0x1ABCDEF0U);
}

TEST(Candump, ParseRefusesMalformedLines) {
  CandumpRecord rec;
  for (const char* bad :
       {"", "1.0 can0 100#00", "(1.00) can0 100#00", "(1.000000)can0 100#00",
        "(1.000000) can0 1000#00", "(1.000000) can0 100#0", "(1.000000) can0 800#",
        "(1.000000) can0 100#001122334455667788", "(1.000000) can0 10G#00",
        "(1.000000) can0 100#R1", "(1.000000) averyveryverylongifname 100#00"}) {
    EXPECT_FALSE(parse_candump_line(bad, rec)) << bad;
  }
}

// Found by the CAN fuzzer (tests/fuzz): seconds whose nanoseconds overflow int64 (undefined
// behaviour before), and an interface name with a control byte, which read back as "" and
// could not be written again.
TEST(Candump, ParseRefusesOverflowingTimesAndControlBytesInTheInterface) {
  CandumpRecord rec;
  for (const std::string_view bad : {std::string_view("(9999999999999999999.000000) can0 100#00"),
                                     std::string_view("(9223372037.000000) can0 100#00"),
                                     std::string_view("(99999999999.000000) can0 100#00"),
                                     std::string_view("(1.0000000000000000000000) can0 100#00"),
                                     std::string_view("(1.000000) \0can0 100#00", 23),
                                     std::string_view("(1.000000) ca\tn0 100#00")}) {
    EXPECT_FALSE(parse_candump_line(bad, rec)) << bad;
  }
  ASSERT_TRUE(parse_candump_line("(9223372035.999999) can0 100#00", rec));
  EXPECT_EQ(rec.time_ns, 9223372035LL * 1'000'000'000 + 999'999'000);
}

TEST(Candump, RefusesTooSmallBuffer) {
  char buf[10];
  EXPECT_EQ(format_candump_line(buf, sizeof(buf), 0, "vcan0", hal::CanFrame{}), 0U);
}

}  // namespace
}  // namespace parallax::can
