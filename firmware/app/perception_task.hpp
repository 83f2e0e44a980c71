// The perception/decision task, at the camera rate (10 Hz): per job
//   capture the newest stereo pair (timeout 0: a frame not newer than the last one means
//   nothing to do) → drop it if older than one camera period (counted) → frozen check (same
//   image hash as the previous frame with a newer timestamp: counted, not processed) →
//   rectify (calibration file) → int8 detector + decode/NMS → stereo depth (per-box
//   distances, plus the dense band in fused mode) → camera sectors → SectorMemory (when
//   configured) → 7-value state (goal from control's odometry pose) → frozen DQN →
//   [action shield] → action → (v, ω) → Decision to control (DoubleBuffer); camera health to
//   control. With a policy on the occupancy grid (its file's flags): the frame's depth
//   readings → mapping::LocalMap (grid, sectors around the robot, subgoal) → the state (its
//   goal the subgoal when the way is blocked) → DQN → the grid shield.
// Every stage is timed on the profiling clock (real time, also under lockstep where the
// firmware clock stands still while a job runs). Storage (frames, detector input, engine
// arena, depth buffers) is fixed at init(); run() does not allocate. The frame → sectors
// stages are perception::FramePipeline's, shared with the DQN tool's rendered observation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "firmware/app/app_channels.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/control/actions.hpp"
#include "firmware/control/policy.hpp"
#include "firmware/control/sector_memory.hpp"
#include "firmware/control/state_builder.hpp"
#include "firmware/control/view_memory.hpp"
#include "firmware/exec/double_buffer.hpp"
#include "firmware/exec/helper_thread.hpp"
#include "firmware/exec/latency_stats.hpp"
#include "firmware/exec/task.hpp"
#include "firmware/mapping/camera_readings.hpp"
#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/grid_snapshot.hpp"
#include "firmware/mapping/local_map.hpp"
#include "firmware/perception/detections.hpp"
#include "firmware/perception/frame_pipeline.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/stereo/calibration.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"
#include "hal/clock.hpp"
#include "hal/stereo_camera.hpp"

