// The perception/decision task against a fake camera, with a small random-weight detector
// in the real model format (tests/unit/perception/synthetic_detector.hpp) and a
// random-weight policy: frame handling (late, frozen, not newer), the decision it hands to
// control, and no heap allocation once running.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <random>
#include <vector>

#include "firmware/app/detect_workers.hpp"
#include "firmware/app/perception_task.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "tests/unit/app/fakes.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"

namespace parallax::app {
namespace {

using testing::FakeCamera;
using testing::FakeClock;
constexpr hal::TimeNs kMs = hal::kNsPerMs;

control::Policy random_policy() {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0F, 0.3F);
  control::PolicyWeights w;
  w.w1 = w.w1.unaryExpr([&](float) { return n(rng); });
  w.w2 = w.w2.unaryExpr([&](float) { return n(rng); });
  w.w3 = w.w3.unaryExpr([&](float) { return n(rng); });
  control::Policy p;
  p.set(w, control::make_policy_meta(control::StateConfig{}, control::ActionConfig{},
                                     control::kPolicyFlagSectorMemory));
  return p;
}

class PerceptionFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    perception::testing::SyntheticDetectorConfig dc;  // 64 x 64 input
    file_ = perception::testing::build_synthetic_detector(dc);
    ASSERT_TRUE(model_.load(file_).ok());
    config::StereoCamera cam;
    cam.width_px = FakeCamera::kW;
    cam.height_px = FakeCamera::kH;
    calibration_ = perception::StereoCalibration::identity(cam);
    policy_ = random_policy();
    PerceptionConfig pc;
    pc.goal_x_m = 5.0;
    pc.goal_y_m = 5.0;
    pc.start = {0.5, 0.5, 0.0};
    task_ =
        std::make_unique<PerceptionTask>(pc, clock_, clock_, camera_, decisions_, health_, pose_);
    const auto e = task_->init(model_, calibration_, policy_);
    ASSERT_TRUE(e.ok()) << e.message.data();
    set_images(1);
  }

  // A task on `pc` and `policy` deciding into `out`, initialised and run on frame 1; null
  // (and a failure) when init refuses.
  std::unique_ptr<PerceptionTask> run_first_frame(const PerceptionConfig& pc,
                                                  const control::Policy& policy,
                                                  exec::DoubleBuffer<Decision>& out) {
    auto task = std::make_unique<PerceptionTask>(pc, clock_, clock_, camera_, out, health_, pose_);
    const auto e = task->init(model_, calibration_, policy);
    EXPECT_TRUE(e.ok()) << e.message.data();
    if (!e.ok()) return nullptr;
    camera_.stage(1, 0);
    clock_.set(1 * kMs);
    task->run(1 * kMs);
    return task;
  }

  void set_images(std::uint64_t seed) {
    const auto img = perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, seed);
    std::copy(img.begin(), img.end(), camera_.left().begin());
    // The right eye sees the scene 2 px further left (a plane at constant disparity).
    for (int y = 0; y < FakeCamera::kH; ++y) {
      for (int x = 0; x < FakeCamera::kW; ++x) {
        camera_.right()[static_cast<std::size_t>(y * FakeCamera::kW + x)] =
            img[static_cast<std::size_t>(y * FakeCamera::kW + std::min(x + 2, FakeCamera::kW - 1))];
      }
    }
  }

  // Stages frame `counter` captured at capture_ms and runs one job at now_ms.
  void job(std::uint64_t counter, hal::TimeNs capture_ms, hal::TimeNs now_ms) {
    camera_.stage(counter, capture_ms * kMs);
    clock_.set(now_ms * kMs);
    task_->run(now_ms * kMs);
  }

  // The fixture's weights in a file whose flags say: trained with the memory and the shield.
  [[nodiscard]] control::Policy shielded_policy() const {
    control::Policy p;
    p.set(policy_.weights(),
          control::make_policy_meta(
              control::StateConfig{}, control::ActionConfig{},
              control::kPolicyFlagSectorMemory | control::kPolicyFlagActionShield));
    return p;
  }

  FakeClock clock_;
  FakeCamera camera_;
  exec::DoubleBuffer<Decision> decisions_;
  exec::DoubleBuffer<CameraHealth> health_;
  exec::DoubleBuffer<PoseSample> pose_;
  std::vector<std::uint8_t> file_;
  perception::Model model_;
  perception::StereoCalibration calibration_;
  control::Policy policy_;
  std::unique_ptr<PerceptionTask> task_;
};

