#include "firmware/control/view_memory.hpp"

#include <gtest/gtest.h>

#include "firmware/core/heap_monitor.hpp"

namespace parallax::control {
namespace {

SectorDistances frame(double depth_m) {
  SectorDistances d;
  d.nearest_m.fill(depth_m);
  return d;
}

TEST(ViewMemory, SeesFreeOnlyInFrontNearerThanTheReading) {
  ViewMemory v;                         // eye 0.10 m ahead of the axle, ±35°
  EXPECT_FALSE(v.seen_free(1.0, 0.0));  // nothing looked yet
  v.update(frame(2.0), {0, 0, 0}, 0.0);
  EXPECT_TRUE(v.seen_free(1.0, 0.0));    // 0.9 m ahead of the eye, reading 2 m
  EXPECT_TRUE(v.seen_free(1.0, 0.5));    // 29° left of the eye: inside the FOV
  EXPECT_FALSE(v.seen_free(2.5, 0.0));   // beyond the obstacle
  EXPECT_FALSE(v.seen_free(0.5, 0.5));   // 51° left: outside the FOV
  EXPECT_FALSE(v.seen_free(-0.5, 0.0));  // behind
}

TEST(ViewMemory, EachSectorLimitsItsOwnColumns) {
  ViewMemory v;
  SectorDistances d = frame(5.0);
  d.nearest_m[0] = 0.5;  // something near on the left, the rest free
  v.update(d, {0, 0, 0}, 0.0);
  EXPECT_FALSE(v.seen_free(1.1, 0.6));  // left sector, 1 m deep: behind its 0.5 m reading
  EXPECT_TRUE(v.seen_free(1.1, 0.0));   // centre sector
}

TEST(ViewMemory, ViewsExpireAfterTheHorizonAndFollowThePose) {
  SectorMemoryConfig c;
  c.horizon_s = 1.0;
  ViewMemory v(c);
  v.update(frame(3.0), {0, 0, 1.5707963267948966}, 0.0);  // looking along +y
  EXPECT_TRUE(v.seen_free(0.0, 1.0));
  EXPECT_FALSE(v.seen_free(1.0, 0.0));
  v.update(frame(3.0), {5, 5, 0}, 0.5);
  EXPECT_TRUE(v.seen_free(0.0, 1.0));  // 0.5 s old: kept
  v.update(frame(3.0), {5, 5, 0}, 1.2);
  EXPECT_FALSE(v.seen_free(0.0, 1.0));  // 1.2 s old: gone
  EXPECT_TRUE(v.seen_free(6.0, 5.0));
}

TEST(ViewMemory, NanReadingsSeeNothingAndCapacityBoundsIt) {
  ViewMemory v;
  SectorDistances d = frame(2.0);
  d.nearest_m[2] = std::numeric_limits<double>::quiet_NaN();
  v.update(d, {0, 0, 0}, 0.0);
  EXPECT_FALSE(v.seen_free(1.0, 0.0));  // the centre sector read NaN
  for (std::size_t i = 0; i < 3 * kMaxViews; ++i)
    v.update(frame(2.0), {0, 0, 0}, 0.001 * static_cast<double>(i));
  EXPECT_EQ(v.size(), kMaxViews);
}

TEST(ViewMemory, DoesNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  static ViewMemory v;
  core::HeapRegion region;
  for (int i = 0; i < 200; ++i)
    v.update(frame(2.0), {0.01 * i, 0, 0}, 0.1 * i);
  EXPECT_TRUE(v.seen_free(3.0, 0.0));
  EXPECT_EQ(region.allocations(), 0U);
}

}  // namespace
}  // namespace parallax::control
