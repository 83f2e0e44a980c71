#include "firmware/telemetry/dds/ros_time.hpp"

#include <gtest/gtest.h>

namespace parallax::telemetry::dds {
namespace {

TEST(RosTime, SplitsIntoSecondsAndNonNegativeNanoseconds) {
  EXPECT_EQ(to_ros_time(1'500'000'000).sec, 1);
  EXPECT_EQ(to_ros_time(1'500'000'000).nanosec, 500'000'000U);
  // -1.5 s is {-2, 0.5 s}, as builtin_interfaces/Time documents.
  EXPECT_EQ(to_ros_time(-1'500'000'000).sec, -2);
  EXPECT_EQ(to_ros_time(-1'500'000'000).nanosec, 500'000'000U);
  EXPECT_EQ(to_ros_time(0).sec, 0);
  EXPECT_EQ(to_ros_time(0).nanosec, 0U);
}

TEST(RosTime, RoundTripsAndRejectsAnOutOfRangeNanosec) {
  for (const std::int64_t t : {0LL, 1LL, -1LL, 1'700'000'000'123'456'789LL, -999'999'999LL}) {
    const RosTime r = to_ros_time(t);
    EXPECT_EQ(from_ros_time(r.sec, r.nanosec), t);
  }
  EXPECT_FALSE(from_ros_time(0, 1'000'000'000U).has_value());
  EXPECT_FALSE(from_ros_time(0, 0xFFFFFFFFU).has_value());
}

TEST(RosTime, SaturatesOutsideTheInt32SecondsRange) {
  EXPECT_EQ(to_ros_time(INT64_MAX).sec, INT32_MAX);
  EXPECT_EQ(to_ros_time(INT64_MIN).sec, INT32_MIN);
}

}  // namespace
}  // namespace parallax::telemetry::dds