namespace parallax::app {

// Capacities (in the type: the task object is allocated once, at init).
inline constexpr std::uint16_t kMaxFrameWidthPx = 640;
inline constexpr std::uint16_t kMaxFrameHeightPx = 480;
inline constexpr std::size_t kMaxFramePx = std::size_t{kMaxFrameWidthPx} * kMaxFrameHeightPx;

struct PerceptionConfig {
  hal::TimeNs camera_period_ns = 100 * hal::kNsPerMs;
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
  control::Pose2 start{};  // used until control's odometry is valid
  // SectorMemory sectors in the state; must match the policy file's flag (init refuses a
  // mismatch).
  bool use_memory = true;
  // The action shield (action_shield.hpp) masks the policy's actions; must match the
  // policy file's flag too. It keeps its own SectorMemory (and, with shield.avoid_unseen, a
  // ViewMemory), fed with the same camera sectors, whether or not use_memory is on.
  bool use_shield = false;
  control::ShieldConfig shield{};
  // The rolling occupancy grid as the state's sectors and the shield's obstacles
  // (mapping::LocalMap; the policy file's kPolicyFlagOccupancyGrid, excludes use_memory),
  // and its planner's subgoal as the state's goal (kPolicyFlagSubgoal). Both must match the
  // file. map.use_subgoal is set from use_subgoal at init.
  bool use_grid = false;
  bool use_subgoal = false;
  // The motion state (kPolicyFlagMotion): the tracked people's closing speed per sector after
  // the paper's seven values. Needs map.track_people; must match the file.
  bool use_motion = false;
  mapping::LocalMapConfig map{};
  // With use_grid: copy the grid about every this many seconds of frame time into storage
  // made at init (mapping::GridSnapshots, for the mission's map pictures); 0: none.
  double grid_snapshot_every_s = 0.0;
  // Command the shield's governed speed (shielded_velocity), as the policy file's shield flag
  // and the DQN tool's evaluation do. Off: the shield's action at Eq. 7's speed, the
  // earlier default, until the near band and the stereo-field memory made the
  // governor pay off in HIL on unseen worlds (docs/experiments/readme-history.md).
  bool shield_governor = true;
  perception::DepthMode depth_mode = perception::DepthMode::kFused;
  perception::DecodeOptions decode{};
  // Signalled after every decision written (realtime mode: wakes the control task so the
  // decision reaches the wheels at once); null: none.
  hal::Event* decision_event = nullptr;
  // Runs the dense stereo bands on a second core while this task's thread runs the
  // detector and the per-box depth (the frame → decision time is then about the longer of
  // the two, not their sum); null: every stage on the task's thread. Started by the caller,
  // before init(). The results are the same either way.
  exec::HelperThread* band_helper = nullptr;
  // Splits the detector's large convolutions across helper cores (fork-join inside
  // detect(): perception::FramePipeline::set_parallel); null: the detector on this task's
  // thread. Started by the caller, before init(). The detections are the same either way.
  perception::ParallelFor* detect_parallel = nullptr;
  // Engine::set_parallel's rule (tests lower it to split a small model).
  std::uint64_t detect_min_split_macs = perception::Engine::kMinSplitMacs;
  control::StateConfig state{};
  control::ActionConfig actions{};
  control::SectorMemoryConfig memory{};
  // Test only (the fault matrix's perception_stalled): test_stall_at_ns after the first
  // job (on the firmware clock), for test_stall_ns, every job is stalled: with test_stall_blocks it
  // sleeps on the clock until the stall ends (its own thread, the threaded executive); else
  // it returns at once, having touched neither the camera nor its outputs (the cyclic
  // executive runs control on the same thread, which a sleep would stall too). Either way
  // control sees what a hung perception thread gives it: no new decision, no camera health.
  // test_stall_ns 0: never.
  hal::TimeNs test_stall_at_ns = 0;
  hal::TimeNs test_stall_ns = 0;
  bool test_stall_blocks = false;
};

struct PerceptionCounters {
  std::uint64_t jobs = 0;
  std::uint64_t no_frame = 0;      // nothing new (timeout 0)
  std::uint64_t not_newer = 0;     // the camera returned a frame not newer than the last
  std::uint64_t dropped_late = 0;  // older than one camera period
  std::uint64_t frozen = 0;        // identical image with a newer timestamp
  std::uint64_t disconnected = 0;
  std::uint64_t camera_errors = 0;  // other capture failures
  std::uint64_t processed = 0;
  std::uint64_t rectify_errors = 0;
  std::uint64_t detector_errors = 0;
  std::uint64_t depth_errors = 0;
  std::uint64_t detections = 0;
  std::uint64_t boxes_matched_on_helper = 0;  // box depths the band helper matched
  std::uint64_t decisions = 0;
  std::uint64_t skipped_frames = 0;  // frame-counter gaps (frames the camera made, unseen)
  std::uint64_t test_stalled = 0;    // jobs stalled by the test hook (test_stall_ns)
  // Decisions per shield reason (control::ShieldReason), with the shield on.
  std::array<std::uint64_t, control::kShieldReasonCount> shield_reasons{};
};

struct StageStats {
  exec::LatencyStats capture{};
  exec::LatencyStats rectify{};
  exec::LatencyStats detect{};
  exec::LatencyStats depth{};      // per-box depth, then the bands or waiting for the helper's
  exec::LatencyStats bands{};      // the dense bands alone (on the helper when there is one)
  exec::LatencyStats state{};      // without the local map's part
  exec::LatencyStats local_map{};  // map update + grid shield (a policy on the grid only)
  exec::LatencyStats policy{};
  exec::LatencyStats total{};  // capture → decision published
};

class PerceptionTask final : public exec::Runnable {
 public:
  struct InitError {
    std::array<char, 200> message{};
    [[nodiscard]] bool ok() const { return message[0] == '\0'; }
  };

  PerceptionTask(const PerceptionConfig& config, hal::Clock& clock, hal::Clock& profiling_clock,
                 hal::StereoCamera& camera, exec::DoubleBuffer<Decision>& decisions,
                 exec::DoubleBuffer<CameraHealth>& health,
                 const exec::DoubleBuffer<PoseSample>& pose);

  // Init only (allocates the depth and rectification buffers). `model` and `policy` must
  // outlive the task. Fails (message set) on a geometry, calibration, arena or model
  // mismatch.
  InitError init(const perception::Model& model, const perception::StereoCalibration& calibration,
                 const control::Policy& policy);

  void run(hal::TimeNs release_ns) override;
  // Input-driven runs (realtime mode): waits for the camera's next frame; run() takes it.
  bool wait_input(hal::TimeNs timeout_ns) override;

