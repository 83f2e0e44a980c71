// Arena planner: buffers alive at the same time never overlap, dead buffers' memory is
// reused (first fit), offsets are aligned, and a real model's plan is collision-free.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "firmware/perception/arena_plan.hpp"
#include "firmware/perception/model.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"
#include "tests/unit/perception/test_rng.hpp"

namespace parallax::perception {
namespace {

std::size_t aligned(std::size_t b) {
  return (b + kTensorAlignment - 1) / kTensorAlignment * kTensorAlignment;
}

void expect_no_collisions(const std::vector<BufferRequest>& r,
                          const std::vector<std::size_t>& off) {
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(off[i] % kTensorAlignment, 0U);
    for (std::size_t j = i + 1; j < r.size(); ++j) {
      const bool live_together = r[i].first_use <= r[j].last_use && r[j].first_use <= r[i].last_use;
      const bool apart = off[i] + r[i].bytes <= off[j] || off[j] + r[j].bytes <= off[i];
      EXPECT_TRUE(!live_together || apart) << i << " and " << j;
    }
  }
}

TEST(ArenaPlan, BuffersWithDisjointLifetimesShareOffsetZero) {
  const std::vector<BufferRequest> r{{100, 0, 0}, {200, 1, 1}, {50, 2, 2}};
  std::vector<std::size_t> off(3);
  EXPECT_EQ(plan_first_fit(r, off), aligned(200));
  EXPECT_EQ(off, (std::vector<std::size_t>{0, 0, 0}));
}

TEST(ArenaPlan, FirstFitReusesTheGapOfADeadBuffer) {
  // A lives throughout; B dies before C and D are born, so C takes B's place above A.
  const std::vector<BufferRequest> r{{1000, 0, 10}, {600, 0, 2}, {400, 5, 7}, {300, 5, 7}};
  std::vector<std::size_t> off(4);
  const std::size_t high = plan_first_fit(r, off);
  EXPECT_EQ(off[0], 0U);
  EXPECT_EQ(off[1], aligned(1000));
  EXPECT_EQ(off[2], aligned(1000));
  EXPECT_EQ(off[3], aligned(1000) + aligned(400));
  EXPECT_EQ(high, aligned(1000) + aligned(400) + aligned(300));
}

TEST(ArenaPlan, RandomLifetimesNeverCollide) {
  testing::Rng rng(3);
  for (int round = 0; round < 20; ++round) {
    std::vector<BufferRequest> r(
        static_cast<std::size_t>(rng.uniform(1, static_cast<int>(kMaxTensors))));
    std::size_t total = 0;
    for (auto& b : r) {
      b.bytes = static_cast<std::size_t>(rng.uniform(1, 5000));
      b.first_use = rng.uniform(0, 60);
      b.last_use = b.first_use + rng.uniform(0, 10);
      total += aligned(b.bytes);
    }
    std::vector<std::size_t> off(r.size());
    const std::size_t high = plan_first_fit(r, off);
    expect_no_collisions(r, off);
    std::size_t peak_live = 0;  // a lower bound for any plan
    for (int t = 0; t <= 70; ++t) {
      std::size_t live = 0;
      for (const auto& b : r)
        live += (b.first_use <= t && t <= b.last_use) ? aligned(b.bytes) : 0;
      peak_live = std::max(peak_live, live);
    }
    EXPECT_GE(high, peak_live);
    EXPECT_LE(high, total);
  }
}

TEST(ArenaPlan, SyntheticDetectorPlanIsCollisionFreeAndReusesMemory) {
  const auto file = testing::build_synthetic_detector({});
  Model m;
  ASSERT_TRUE(m.load(file).ok());
  // Lifetimes recomputed here, independently of the loader.
  std::vector<BufferRequest> r(m.tensor_count());
  std::vector<std::size_t> off(m.tensor_count());
  std::size_t total = 0;
  for (std::size_t t = 0; t < m.tensor_count(); ++t) {
    r[t] = {m.tensor(t).shape.elements(), 0, 0};
    off[t] = m.arena_plan().tensor_offset[t];
    total += m.tensor(t).shape.elements();
  }
  for (std::size_t i = 0; i < m.layer_count(); ++i) {
    const LayerInfo& l = m.layer(i);
    for (int k = 0; k < l.output_count; ++k)
      r[l.outputs[static_cast<std::size_t>(k)]].first_use = static_cast<int>(i);
    for (int k = 0; k < l.output_count; ++k)
      r[l.outputs[static_cast<std::size_t>(k)]].last_use = static_cast<int>(i);
    for (int k = 0; k < l.input_count; ++k) {
      auto& b = r[l.inputs[static_cast<std::size_t>(k)]];
      b.last_use = std::max(b.last_use, static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < m.level_count(); ++i) {
    r[m.level(i).box_tensor].last_use = static_cast<int>(m.layer_count());
    r[m.level(i).class_tensor].last_use = static_cast<int>(m.layer_count());
  }
  expect_no_collisions(r, off);
  const ArenaPlan& p = m.arena_plan();
  EXPECT_LT(p.tensor_bytes, total / 2) << "reuse should at least halve the memory";
  EXPECT_GE(p.scratch_offset, p.tensor_bytes);
  EXPECT_EQ(m.arena_bytes_required(), p.scratch_offset + p.scratch_bytes + kArenaBaseAlignment);
}

}  // namespace
}  // namespace parallax::perception