TEST_F(PerceptionFixture, FreshFrameGivesADecisionForControl) {
  job(1, 0, 1);
  Decision d;
  ASSERT_TRUE(decisions_.read(d));
  EXPECT_EQ(d.sequence, 1U);
  EXPECT_EQ(d.frame_counter, 1U);
  EXPECT_EQ(d.t_capture_ns, 0);
  EXPECT_LT(d.action, control::kActions);
  for (const float s : d.state) {
    EXPECT_GE(s, -1.0F);
    EXPECT_LE(s, 1.0F);
  }
  CameraHealth h;
  ASSERT_TRUE(health_.read(h));
  EXPECT_EQ(h.last_frame_time_ns, 0);
  EXPECT_EQ(h.frames, 1U);
  EXPECT_EQ(task_->stages().detect.count(), 1U);
  EXPECT_EQ(task_->stages().total.count(), 1U);
}

// The fault matrix's perception_stalled hook, in both modes: from stall_at after the first
// job, for the stall's length, a job touches neither the camera nor its outputs (control
// sees a hung perception thread); blocking, it sleeps on the clock to the stall's end.
// After it, decisions resume.
TEST_F(PerceptionFixture, AnInjectedStallGivesNoDecisionAndNoHealthThenDecisionsResume) {
  for (const bool blocks : {false, true}) {
    SCOPED_TRACE(blocks ? "blocking" : "returning at once");
    PerceptionConfig pc;
    pc.goal_x_m = 5.0;
    pc.goal_y_m = 5.0;
    pc.start = {0.5, 0.5, 0.0};
    pc.test_stall_at_ns = 100 * kMs;
    pc.test_stall_ns = 200 * kMs;
    pc.test_stall_blocks = blocks;
    exec::DoubleBuffer<Decision> decisions;
    exec::DoubleBuffer<CameraHealth> health;
    clock_.set(0);
    PerceptionTask task(pc, clock_, clock_, camera_, decisions, health, pose_);
    ASSERT_TRUE(task.init(model_, calibration_, policy_).ok());
    const auto run_at = [&](std::uint64_t counter, hal::TimeNs now_ms) {
      set_images(counter);  // a new picture each time (the same one would be a frozen camera)
      camera_.stage(counter, now_ms * kMs);
      clock_.set(now_ms * kMs);
      task.run(now_ms * kMs);
    };
    Decision d;
    CameraHealth h;
    run_at(1, 10);  // the first job: the stall is timed from here
    ASSERT_TRUE(decisions.read(d));
    EXPECT_EQ(d.frame_counter, 1U);
    ASSERT_TRUE(health.read(h));
    const std::uint64_t frames = h.frames;
    run_at(2, 109);  // 99 ms after the first job: not yet
    ASSERT_TRUE(decisions.read(d));
    EXPECT_EQ(d.frame_counter, 2U);
    // Blocking, the first stalled job returns at the stall's end (310 ms); else each job
    // inside the stall returns at once.
    const std::vector<hal::TimeNs> stalled_ms =
        blocks ? std::vector<hal::TimeNs>{110} : std::vector<hal::TimeNs>{110, 250, 309};
    std::uint64_t counter = 3;
    for (const hal::TimeNs at_ms : stalled_ms) {
      run_at(counter++, at_ms);
      EXPECT_EQ(clock_.now_ns(), (blocks ? 310 : at_ms) * kMs) << at_ms;
      ASSERT_TRUE(decisions.read(d));
      EXPECT_EQ(d.frame_counter, 2U) << at_ms;  // nothing new written
      ASSERT_TRUE(health.read(h));
      EXPECT_EQ(h.frames, frames + 1) << at_ms;  // nor the camera's health
    }
    EXPECT_EQ(task.counters().test_stalled, stalled_ms.size());
    run_at(counter, 310);  // the stall's end: decisions resume
    ASSERT_TRUE(decisions.read(d));
    EXPECT_EQ(d.frame_counter, counter);
    EXPECT_EQ(task.counters().test_stalled, stalled_ms.size());
  }
}

