// Engine::set_packed_weights: the optimised convolutions' weights repacked once at init
// instead of on every invoke. The head bytes equal the per-call packing's on synthetic
// models (8- and 16-lane layers, odd channel counts) and on the committed detector's golden
// pair, alone and with the rows split over helper threads; the kernels really read the
// packed bytes (spoiling one changes the heads); a packed invoke allocates nothing; a short
// storage is refused and leaves the engine packing per call. On a CPU whose kernels pack
// nothing (no AVX-512 VNNI, or aarch64) packed_weights_bytes is 0 and the tests say so.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/app/detect_workers.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "firmware/exec/worker_pool.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "tests/unit/perception/engine_test_util.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"

namespace parallax::perception {
namespace {

using testing::head_crc;
using testing::head_mismatches;
using testing::read_file;
using testing::SyntheticDetectorConfig;

// Channel counts with and without a multiple of sixteen (the two vector widths).
const SyntheticDetectorConfig kMixedWidths{.input_width = 64,
                                           .input_height = 96,
                                           .widths = {8, 16, 24, 32, 48},
                                           .backbone_depth = {1, 2, 2, 1},
                                           .seed = 9};
const SyntheticDetectorConfig kOddWidths{.input_width = 64,
                                         .input_height = 96,
                                         .widths = {6, 10, 18, 22, 30},
                                         .backbone_depth = {1, 1, 2, 1},
                                         .seed = 13};

// One engine on `m` with its arena, optionally packed (into misaligned storage) and split
// over `parts` parts.
struct Rig {
  exec::WorkerPool pool;
  app::DetectWorkers workers{pool};
  std::vector<std::uint8_t> arena;
  std::vector<std::uint8_t> packed;
  std::vector<std::uint8_t> scratch;
  Engine engine;
  Rig(const Model& m, bool pack, unsigned parts = 1) : arena(m.arena_bytes_required()) {
    EXPECT_TRUE(engine.init(m, arena).ok());
    if (pack) {
      packed.assign(Engine::packed_weights_bytes(m) + 5, 0x5A);
      const Status s = engine.set_packed_weights(std::span(packed).subspan(5));
      EXPECT_TRUE(s.ok()) << s.what();
    }
    if (parts > 1) {
      scratch.assign(Engine::worker_scratch_bytes(m, parts), 0);
      EXPECT_TRUE(pool.start(parts - 1));
      EXPECT_TRUE(engine.set_parallel(&workers, scratch, 0).ok());
    }
  }
};

std::uint32_t invoke_crc(Rig& r, std::span<const std::uint8_t> image, int w, int h) {
  EXPECT_TRUE(r.engine.set_input(image, w, h, static_cast<std::size_t>(w)).ok());
  EXPECT_TRUE(r.engine.invoke(KernelPath::kOptimised));
  return head_crc(r.engine);
}

// kMixedWidths loaded, with its test image.
struct Mixed {
  std::vector<std::uint8_t> file = testing::build_synthetic_detector(kMixedWidths);
  std::vector<std::uint8_t> image =
      testing::synthetic_image(kMixedWidths.input_width, kMixedWidths.input_height, 17);
  Model model;
  bool loaded = model.load(file).ok();
  std::uint32_t crc(Rig& r) const {
    return invoke_crc(r, image, kMixedWidths.input_width, kMixedWidths.input_height);
  }
};

#define PARALLAX_SKIP_WITHOUT_PACKING(model)                                               \
  if (Engine::packed_weights_bytes(model) == 0)                                            \
  GTEST_SKIP() << "this CPU's optimised convolutions pack nothing (no AVX-512 VNNI): the " \
                  "packed and per-call paths are the same code"

TEST(EnginePacked, SyntheticModelsGiveTheSameHeadBytesPackedAndSplit) {
  for (const SyntheticDetectorConfig& cfg : {kMixedWidths, kOddWidths}) {
    const std::vector<std::uint8_t> file = testing::build_synthetic_detector(cfg);
    const std::vector<std::uint8_t> image =
        testing::synthetic_image(cfg.input_width, cfg.input_height, 17);
    Model m;
    const Status loaded = m.load(file);
    ASSERT_TRUE(loaded.ok()) << loaded.what();
    PARALLAX_SKIP_WITHOUT_PACKING(m);
    Rig per_call(m, false);
    const std::uint32_t want = invoke_crc(per_call, image, cfg.input_width, cfg.input_height);
    Rig packed(m, true);
    Rig packed_split(m, true, 3);
    for (int frame = 0; frame < 2; ++frame) {
      EXPECT_EQ(invoke_crc(packed, image, cfg.input_width, cfg.input_height), want) << frame;
      EXPECT_EQ(invoke_crc(packed_split, image, cfg.input_width, cfg.input_height), want) << frame;
    }
    EXPECT_GT(packed_split.pool.jobs_run(), 0U);
  }
}

TEST(EnginePacked, CommittedDetectorGivesItsGoldenHeadBytes) {
  const auto file = read_file(PARALLAX_DETECTOR_MODEL);
  const auto input = read_file(std::string(PARALLAX_DETECTOR_GOLDEN) + "/input_320x256.gray");
  const auto heads = read_file(std::string(PARALLAX_DETECTOR_GOLDEN) + "/heads.i8");
  ASSERT_FALSE(file.empty() || input.empty() || heads.empty()) << "committed model / golden pair";
  Model m;
  const Status loaded = m.load(file);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  PARALLAX_SKIP_WITHOUT_PACKING(m);
  const Shape& in = m.tensor(m.input_tensor()).shape;
  Rig r(m, true);
  invoke_crc(r, input, in.width, in.height);
  EXPECT_EQ(head_mismatches(r.engine, heads), 0U);
  RecordProperty("packed_bytes", static_cast<int>(Engine::packed_weights_bytes(m)));
}

// Without this the two paths could agree because the kernels ignored the packed bytes.
TEST(EnginePacked, TheKernelsReadThePackedBytes) {
  const Mixed mixed;
  const Model& m = mixed.model;
  ASSERT_TRUE(mixed.loaded);
  PARALLAX_SKIP_WITHOUT_PACKING(m);
  Rig r(m, true);
  const std::uint32_t good = mixed.crc(r);
  for (std::size_t i = 5; i < r.packed.size(); i += 7)
    r.packed[i] = static_cast<std::uint8_t>(r.packed[i] ^ 0x11U);
  EXPECT_NE(mixed.crc(r), good);
}

TEST(EnginePacked, APackedInvokeAllocatesNothing) {
  ASSERT_TRUE(core::heap_monitor_active());
  const Mixed mixed;
  const Model& m = mixed.model;
  ASSERT_TRUE(mixed.loaded);
  Rig r(m, true);
  mixed.crc(r);
  core::HeapRegion region;
  mixed.crc(r);
  EXPECT_EQ(region.allocations(), 0U);
}

TEST(EnginePacked, AShortStorageIsRefusedAndTheEnginePacksPerCall) {
  const Mixed mixed;
  const Model& m = mixed.model;
  ASSERT_TRUE(mixed.loaded);
  Engine before_init;
  EXPECT_EQ(before_init.set_packed_weights({}).code, StatusCode::kNotReady);
  PARALLAX_SKIP_WITHOUT_PACKING(m);
  Rig per_call(m, false);
  const std::uint32_t want = mixed.crc(per_call);
  Rig r(m, false);
  std::vector<std::uint8_t> storage(Engine::packed_weights_bytes(m) - 1, 0xFF);
  EXPECT_EQ(r.engine.set_packed_weights(storage).code, StatusCode::kArenaTooSmall);
  EXPECT_EQ(mixed.crc(r), want);
}

}  // namespace
}  // namespace parallax::perception
