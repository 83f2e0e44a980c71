// Observation sources: where the five sector distances of the state come from. The
// environment asks a source for SectorDistances and always builds the 7-value state with
// the firmware's own build_state(), so a source can be swapped without touching training:
//   AnalyticObservation  ground-truth geometry + stereo-like noise and detector dropout (now)
//   (rendered)           renderer → int8 detector → stereo depth → SectorAccumulator: a
//                        later class implementing the same interface, once perception lands.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "firmware/control/state_builder.hpp"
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
class AnalyticObservation final : public ObservationSource {
 public:
  AnalyticObservation(const config::RobotParams& robot, const control::StateConfig& state,
                      const AnalyticObsConfig& obs, bool dynamic);
  void reset(const sim::World& w, std::uint64_t seed) override;
  control::SectorDistances observe(const sim::World& w, const sim::Pose2d& robot,
                                   double t_s) override;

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

 private:
  void rebuild(const sim::World& w, double t_s);
  config::RobotParams robot_;
  control::StateConfig state_;
  AnalyticObsConfig obs_;
  bool dynamic_;
  double fx_ = 0.0;
  double cx_ = 0.0;
  double half_fov_ = 0.0;
  double tan_half_ = 0.0;
  std::vector<sim::Footprint> footprints_;  // sorted by obstacle id
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace parallax::dqn