TEST_F(PerceptionFixture, FrameOlderThanOneCameraPeriodIsDroppedAndCounted) {
  job(1, 0, 150);
  EXPECT_EQ(task_->counters().dropped_late, 1U);
  Decision d;
  EXPECT_FALSE(decisions_.read(d));
  CameraHealth h;
  ASSERT_TRUE(health_.read(h));
  EXPECT_EQ(h.dropped_late, 1U);
  EXPECT_EQ(h.last_frame_time_ns, -1);  // a dropped frame does not count as fresh
}

TEST_F(PerceptionFixture, IdenticalImageWithNewTimestampIsFrozen) {
  job(1, 0, 1);
  job(2, 100, 101);  // same pixels
  EXPECT_EQ(task_->counters().frozen, 1U);
  CameraHealth h;
  ASSERT_TRUE(health_.read(h));
  EXPECT_EQ(h.frozen_frames, 1U);
  EXPECT_EQ(task_->counters().decisions, 1U);  // no decision from a frozen frame
  set_images(2);
  job(3, 200, 201);
  ASSERT_TRUE(health_.read(h));
  EXPECT_EQ(h.frozen_frames, 0U);
  EXPECT_EQ(task_->counters().decisions, 2U);
}

TEST_F(PerceptionFixture, NothingNewIsNothingToDo) {
  clock_.set(1 * kMs);
  task_->run(1 * kMs);
  EXPECT_EQ(task_->counters().no_frame, 1U);
  job(1, 0, 1);
  job(1, 0, 2);  // the same frame counter again
  EXPECT_EQ(task_->counters().not_newer, 1U);
  EXPECT_EQ(task_->counters().decisions, 1U);
}

TEST_F(PerceptionFixture, PolicyTrainedWithoutMemoryIsRefusedWhenMemoryIsOn) {
  control::Policy camera_only;
  camera_only.set(policy_.weights(), control::make_policy_meta(control::StateConfig{},
                                                               control::ActionConfig{}, false));
  PerceptionTask other({}, clock_, clock_, camera_, decisions_, health_, pose_);
  const auto e = other.init(model_, calibration_, camera_only);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(std::string(e.message.data()).find("(memory on"), std::string::npos)
      << e.message.data();
}

TEST_F(PerceptionFixture, ShieldedPolicyDecidesAmongTheAllowedActions) {
  const control::Policy shielded = shielded_policy();
  PerceptionConfig pc;
  pc.use_shield = true;
  pc.shield_governor = false;
  PerceptionTask shield_task(pc, clock_, clock_, camera_, decisions_, health_, pose_);
  const auto e = shield_task.init(model_, calibration_, shielded);
  ASSERT_TRUE(e.ok()) << e.message.data();
  camera_.stage(1, 0);
  clock_.set(kMs);
  shield_task.run(kMs);
  Decision d;
  ASSERT_TRUE(decisions_.read(d));
  EXPECT_NE(d.allowed_mask, 0);
  EXPECT_NE(d.allowed_mask & (1U << d.action), 0U);  // the action taken is an allowed one
  // Without the governor the command is Eq. 7's speed for that action.
  EXPECT_DOUBLE_EQ(d.v_m_s,
                   control::action_velocity(d.action, d.heading_error_rad, pc.actions).v_m_s);
  // The same policy without the shield in use is refused.
  PerceptionTask unshielded({}, clock_, clock_, camera_, decisions_, health_, pose_);
  EXPECT_FALSE(unshielded.init(model_, calibration_, shielded).ok());
}

