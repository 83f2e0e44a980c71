// People the camera sees, tracked in the odometry frame: the detector's person boxes (their
// columns and stereo depth, mapping::CameraReadings with BoxKind::kPerson) become positions,
// and a constant-velocity Kalman filter per person gives each one a position, a velocity and
// their uncertainty, also while the person is out of view. docs/person-tracker.md describes
// the model and the lifecycle; the numbers are PersonTrackerConfig's.
//
// Per frame (update()):
//   1. every track is predicted to the frame's time (state x, y, vx, vy; white-noise
//      acceleration of accel_psd_m2_per_s3);
//   2. each person box becomes a position: its centre column and depth (plus
//      centre_behind_face_m: stereo measures the near face) through the grid's camera model
//      (fx, cx from the image width and hfov; the eye mount_forward_m ahead of the axle),
//      with a covariance that grows with the depth as stereo's does; boxes with a depth
//      that is not finite or out of range, or columns off the image, are counted and ignored;
//   3. gating: a box may update a track only within gate_chi2 of it (Mahalanobis, two
//      degrees of freedom) and no farther than a person can walk since it was last seen;
//      assignment is greedy, the globally nearest pair (Mahalanobis) first;
//   4. lifecycle: an unassigned box starts a tentative track, confirmed after confirm_hits
//      of its first confirm_window frames, else deleted; a confirmed track that should have
//      been seen (in the view and not hidden behind a nearer reading) and was not is deleted
//      after max_missed_visible_s; out of view or hidden it coasts, its covariance growing,
//      and is deleted max_coast_s after it was last seen (or once its position sigma passes
//      max_position_sigma_m).
//
// Frames and units: the odometry frame (x forward at the start pose, y left, yaw CCW in
// radians, the robot's pose at its axle centre), metres, seconds, image columns in
// full-resolution left-image pixels. Fixed capacity (kMaxTracks tracks, kMaxPersonDetections
// person boxes per frame), members only; no allocation, no exceptions. Single-threaded.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/mapping/camera_readings.hpp"
#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping {

inline constexpr std::size_t kMaxTracks = 16;
inline constexpr std::size_t kMaxPersonDetections = 32;

struct PersonTrackerConfig {
  // The camera (set from the grid's: person_tracker_config_for()).
  int image_width_px = config::kDefaultRobot.camera.width_px;
  double hfov_rad = config::kDefaultRobot.camera.hfov_rad;
  double mount_forward_m = config::kDefaultRobot.camera.mount_forward_m;
  // Motion model: continuous white-noise acceleration, per axis, of this power spectral
  // density (m²/s³): the velocity's variance grows by this much per second unseen (σ 0.7
  // m/s after 1 s), the position's by a third of it times t³. Walkers change speed or
  // heading by about 1 m/s within a second or two; a smaller value smooths the velocity
  // but narrows the gate for a person who stops or dodges (docs/person-tracker.md has the
  // figures for 0.25, 0.5, 1 and 2).
  double accel_psd_m2_per_s3 = 0.5;
  double initial_speed_sigma_mps = 1.5;  // a new track's velocity sigma (walking pace)
  // Measurement: stereo depth sigma grows with the square of the depth (disparity noise),
  // sigma_Z = depth_sigma_floor_m + depth_sigma_per_m2 · Z²; across, the box centre wanders
  // over the body (lateral_sigma_m) plus bearing_sigma_rad · Z.
  double depth_sigma_floor_m = 0.05;
  double depth_sigma_per_m2 = 0.02;
  double lateral_sigma_m = 0.08;
  double bearing_sigma_rad = 0.01;
  // Stereo measures a box's near face; a person's centre is this much farther.
  double centre_behind_face_m = 0.15;
  // A person's half width (m): the image span a predicted track covers.
  double person_radius_m = 0.25;
  // Person boxes at depths outside [min_depth_m, max_depth_m] are refused (counted);
  // a track is in view only within that range and inside the image.
  double min_depth_m = 0.20;
  double max_depth_m = 6.0;
  // Gating: the Mahalanobis distance squared (chi² with 2 dof: 9.21 = 99 %), and the
  // farthest a person walks: max_speed_mps · (time since last seen) + jump_slack_m.
  double gate_chi2 = 9.21;
  double max_speed_mps = 2.5;
  double jump_slack_m = 0.5;
  // Lifecycle.
  int confirm_hits = 3;    // M: hits needed ...
  int confirm_window = 5;  // ... within a tentative track's first N frames (M ≤ N ≤ 32)
  double max_missed_visible_s = 0.6;  // confirmed, should be seen, is not: deleted after
  double max_coast_s = 2.0;           // unseen for this long (any reason): deleted
  double max_position_sigma_m = 3.0;  // position sigma (sqrt of the larger eigenvalue)
  // A reading this much nearer than a predicted track, in its columns, hides it.
  double occlusion_margin_m = 0.3;
};

