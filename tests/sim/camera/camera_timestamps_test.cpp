// The shared-memory camera reports frame times on the firmware's clock: simulated time for
// a lockstep firmware, the publish instant on CLOCK_MONOTONIC for a POSIX-clock firmware.
#include <unistd.h>

#include <gtest/gtest.h>

#include <ctime>
#include <vector>

#include "hal/sim_link/shm_stereo_camera.hpp"
#include "sim_hal/camera/camera_writer.hpp"

namespace parallax::sim {
namespace {

using hal::sim_link::ShmStereoCamera;
using hal::sim_link::ShmTimestamps;

hal::TimeNs monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}

TEST(CameraTimestamps, SimulatedOrMonotonicAsTheFirmwareClockNeeds) {
  const std::string ch = "ts-" + std::to_string(getpid());
  CameraWriter w(ch, 8, 4);
  ASSERT_TRUE(w.valid()) << w.error();
  ShmStereoCamera sim_time(ch, ShmTimestamps::kSimulated);
  ShmStereoCamera mono(ch, ShmTimestamps::kMonotonic);
  ASSERT_TRUE(sim_time.valid() && mono.valid());
  const std::vector<std::uint8_t> img(32, 9);
  const hal::TimeNs before = monotonic_ns();
  ASSERT_TRUE(w.publish(img, img, 1234));
  const hal::TimeNs after = monotonic_ns();
  hal::StereoFrameStorage<8, 4> buf;
  hal::StereoFrameInfo info;
  ASSERT_EQ(sim_time.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  EXPECT_EQ(info.capture_time_ns, 1234);
  ASSERT_EQ(mono.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  EXPECT_GE(info.capture_time_ns, before);
  EXPECT_LE(info.capture_time_ns, after);
}

}  // namespace
}  // namespace parallax::sim