// The shield with every option (its own memory keeping near points, the views for unseen
// floor, turning in place when blocked): decisions among the allowed actions, and no heap
// allocation after init over 100 frames.
TEST_F(PerceptionFixture, ShieldWithUnseenSpaceOptionsAllocatesNothingAfterInit) {
  const control::Policy shielded = shielded_policy();
  PerceptionConfig pc;
  pc.use_shield = true;
  pc.shield.avoid_unseen = true;
  pc.shield.turn_in_place_when_blocked = true;
  pc.shield.memory_keep_within_m = 0.6;
  auto task =
      std::make_unique<PerceptionTask>(pc, clock_, clock_, camera_, decisions_, health_, pose_);
  ASSERT_TRUE(task->init(model_, calibration_, shielded).ok());
  const core::HeapRegion region;
  for (std::uint64_t k = 1; k <= 100; ++k) {
    camera_.left()[0] = static_cast<std::uint8_t>(k);  // never identical to the last frame
    camera_.stage(k, static_cast<hal::TimeNs>(k) * 100 * kMs);
    clock_.set((static_cast<hal::TimeNs>(k) * 100 + 1) * kMs);
    task->run((static_cast<hal::TimeNs>(k) * 100 + 1) * kMs);
    Decision d;
    ASSERT_TRUE(decisions_.read(d));
    EXPECT_NE(d.allowed_mask & (1U << d.action), 0U) << "frame " << k;
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(task->counters().decisions, 100U);
}

// The dense bands on a helper thread (the firmware's default with more than one CPU): the
// same decisions as on the task's own thread, frame by frame, one helper job per frame, and
// nothing allocated after init.
TEST_F(PerceptionFixture, BandHelperGivesTheSameDecisionsAndAllocatesNothing) {
  exec::HelperThread helper;
  ASSERT_TRUE(helper.start());
  PerceptionConfig pc;
  pc.goal_x_m = 5.0;
  pc.goal_y_m = 5.0;
  pc.start = {0.5, 0.5, 0.0};
  pc.band_helper = &helper;
  exec::DoubleBuffer<Decision> helped_decisions;
  auto helped = std::make_unique<PerceptionTask>(pc, clock_, clock_, camera_, helped_decisions,
                                                 health_, pose_);
  ASSERT_TRUE(helped->init(model_, calibration_, policy_).ok());
  std::array<std::vector<std::uint8_t>, 2> imgs{
      perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 21),
      perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 22)};
  job(1, 0, 1);         // each task's first job before the region
  camera_.stage(1, 0);  // the same frame again, for the other task
  helped->run(1 * kMs);
  const core::HeapRegion region;
  int differing_states = 0;
  Decision previous;
  for (std::uint64_t k = 2; k < 52; ++k) {
    const auto& img = imgs[k % 2];
    std::copy(img.begin(), img.end(), camera_.left().begin());
    camera_.left()[0] = static_cast<std::uint8_t>(k);
    const auto capture_ms = static_cast<hal::TimeNs>(k) * 100;
    job(k, capture_ms, capture_ms + 1);
    camera_.stage(k, capture_ms * kMs);
    helped->run((capture_ms + 1) * kMs);
    Decision alone;
    Decision with_helper;
    ASSERT_TRUE(decisions_.read(alone));
    ASSERT_TRUE(helped_decisions.read(with_helper));
    ASSERT_EQ(with_helper.frame_counter, k);
    EXPECT_EQ(with_helper.state, alone.state) << "frame " << k;
    EXPECT_EQ(with_helper.q, alone.q) << "frame " << k;
    EXPECT_EQ(with_helper.action, alone.action) << "frame " << k;
    if (k > 2 && alone.state != previous.state) ++differing_states;
    previous = alone;
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_GT(differing_states, 10);  // the frames did change the state: not a trivial match
  // The bands on every frame; the boxes' matching too on frames where the bands were done
  // before the last box was claimed (timing decides how often).
  EXPECT_GE(helper.jobs_done(), 51U);
  EXPECT_LE(helper.jobs_done(), 102U);
  EXPECT_EQ(helper.refused_posts(), 0U);
  EXPECT_EQ(helped->stages().bands.count(), 51U);
  EXPECT_LE(helped->counters().boxes_matched_on_helper, helped->counters().detections);
  EXPECT_EQ(helped->counters().decisions, task_->counters().decisions);
}

