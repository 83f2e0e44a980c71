// Observation sources: where the five sector distances of the state come from. The
// environment asks a source for SectorDistances and always builds the 7-value state with
// the firmware's own build_state(), so a source can be swapped without touching training:
//   AnalyticObservation  ground-truth geometry + stereo-like noise and detector dropout
//   RenderedObservation  renderer → int8 detector → stereo depth → SectorAccumulator
//                        (rendered_observation.hpp)
// Each observe() also leaves the frame's depth readings for an occupancy grid
// (readings(): mapping::CameraReadings, what perception::camera_readings gives the
// firmware's grid).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "firmware/control/state_builder.hpp"
#include "firmware/mapping/camera_readings.hpp"
#include "sim_hal/world/footprint.hpp"
#include "tools/dqn/dqn_config.hpp"

namespace parallax::dqn {

class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  // A new episode in world `w` (cached geometry is rebuilt; the noise stream reseeded).
  virtual void reset(const sim::World& w, std::uint64_t seed) = 0;
  // Sector distances seen from robot pose `robot` at time t_s.
  virtual control::SectorDistances observe(const sim::World& w, const sim::Pose2d& robot,
                                           double t_s) = 0;
  // The depth readings of the last observe() (empty before the first): band columns and
  // box depths in full-resolution left-image columns, Z from the left eye, as
  // OccupancyGrid::add_readings() takes them.
  [[nodiscard]] virtual const mapping::CameraReadings& readings() const = 0;
};

// Analytic camera model. The left eye sits mount_forward_m ahead of the axle, looking along
// the heading with the configured HFOV; column u = cx − fx·tan(bearing), bearing CCW.
// Each obstacle becomes one "detection" like a detector box: the column span of its
// robot-level footprints (cylinders: tangent bearings; boxes: corner bearings), clipped to
// the FOV, at its nearest depth Z along the optical axis inside the FOV (front point, or
// the FOV edge ray's hit when the front point is outside). A detection is dropped with
// probability `dropout`; its depth gets Gaussian noise σ_Z = Z²·σ_d/(fx·B). Walls (when
// included) are dense stereo: per sector the nearest wall depth, which for a convex arena
// seen from inside is at one of the sector's two edge columns (6 ray casts per frame).
//
// Readings: every detection that reaches the sectors is a box reading (same span, same
// noisy depth). With band_readings, also the firmware's two stereo bands, emulated: the
// dense band's columns (scale-2 columns; each reads the nearest footprint or wall hit of
// the ray through its centre, 0 when that is beyond the band's range, nearer than its
// largest disparity, left of fx·T/Z with half_occlusion, or dropped) and the near band's
// columns (scale 4) that hold an obstacle within its disparity range.
class AnalyticObservation final : public ObservationSource {
 public:
  AnalyticObservation(const config::RobotParams& robot, const control::StateConfig& state,
                      const AnalyticObsConfig& obs, bool dynamic);
  void reset(const sim::World& w, std::uint64_t seed) override;
  control::SectorDistances observe(const sim::World& w, const sim::Pose2d& robot,
                                   double t_s) override;
  [[nodiscard]] const mapping::CameraReadings& readings() const override { return readings_; }

  struct Detection {
    bool visible = false;
    double u_left_px = 0.0;
    double u_right_px = 0.0;
    double depth_m = 0.0;
  };
  // One footprint as seen from eye (ex, ey) with heading yaw (noise-free, for tests).
  [[nodiscard]] Detection see(const sim::Footprint& f, double ex_m, double ey_m,
                              double yaw_rad) const;
  [[nodiscard]] double fx_px() const { return fx_; }
  // First left-image column with a stereo match at depth Z (fx·T/Z; half-occlusion).
  [[nodiscard]] double matchable_from_px(double depth_m) const;

  // The emulated bands' geometry (from perception::BandConfig and near_band_config()).
  struct BandModel {
    int scale = 2;             // full-resolution pixels per dense-band column
    int columns = 0;           // image width / scale
    double min_depth_m = 0.0;  // nearest depth the dense band measures (largest disparity)
    double max_range_m = 0.0;  // farther obstacles are not reported (0)
    bool near_band = true;
    int near_scale = 4;
    int near_columns = 0;
    double near_min_depth_m = 0.0;  // the near band's disparity range, as depths
    double near_max_depth_m = 0.0;
  };
  [[nodiscard]] const BandModel& band_model() const { return band_; }

 private:
  void rebuild(const sim::World& w, double t_s);
  void band_readings(const sim::World& w, double ex_m, double ey_m, double yaw_rad);
  config::RobotParams robot_;
  control::StateConfig state_;
  AnalyticObsConfig obs_;
  bool dynamic_;
  double fx_ = 0.0;
  double cx_ = 0.0;
  double half_fov_ = 0.0;
  double tan_half_ = 0.0;
  double sin_half_ = 0.0;
  double cos_half_ = 0.0;
  std::vector<sim::Footprint> footprints_;  // sorted by obstacle id
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  mapping::CameraReadings readings_{};
  // The band emulation: geometry, per-column ray slopes and nearest depths, and a noise
  // stream of its own so that the sectors' stream is untouched by it. A column's N(0, 1)
  // sample comes from a fixed table of them at an index a splitmix64 draw gives:
  // std::normal_distribution took 18 ns a column (3 µs of a frame's 160 columns).
  [[nodiscard]] double band_normal();
  [[nodiscard]] double band_uniform();
  [[nodiscard]] std::uint64_t band_next();
  BandModel band_{};
  std::vector<double> column_slope_;  // left component per unit depth, per band column
  std::vector<double> column_z_m_;
  std::uint64_t band_state_ = 0;
};

}  // namespace parallax::dqn