// The grid's camera model (image width, hfov, mount) and the defaults otherwise.
PersonTrackerConfig person_tracker_config_for(const GridConfig& grid);
// `c` with every field finite and in range (defaults for the others).
PersonTrackerConfig sanitized(const PersonTrackerConfig& c);

enum class TrackStatus : std::uint8_t { kTentative, kConfirmed };

struct Track {
  std::uint32_t id = 0;  // unique since construction, never 0 for a live track
  TrackStatus status = TrackStatus::kTentative;
  Eigen::Matrix<double, 4, 1> x = Eigen::Matrix<double, 4, 1>::Zero();  // x_m, y_m, vx, vy
  Eigen::Matrix<double, 4, 4> p = Eigen::Matrix<double, 4, 4>::Identity();
  double last_seen_t_s = 0.0;
  double missed_visible_s = 0.0;  // unseen while it should have been seen, since last hit
  int frames = 0;                 // frames since birth (the birth frame is 1)
  int hits = 0;                   // frames with a detection, since birth
  bool seen = false;              // updated by a detection this frame
  bool in_view = false;           // predicted in the view this frame (and not hidden)
  int detection = -1;             // this frame's accepted person box that updated it (-1: none)
  [[nodiscard]] double x_m() const { return x(0); }
  [[nodiscard]] double y_m() const { return x(1); }
  [[nodiscard]] double vx_mps() const { return x(2); }
  [[nodiscard]] double vy_mps() const { return x(3); }
  [[nodiscard]] double position_sigma_m() const;  // sqrt of the larger eigenvalue
  [[nodiscard]] bool confirmed() const { return status == TrackStatus::kConfirmed; }
  [[nodiscard]] double speed_mps() const { return std::hypot(x(2), x(3)); }
  // A walking person: confirmed, at least min_speed_mps fast. The local map keeps walking
  // people out of the grid and in its sectors and the shield's forecast; people standing
  // still are obstacles in the grid like any other.
  [[nodiscard]] bool walking(double min_speed_mps) const {
    return confirmed() && speed_mps() >= min_speed_mps;
  }
};

// The position sigma of a 2×2 position covariance (m): the square root of its larger
// eigenvalue, the semi-major axis of the 1-sigma ellipse.
double position_sigma_m(const Eigen::Matrix<double, 2, 2>& cov_m2);

// A track rolled forward without measurements (PersonTracker::predict).
struct TrackPrediction {
  double x_m = 0.0;
  double y_m = 0.0;
  Eigen::Matrix<double, 2, 2> cov_m2 = Eigen::Matrix<double, 2, 2>::Zero();  // position
};

// Image columns where a confirmed person stands this frame, with the depth (m, face) it
// stands at: the local map keeps these columns' band readings out of the static grid.
struct PersonSpan {
  float u_left_px = 0.0F;
  float u_right_px = 0.0F;
  float depth_m = 0.0F;
  float speed_mps = 0.0F;  // the track's speed (the local map keeps standing people in the grid)
  std::uint32_t track_id = 0;
};