// The detector split across two helper threads (--detect-workers 2) beside the band helper:
// the same decisions as the task alone, frame by frame, every convolution of the small
// model split on every frame, nothing allocated after init.
TEST_F(PerceptionFixture, DetectWorkersGiveTheSameDecisionsAndAllocateNothing) {
  exec::HelperThread helper;
  ASSERT_TRUE(helper.start());
  exec::WorkerPool pool;
  ASSERT_TRUE(pool.start(2));
  DetectWorkers workers(pool);
  PerceptionConfig pc;
  pc.goal_x_m = 5.0;
  pc.goal_y_m = 5.0;
  pc.start = {0.5, 0.5, 0.0};
  pc.band_helper = &helper;
  pc.detect_parallel = &workers;
  pc.detect_min_split_macs = 0;
  exec::DoubleBuffer<Decision> split_decisions;
  auto split = std::make_unique<PerceptionTask>(pc, clock_, clock_, camera_, split_decisions,
                                                health_, pose_);
  ASSERT_TRUE(split->init(model_, calibration_, policy_).ok());
  job(1, 0, 1);
  camera_.stage(1, 0);
  split->run(1 * kMs);
  const std::uint64_t splits_per_frame = pool.jobs_run();
  ASSERT_GT(splits_per_frame, 5U);
  std::vector<std::vector<std::uint8_t>> imgs;
  for (std::uint64_t k = 0; k < 22; ++k)
    imgs.push_back(perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 30 + k));
  const core::HeapRegion region;
  for (std::uint64_t k = 2; k < 22; ++k) {
    std::copy(imgs[k].begin(), imgs[k].end(), camera_.left().begin());
    const auto capture_ms = static_cast<hal::TimeNs>(k) * 100;
    job(k, capture_ms, capture_ms + 1);
    camera_.stage(k, capture_ms * kMs);
    split->run((capture_ms + 1) * kMs);
    Decision alone;
    Decision with_workers;
    ASSERT_TRUE(decisions_.read(alone));
    ASSERT_TRUE(split_decisions.read(with_workers));
    ASSERT_EQ(with_workers.frame_counter, k);
    EXPECT_EQ(with_workers.detection_count, alone.detection_count) << "frame " << k;
    EXPECT_EQ(with_workers.state, alone.state) << "frame " << k;
    EXPECT_EQ(with_workers.q, alone.q) << "frame " << k;
    EXPECT_EQ(with_workers.action, alone.action) << "frame " << k;
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(pool.jobs_run(), 21 * splits_per_frame);
  EXPECT_EQ(pool.parts_inline(), 0U);
}

// The occupancy grid without and with the person tracker: only with it does the decision say
// it carries the tracks (telemetry's "people"), every one a live track of the tracker's, and
// nothing is allocated after init either way.
TEST_F(PerceptionFixture, DecisionCarriesTheTrackerTracksOnlyWhenPeopleAreTracked) {
  control::Policy grid_policy;
  grid_policy.set(policy_.weights(),
                  control::make_policy_meta(control::StateConfig{}, control::ActionConfig{},
                                            control::kPolicyFlagOccupancyGrid));
  for (const bool people : {false, true}) {
    PerceptionConfig pc;
    pc.goal_x_m = 5.0;
    pc.goal_y_m = 5.0;
    pc.start = {0.5, 0.5, 0.0};
    pc.use_grid = true;
    pc.use_memory = false;
    pc.map.track_people = people;
    exec::DoubleBuffer<Decision> out;
    auto task = run_first_frame(pc, grid_policy, out);
    ASSERT_NE(task, nullptr);
    std::array<std::vector<std::uint8_t>, 2> imgs{
        perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 31),
        perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 32)};
    const core::HeapRegion region;
    for (std::uint64_t k = 2; k < 52; ++k) {
      std::copy(imgs[k % 2].begin(), imgs[k % 2].end(), camera_.left().begin());
      camera_.left()[0] = static_cast<std::uint8_t>(k);
      const auto capture_ms = static_cast<hal::TimeNs>(k) * 100;
      camera_.stage(k, capture_ms * kMs);
      clock_.set((capture_ms + 1) * kMs);
      task->run((capture_ms + 1) * kMs);
      Decision d;
      ASSERT_TRUE(out.read(d));
      ASSERT_EQ(d.frame_counter, k);
      EXPECT_EQ(d.people_tracked, people);
      const mapping::LocalMap* map = task->local_map();
      ASSERT_NE(map, nullptr);
      ASSERT_EQ(d.people_kept, people ? map->tracker().tracks().size() : 0U);
      for (std::size_t i = 0; i < d.people_kept; ++i) {
        EXPECT_EQ(d.people[i].id, map->tracker().tracks()[i].id);
        EXPECT_NE(d.people[i].id, 0U);
      }
      // The refusals are the tracker's counters, per reason (zero here: good detections).
      const mapping::TrackerCounters& tc = map->tracker().counters();
      EXPECT_EQ(d.people_refused.nonfinite_depth, people ? tc.nonfinite_depth : 0U);
      EXPECT_EQ(d.people_refused.jumps, people ? tc.jumps_refused : 0U);
    }
    EXPECT_EQ(region.allocations(), 0U) << (people ? "people on" : "people off");
  }
}