  [[nodiscard]] const PerceptionCounters& counters() const { return counters_; }
  [[nodiscard]] const StageStats& stages() const { return stages_; }
  [[nodiscard]] const CameraHealth& health() const { return health_; }
  [[nodiscard]] const Decision& last_decision() const { return decision_; }
  // The local map (use_grid), or null; read it only while the task is not running (after
  // the mission, for the report's map).
  [[nodiscard]] const mapping::LocalMap* local_map() const {
    return cfg_.use_grid ? map_.get() : nullptr;
  }
  // The grid's snapshots (use_grid and grid_snapshot_every_s), or null; as local_map().
  [[nodiscard]] const mapping::GridSnapshots* grid_snapshots() const { return snapshots_.get(); }

 private:
  // The dense bands of the current frame, posted to cfg_.band_helper (or run inline).
  class BandJob final : public exec::HelperJob {
   public:
    explicit BandJob(PerceptionTask& task) : task_(task) {}
    void run_on_helper() override;
    bool ok = false;

   private:
    PerceptionTask& task_;
  };
  // After the bands, the helper takes boxes to match from the same counter as this thread.
  class BoxJob final : public exec::HelperJob {
   public:
    explicit BoxJob(PerceptionTask& task) : task_(task) {}
    void run_on_helper() override;
    std::uint64_t matched = 0;

   private:
    PerceptionTask& task_;
  };

  // One frame's steps: perception, the policy's state, the choice, the decision record.
  struct Choice {
    control::QValues q{};
    std::uint8_t allowed_mask = 0x1F;
    bool fallback = false;
    control::ShieldReason reason = control::ShieldReason::kClear;
    std::size_t action = 0;
    control::BodyVelocity vel{};
  };
  bool process(const hal::StereoFrameInfo& info, hal::TimeNs t_start);
  bool perceive(hal::TimeNs& t);
  void read_pose();
  control::PolicyState policy_state(const hal::StereoFrameInfo& info, const control::Pose2& pose,
                                    control::GoalRelative& goal);
  Choice choose(const control::PolicyState& state, const control::Pose2& pose,
                const control::GoalRelative& goal);
  void publish(const hal::StereoFrameInfo& info, const control::PolicyState& state,
               const control::Pose2& pose, const control::GoalRelative& goal, const Choice& c);
  static std::uint64_t image_hash(const std::uint8_t* a, const std::uint8_t* b, std::size_t n);

  PerceptionConfig cfg_;
  hal::Clock& clock_;
  hal::Clock& prof_;
  hal::StereoCamera& camera_;
  exec::DoubleBuffer<Decision>& decisions_out_;
  exec::DoubleBuffer<CameraHealth>& health_out_;
  const exec::DoubleBuffer<PoseSample>& pose_in_;

  const control::Policy* policy_ = nullptr;
  perception::FramePipeline pipeline_;
  control::SectorMemory memory_;            // the state's (as the policy was trained)
  control::SectorMemory shield_memory_;     // the shield's: its own horizon and keep_within_m
  control::ViewMemory views_;               // where the camera saw free floor (avoid_unseen)
  control::PersonSightings people_;         // the person boxes of the last frames (person stop)
  std::unique_ptr<mapping::LocalMap> map_;  // use_grid: made at init (about 1 MB)
  std::unique_ptr<mapping::GridSnapshots> snapshots_;  // use_grid, snapshots on: made at init
  mapping::CameraReadings readings_{};  // this frame's, for the grid and the person stop
  hal::TimeNs map_update_ns_ = 0;       // this frame's LocalMap::update (stage local_map)
  hal::TimeNs grid_shield_ns_ = 0;      // this frame's grid shield (stage local_map)
  double target_x_m_ = 0.0;             // the state's target this frame
  double target_y_m_ = 0.0;
  hal::ImageGeometry geometry_{};

  std::uint64_t last_counter_ = 0;
  hal::TimeNs last_capture_ns_ = -1;
  std::uint64_t last_hash_ = 0;
  bool have_hash_ = false;
  PoseSample pose_{};
  CameraHealth health_{};
  Decision decision_{};
  PerceptionCounters counters_{};
  hal::TimeNs first_job_ns_ = -1;  // the test stall counts from it
  StageStats stages_{};
  BandJob band_job_{*this};
  BoxJob box_job_{*this};

  alignas(64) std::array<std::uint8_t, kMaxFramePx> left_{};
  alignas(64) std::array<std::uint8_t, kMaxFramePx> right_{};
};

}  // namespace parallax::app
