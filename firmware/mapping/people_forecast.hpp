// Where the tracked people will be over the shield's horizon: each walking track of the
// person tracker (Track::walking: confirmed, at least min_speed_mps fast; new and standing
// people are in the grid, which the shield tests anyway) rolled forward under its constant-velocity
// model to every rollout sample time of the action shield, with its position uncertainty turned
// into a wider reach. The shield (mapping::shield_actions with a forecast) then tests each
// sample of each candidate action against the people where they will be at that sample's
// time, not only against the static cells where they were (docs/person-tracker.md,
// "Prediction and the time-indexed shield").
//
// Contact with person i at sample s (time s·horizon/steps from the frame):
//   d_s < reach_i(s)  and  d_s < d_0,i
// where d_s is the distance from the sampled robot centre to person i's predicted centre,
// d_0,i the distance from the robot's start pose to person i's centre now, and
//   reach_i(s) = footprint_radius_m + person_radius_m + margin_m   (the tracker's radius)
//                + min(sigma_scale · σ_i(s), max_inflation_m),
// σ_i(s) the predicted position sigma (square root of the larger eigenvalue). The second
// condition is the grid shield's contact_only_when_closer, per person and in time: an
// action is refused for a person only when it brings the robot nearer to where that person
// will be than the robot is to them now, so a robot a walker is closing on may still
// step aside, and one standing between two people is not frozen by both.
//
// With a walk memory (walk_memory.hpp; LocalMapConfig::remember_walks, off by default) each
// trusted walk is forecast instead of its track, and also once the tracker has let its person
// go: at each sample the stretch of its line where the person may be then
// (WalkMemory::predict_span; one point once both ends are seen), with d_s and d_0 the
// distances to that stretch and the reach without the sigma term (the stretch is the walk's
// uncertainty). A track is a stretch of no length. Walkers who came beside the robot out of
// the 70° view were lost to the constant-velocity forecast
// (docs/experiments/walk-spans-2026-12-25.md); a walk holds them. Why it is off:
// docs/experiments/walk-shield-2026-12-25.md.
//
// Frames and units: the odometry frame (the tracker's), metres, seconds. Fixed capacity
// ((kMaxTracks + kMaxWalks) × kMaxShieldSteps predictions); no allocation, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/action_shield.hpp"
#include "firmware/mapping/person_tracker.hpp"
#include "firmware/mapping/walk_memory.hpp"

namespace parallax::mapping {

struct PeopleForecastConfig {
  double margin_m = 0.05;         // clearance kept beyond robot + person
  double sigma_scale = 1.0;       // reach grows by this many position sigmas ...
  double max_inflation_m = 0.30;  // ... up to this much
  // Tracks farther than this from the robot (m) are left out: they cannot reach it within
  // the horizon (2.5 m/s walking plus the robot's speed, over 1 s, is well inside).
  double max_range_m = 5.0;
  double min_speed_mps = 0.3;  // LocalMapConfig::walking_min_speed_mps (the local map sets it)
};

// Distance (m) from (x, y) to the stretch from (ax, ay) to (bx, by) (a point when they are
// equal), and its square (m²).
[[nodiscard]] double squared_distance_to_stretch_m2(double x, double y, double ax, double ay,
                                                    double bx, double by);
[[nodiscard]] double distance_to_stretch_m(double x, double y, double ax, double ay, double bx,
                                           double by);

// One person's forecast: at each sample the stretch from (x_m, y_m) to (x1_m, y1_m) where the
// person's centre may be (a track's: one point, the two ends equal).
struct PersonForecast {
  std::uint32_t track_id = 0;     // the track forecast, or a walk's track (0: none now)
  bool walk = false;              // a remembered walk's stretch
  double start_distance_m = 0.0;  // d_0: robot start pose to the person now
  std::array<double, control::kMaxShieldSteps + 1> x_m{};  // [s]: predicted centre at sample s
  std::array<double, control::kMaxShieldSteps + 1> y_m{};
  std::array<double, control::kMaxShieldSteps + 1> x1_m{};  // [s]: the stretch's other end
  std::array<double, control::kMaxShieldSteps + 1> y1_m{};
  std::array<double, control::kMaxShieldSteps + 1> reach_m{};  // reach_i(s)
  // Distance (m) from (x, y) to the stretch at sample s, and its square (m²).
  [[nodiscard]] double distance_m(double x, double y, std::size_t s) const;
  [[nodiscard]] double squared_distance_m2(double x, double y, std::size_t s) const;
};

class PeopleForecast {
 public:
  explicit PeopleForecast(const PeopleForecastConfig& c = {}) : cfg_(c) {}

  // Rolls the tracker's live tracks forward to the shield's samples (c.horizon_s over
  // c.rollout_steps) from the tracker's last frame, seen from the robot at `robot`; the
  // reach uses c.footprint_radius_m. With `walks` (fed by the same tracker up to its frame
  // at frame_t_s), also the walks' stretches (the rule in the header comment). A non-finite
  // pose, time or config forecasts nobody.
  void update(const PersonTracker& tracker, const GridPose& robot, const control::ShieldConfig& c,
              const WalkMemory* walks = nullptr, double frame_t_s = 0.0);
  void clear() { count_ = 0; }

  // True when a robot centred at (x_m, y_m) at rollout sample `step` (1-based) touches a
  // forecast person (the rule in the header comment). Steps outside 1..steps: false.
  [[nodiscard]] bool touches(double x_m, double y_m, int step) const;

  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] const PersonForecast& person(std::size_t i) const { return people_[i]; }
  [[nodiscard]] int steps() const { return steps_; }
  [[nodiscard]] const PeopleForecastConfig& config() const { return cfg_; }

 private:
  PeopleForecastConfig cfg_;
  // Walk w's stretches at every sample; false when it has none (then nothing is added).
  bool add_walk(const WalkMemory& walks, const Walk& w, const GridPose& robot, double frame_t_s,
                double dt_s, double reach_m);
  std::array<PersonForecast, kMaxTracks + kMaxWalks> people_{};
  std::size_t count_ = 0;
  int steps_ = 0;
};

}  // namespace parallax::mapping