// A motion policy (12 inputs) runs only with tracked people and the motion state on, and then
// its decisions carry twelve values: the closing speeds, finite and in [0, 3] m/s. A seven-input
// policy's decisions carry seven.
TEST_F(PerceptionFixture, MotionPolicyNeedsTrackedPeopleAndGetsTheClosingSpeeds) {
  const std::uint32_t flags =
      control::kPolicyFlagOccupancyGrid | control::kPolicyFlagPeople | control::kPolicyFlagMotion;
  control::Policy motion;
  motion.set(policy_.weights(),
             control::make_policy_meta(control::StateConfig{}, control::ActionConfig{}, flags));
  PerceptionConfig pc;
  pc.use_grid = true;
  pc.use_memory = false;
  pc.map.track_people = true;
  {
    PerceptionConfig no_motion = pc;  // the state source differs
    PerceptionTask t(no_motion, clock_, clock_, camera_, decisions_, health_, pose_);
    const auto e = t.init(model_, calibration_, motion);
    EXPECT_FALSE(e.ok());
    EXPECT_NE(std::string(e.message.data()).find("motion state"), std::string::npos)
        << e.message.data();
  }
  {
    PerceptionConfig no_people = pc;  // motion without people contradicts itself
    no_people.use_motion = true;
    no_people.map.track_people = false;
    PerceptionTask t(no_people, clock_, clock_, camera_, decisions_, health_, pose_);
    const auto e = t.init(model_, calibration_, motion);
    EXPECT_FALSE(e.ok());
    EXPECT_NE(std::string(e.message.data()).find("motion needs people"), std::string::npos)
        << e.message.data();
  }
  pc.use_motion = true;
  exec::DoubleBuffer<Decision> out;
  auto task = run_first_frame(pc, motion, out);
  ASSERT_NE(task, nullptr);
  Decision d;
  ASSERT_TRUE(out.read(d));
  EXPECT_EQ(d.state_size, control::kMotionStateSize);
  for (std::size_t i = control::kStateSize; i < control::kMotionStateSize; ++i) {
    EXPECT_TRUE(std::isfinite(d.state[i]));
    EXPECT_GE(d.state[i], 0.0F);
    EXPECT_LE(d.state[i], static_cast<float>(control::kMaxClosingSpeedMps));
  }
  EXPECT_EQ(d.q, motion.q_values(d.state));
  camera_.stage(2, 100 * kMs);
  clock_.set(101 * kMs);
  task_->run(101 * kMs);
  Decision seven;
  ASSERT_TRUE(decisions_.read(seven));
  EXPECT_EQ(seven.state_size, control::kStateSize);
}

TEST_F(PerceptionFixture, MismatchedCalibrationIsRefusedAtInit) {
  PerceptionTask other({}, clock_, clock_, camera_, decisions_, health_, pose_);
  const auto e =
      other.init(model_, perception::StereoCalibration::identity(config::StereoCamera{}), policy_);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(std::string(e.message.data()).find("calibration"), std::string::npos);
}

TEST_F(PerceptionFixture, NoHeapAllocationAfterInitOver100Frames) {
  ASSERT_TRUE(core::heap_monitor_active());
  job(1, 0, 1);  // first job
  std::array<std::vector<std::uint8_t>, 2> imgs{
      perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 11),
      perception::testing::synthetic_image(FakeCamera::kW, FakeCamera::kH, 12)};
  const core::HeapRegion region;
  for (std::uint64_t k = 2; k < 102; ++k) {
    const auto& img = imgs[k % 2];
    std::copy(img.begin(), img.end(), camera_.left().begin());
    camera_.left()[0] = static_cast<std::uint8_t>(k);  // never identical to the last frame
    job(k, static_cast<hal::TimeNs>(k) * 100, static_cast<hal::TimeNs>(k) * 100 + 1);
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(task_->counters().decisions, 101U);
}

}  // namespace
}  // namespace parallax::app
