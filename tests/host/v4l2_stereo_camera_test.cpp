// The V4L2 side-by-side stereo camera: the split + YUYV→grey function on synthetic frames,
// the timestamp mapping, and the errors of opening things that are not a usable camera.
// No V4L2 device exists on the build machines, so streaming itself is not exercised here.
#include "hal/linux/v4l2_stereo_camera.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace hal::linux_backend {
namespace {

// A pixel value that tells eye, column and row apart.
std::uint8_t luma(int eye, int x, int y) {
  return static_cast<std::uint8_t>((eye * 101 + x * 7 + y * 13) & 0xFF);
}

// A side-by-side YUYV frame with `pad` bytes after each row; chroma bytes are 0x80 + 1
// so a split that took them instead of luma would be caught.
std::vector<std::uint8_t> yuyv_frame(ImageGeometry eye, std::size_t pad) {
  const std::size_t stride = 4U * eye.width_px + pad;
  std::vector<std::uint8_t> f(stride * eye.height_px, 0xEE);
  for (int y = 0; y < eye.height_px; ++y) {
    for (int x = 0; x < 2 * eye.width_px; ++x) {
      const int e = x < eye.width_px ? 0 : 1;
      const std::size_t at =
          static_cast<std::size_t>(y) * stride + 2U * static_cast<std::size_t>(x);
      f[at] = luma(e, x - e * eye.width_px, y);
      f[at + 1] = 0x81;
    }
  }
  return f;
}

TEST(SideBySideSplit, YuyvTakesTheLumaOfEachHalf) {
  for (const ImageGeometry eye :
       {ImageGeometry{8, 3}, ImageGeometry{7, 4}, ImageGeometry{320, 240}}) {
    for (const std::size_t pad : {std::size_t{0}, std::size_t{12}}) {
      const auto frame = yuyv_frame(eye, pad);
      std::vector<std::uint8_t> l(eye.bytes(), 0), r(eye.bytes(), 0);
      ASSERT_TRUE(
          split_side_by_side(frame, 4U * eye.width_px + pad, SideBySideFormat::kYuyv, eye, {l, r}));
      std::size_t bad = 0;
      for (int y = 0; y < eye.height_px; ++y) {
        for (int x = 0; x < eye.width_px; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * eye.width_px + x;
          bad += l[i] != luma(0, x, y) ? 1 : 0;
          bad += r[i] != luma(1, x, y) ? 1 : 0;
        }
      }
      EXPECT_EQ(bad, 0U) << eye.width_px << "x" << eye.height_px << " pad " << pad;
    }
  }
}

TEST(SideBySideSplit, GreyCopiesEachHalf) {
  const ImageGeometry eye{5, 3};
  const std::size_t stride = 2U * eye.width_px + 3;  // padded rows
  std::vector<std::uint8_t> frame(stride * eye.height_px, 0xEE);
  for (int y = 0; y < eye.height_px; ++y)
    for (int x = 0; x < 2 * eye.width_px; ++x)
      frame[static_cast<std::size_t>(y) * stride + x] =
          luma(x < eye.width_px ? 0 : 1, x % eye.width_px, y);
  std::vector<std::uint8_t> l(eye.bytes()), r(eye.bytes());
  ASSERT_TRUE(split_side_by_side(frame, stride, SideBySideFormat::kGrey, eye, {l, r}));
  for (int y = 0; y < eye.height_px; ++y) {
    for (int x = 0; x < eye.width_px; ++x) {
      EXPECT_EQ(l[static_cast<std::size_t>(y) * eye.width_px + x], luma(0, x, y));
      EXPECT_EQ(r[static_cast<std::size_t>(y) * eye.width_px + x], luma(1, x, y));
    }
  }
}

TEST(SideBySideSplit, RefusesShortInputsAndBuffersWithoutWriting) {
  const ImageGeometry eye{8, 4};
  const auto frame = yuyv_frame(eye, 0);
  std::vector<std::uint8_t> l(eye.bytes(), 7), r(eye.bytes(), 7), small(eye.bytes() - 1, 7);
  const std::size_t stride = 4U * eye.width_px;
  EXPECT_FALSE(split_side_by_side(std::span(frame).first(frame.size() - 1), stride,
                                  SideBySideFormat::kYuyv, eye, {l, r}));
  EXPECT_FALSE(split_side_by_side(frame, stride - 1, SideBySideFormat::kYuyv, eye, {l, r}));
  EXPECT_FALSE(split_side_by_side(frame, stride, SideBySideFormat::kYuyv, eye, {small, r}));
  EXPECT_FALSE(split_side_by_side(frame, stride, SideBySideFormat::kYuyv, eye, {l, small}));
  EXPECT_FALSE(split_side_by_side(frame, stride, SideBySideFormat::kYuyv, {0, 4}, {l, r}));
  for (const std::uint8_t v : l)
    EXPECT_EQ(v, 7);
  for (const std::uint8_t v : r)
    EXPECT_EQ(v, 7);
}

TEST(V4l2Timestamp, MonotonicStampsMoveToTheExposureMidpoint) {
  TimestampInput in;
  in.driver_ns = 1'000'000'000;
  in.monotonic = true;
  in.exposure_ns = 10'000'000;
  in.dequeue_ns = 1'050'000'000;
  bool fallback = true;
  in.source = TimestampSource::kStartOfExposure;
  EXPECT_EQ(map_v4l2_timestamp(in, &fallback), 1'005'000'000);
  EXPECT_FALSE(fallback);
  in.source = TimestampSource::kEndOfFrame;
  EXPECT_EQ(map_v4l2_timestamp(in), 995'000'000);
  in.exposure_ns = 0;  // unknown exposure: the stamp as is
  EXPECT_EQ(map_v4l2_timestamp(in), 1'000'000'000);
}

TEST(V4l2Timestamp, NeverLaterThanDequeueAndFallsBackWithoutAMonotonicClock) {
  TimestampInput in;
  in.driver_ns = 2'000'000'000;
  in.monotonic = true;
  in.source = TimestampSource::kStartOfExposure;
  in.exposure_ns = 40'000'000;
  in.dequeue_ns = 2'010'000'000;
  EXPECT_EQ(map_v4l2_timestamp(in), 2'010'000'000);
  in.monotonic = false;  // V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN / _COPY
  in.driver_ns = 123;
  bool fallback = false;
  EXPECT_EQ(map_v4l2_timestamp(in, &fallback), 2'010'000'000);
  EXPECT_TRUE(fallback);
}

TEST(V4l2StereoCamera, MissingDeviceGivesAClearError) {
  V4l2StereoCamera cam("/dev/video-nonexistent", {320, 240});
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("no such device '/dev/video-nonexistent'"), std::string::npos)
      << cam.error();
  StereoFrameStorage<320, 240> store{};
  StereoFrameInfo info;
  EXPECT_EQ(cam.capture(store.buffers(), info, 0), CameraStatus::kDisconnected);
}

TEST(V4l2StereoCamera, ANonV4l2DeviceIsNamedAsSuch) {
  V4l2StereoCamera cam("/dev/null", {320, 240});  // a character device without V4L2 ioctls
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("'/dev/null' is not a V4L2 device"), std::string::npos) << cam.error();
}

TEST(V4l2StereoCamera, ARegularFileIsNotADevice) {
  V4l2StereoCamera cam("/proc/self/status", {320, 240});
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("is not a device node"), std::string::npos) << cam.error();
}

TEST(V4l2StereoCamera, EmptyGeometryIsRefused) {
  V4l2StereoCamera cam("/dev/null", {0, 240});
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("geometry"), std::string::npos) << cam.error();
}

}  // namespace
}  // namespace hal::linux_backend