// Per reason, since construction.
struct TrackerCounters {
  std::uint32_t frames = 0;
  std::uint32_t detections = 0;          // person boxes accepted
  std::uint32_t nonfinite_depth = 0;     // refused: NaN / inf depth
  std::uint32_t depth_out_of_range = 0;  // refused: depth outside [min_depth_m, max_depth_m]
  std::uint32_t bad_column = 0;          // refused: columns not finite or off the image
  std::uint32_t detections_dropped = 0;  // beyond kMaxPersonDetections in one frame
  std::uint32_t births = 0;
  std::uint32_t births_dropped = 0;  // no free track (at kMaxTracks)
  std::uint32_t confirmations = 0;
  std::uint32_t tentative_deleted = 0;  // never confirmed
  std::uint32_t deleted_missed = 0;     // confirmed, missed in view for max_missed_visible_s
  std::uint32_t deleted_coasted = 0;    // unseen for max_coast_s
  std::uint32_t deleted_uncertain = 0;  // position sigma beyond max_position_sigma_m
  std::uint32_t jumps_refused = 0;      // pairs inside the gate, farther than a person walks
  std::uint32_t nonfinite_pose = 0;     // frame dropped
  std::uint32_t bad_time = 0;           // time NaN / inf or going back: frame not predicted
  std::uint32_t resets = 0;
};

class PersonTracker {
 public:
  explicit PersonTracker(const PersonTrackerConfig& c = {});

  void reset();  // forgets every track (a new mission, an odometry jump)

  // One camera frame: its person boxes (and, for occlusion, all its readings) seen from
  // `robot` at t_s.
  void update(const CameraReadings& readings, const GridPose& robot, double t_s);

  [[nodiscard]] std::span<const Track> tracks() const { return {tracks_.data(), count_}; }
  [[nodiscard]] std::size_t confirmed_count() const;
  // This frame's confirmed people in the image (see PersonSpan).
  [[nodiscard]] std::span<const PersonSpan> person_spans() const {
    return {spans_.data(), span_count_};
  }
  // `t` rolled forward by dt_s (s, clamped to [0, 60]; NaN reads 0) under the motion model,
  // with no measurement: for a look-ahead over the next seconds. The track is not changed.
  [[nodiscard]] TrackPrediction predict(const Track& t, double dt_s) const;
  [[nodiscard]] const TrackerCounters& counters() const { return counters_; }
  [[nodiscard]] const PersonTrackerConfig& config() const { return cfg_; }

 private:
  struct Measurement {
    Eigen::Matrix<double, 2, 1> z = Eigen::Matrix<double, 2, 1>::Zero();  // odometry frame
    Eigen::Matrix<double, 2, 2> r = Eigen::Matrix<double, 2, 2>::Identity();
    float u_left_px = 0.0F;
    float u_right_px = 0.0F;
    float face_depth_m = 0.0F;
  };
  void predict(double dt_s);
  std::size_t collect(const CameraReadings& readings, const GridPose& robot);
  void associate(std::size_t n_det, double t_s);
  void correct(Track& t, int det_index, double t_s);
  void age_unseen(const CameraReadings& readings, const GridPose& robot, double dt_s);
  void births(std::size_t n_det, double t_s);
  void prune();
  // Predicted face depth (m) and image span of a point in the odometry frame; false when
  // it is behind the eye.
  bool project(const GridPose& robot, double x_m, double y_m, float& u_left_px, float& u_right_px,
               float& face_depth_m) const;

  PersonTrackerConfig cfg_;
  double fx_px_ = 1.0;
  double cx_px_ = 0.0;
  std::uint32_t next_id_ = 1;
  bool has_time_ = false;
  double last_t_s_ = 0.0;

  std::array<Track, kMaxTracks> tracks_{};
  std::size_t count_ = 0;
  std::array<Measurement, kMaxPersonDetections> det_{};
  std::array<int, kMaxPersonDetections> det_track_{};  // assigned track index, -1 none
  std::array<std::array<float, kMaxPersonDetections>, kMaxTracks> cost_{};  // d², <0 gated out
  std::array<PersonSpan, kMaxTracks> spans_{};
  std::size_t span_count_ = 0;
  TrackerCounters counters_{};
};

}  // namespace parallax::mapping
