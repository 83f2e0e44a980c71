// The dump helper writes every PNG, and they read back with the frame's size. The demo
// room's PNGs stay in the build tree (PARALLAX_RENDER_DUMP_DIR) for people to look at.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "sim_hal/render/frame_dump.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

TEST(FrameDump, WritesReadablePngs) {
  const World w = test::demo_room();
  StereoRenderer r;
  RenderTarget t;
  r.render(w, w.start, 0.0, 0, t);
  const std::filesystem::path dir = PARALLAX_RENDER_DUMP_DIR;
  // The PNGs of an earlier run must not stand in for this one's.
  const auto png = [&dir](const std::string& stem, const char* what) {
    return dir / (stem + "_" + what + ".png");
  };
  constexpr std::array<const char*, 5> kKinds{"left", "right", "depth", "instance", "boxes"};
  for (const char* stem : {"demo", "busy", "demo_pitched"}) {
    for (const char* what : kKinds) {
      std::filesystem::remove(png(stem, what));
      ASSERT_FALSE(std::filesystem::exists(png(stem, what))) << png(stem, what);
    }
  }
  ASSERT_TRUE(dump_frame(t, dir, "demo"));
  for (const char* what : {"left", "right", "depth", "instance"}) {
    const cv::Mat m = cv::imread(png("demo", what).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << what;
    EXPECT_EQ(m.cols, t.width_px) << what;
    EXPECT_EQ(m.rows, t.height_px) << what;
  }
  const cv::Mat boxes = cv::imread(png("demo", "boxes").string());
  EXPECT_EQ(boxes.cols, 2 * t.width_px);
  // Also the busy benchmark room from its start, and a pitched view of the demo room.
  const World busy = test::busy_room();
  r.render(busy, busy.start, 0.0, 0, t);
  ASSERT_TRUE(dump_frame(t, dir, "busy"));
  StereoRig pitched = r.rig();
  pitched.mount_pitch_rad = 0.25;
  StereoRenderer rp(pitched);
  rp.render(w, w.start, 0.0, 0, t);
  ASSERT_TRUE(dump_frame(t, dir, "demo_pitched"));
  for (const char* stem : {"busy", "demo_pitched"}) {
    for (const char* what : kKinds)
      EXPECT_TRUE(std::filesystem::exists(png(stem, what))) << png(stem, what);
  }
}

}  // namespace
}  // namespace parallax::sim
