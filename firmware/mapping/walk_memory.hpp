// People who walk to and fro along a line, remembered after the camera has lost them.
//
// The tracker's constant-velocity forecast sends a person who turns back on straight ahead,
// and the tracker deletes a person max_coast_s after the view last held them. People in a
// room often pace a line (a corridor, between two doors; the simulator's blind walkers do
// exactly that), and then a person seen once is predictable long after. This memory keeps,
// per walking person: the line walked (the principal axis of the tracked positions), the
// stretch of it seen, the ends where the person was seen to turn back, and the pace. A walk
// outlives its track (memory_s), adopts a new track that appears where the walk says the
// person is and near its line, and predicts the person along the line, turning back at the
// ends seen to be ends. An end is seen only when the turn is: a person who turned out of
// view turned somewhere past the stretch seen. predict_span() gives every place the person
// may be wherever such an end is, for a walk at most max_walk_m long; once both ends are
// seen, it is one point.
//
// Frames and units: the odometry frame (the tracker's), metres, seconds. Fixed capacity
// (kMaxWalks walks), members only; no allocation, no exceptions. Single-threaded.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "firmware/mapping/person_tracker.hpp"

namespace parallax::mapping {

inline constexpr std::size_t kMaxWalks = 16;

struct WalkMemoryConfig {
  double memory_s = 20.0;        // a walk unseen for this long is forgotten
  int min_samples = 5;           // seen frames before the line is trusted ...
  double min_extent_m = 0.5;     // ... and a stretch of it at least this long seen ...
  double max_line_ratio = 0.5;   // ... and the positions this close to a line (minor / major sigma)
  double turn_speed_mps = 0.15;  // the speed along the line beyond which a direction counts
  double adopt_radius_m = 0.8;   // a new track this near where a walk's person may be ...
  double adopt_line_m = 0.4;     // ... and this near the walk's line is that person
  double min_speed_mps = 0.3;    // a walk starts from a walking track (Track::walking)
  int turn_frames = 3;           // seen frames the other way in a row that make a turn ...
  // ... and the longest time from the last frame seen going the old way to that turn: a
  // longer one is a turn made out of view, whose end was not seen (turn_frames frames at
  // the tracker's 10 Hz, and a few frames missed).
  double turn_gap_s = 0.6;
  // The time from a turn to its being noticed (turn_frames frames against, once the track's
  // velocity has turned): predict_span also allows a person last seen within this time (at
  // their pace, plus end_noise_m) of the end they walked to to have turned there already.
  // Without it a pacer last seen 0.3 s after an unnoticed turn was forecast 0.55 m off 3 s
  // later (tests/unit/mapping/walk_forecast_test.cpp).
  double turn_noticed_s = 0.6;
  double end_noise_m = 0.15;  // an end seen moves only for a person seen this far past it
  // A walk is trusted once its person was seen to cover this much of its line one way, without
  // a gap longer than turn_gap_s, at least at min_speed_mps on average: a standing person's
  // track wanders with the depth noise over as long a stretch, but not steadily one way.
  double min_run_m = 0.8;
  double pace_gain = 0.2;  // weight of each seen frame in the pace's running mean
  // predict_span: the longest walk it allows for (a corridor's stretch, a room's width).
  double max_walk_m = 4.0;
  int end_hypotheses = 9;  // turning points tried per end not seen (from its extent)
};

struct Walk {
  std::uint32_t track_id = 0;  // the track feeding it (0: none now, the person is remembered)
  int samples = 0;             // seen frames
  // The line: running mean and scatter of the seen positions (Welford), and its direction.
  double mean_x_m = 0.0;
  double mean_y_m = 0.0;
  double sxx_m2 = 0.0;
  double sxy_m2 = 0.0;
  double syy_m2 = 0.0;
  double ux = 1.0;  // unit vector along the line
  double uy = 0.0;
  // The seen stretch: the seen positions farthest each way along the line.
  double lo_x_m = 0.0, lo_y_m = 0.0, hi_x_m = 0.0, hi_y_m = 0.0;
  bool lo_is_end = false;  // the person was seen to turn back there
  bool hi_is_end = false;
  double pace_mps = 0.0;            // speed along the line (end to end, once timed)
  double last_turn_t_s = 0.0;       // when the person was last seen to turn back ...
  int last_turn_end = 0;            // ... and at which end (+1 hi, -1 lo, 0 none yet)
  bool pace_timed = false;          // the pace is an end-to-end time's
  double speed_mps = 0.0;           // running mean of the filtered speed along the line
  int against = 0;                  // seen frames in a row going against `direction`
  int direction = 0;                // +1 towards hi, -1 towards lo, 0 not yet known
  double direction_seen_t_s = 0.0;  // when last seen going `direction`
  double run_from_x_m = 0.0;        // where and when the present run one way began
  double run_from_y_m = 0.0;
  double run_from_t_s = 0.0;
  bool ran = false;       // a run of min_run_m was seen (WalkMemoryConfig::min_run_m)
  double last_x_m = 0.0;  // where the person was last seen ...
  double last_y_m = 0.0;
  double last_seen_t_s = 0.0;  // ... and when
  // Where along the line (m from the mean) a point lies.
  [[nodiscard]] double along_m(double x_m, double y_m) const {
    return (x_m - mean_x_m) * ux + (y_m - mean_y_m) * uy;
  }
  [[nodiscard]] double lo_m() const { return along_m(lo_x_m, lo_y_m); }
  [[nodiscard]] double hi_m() const { return along_m(hi_x_m, hi_y_m); }
};

// Where a walk's person may be at a time: a stretch of its line, from (x0, y0) to (x1, y1)
// (one point when both ends are known). Ends not seen are somewhere past the stretch seen,
// the whole walk at most max_walk_m long.
struct WalkSpan {
  double x0_m = 0.0;
  double y0_m = 0.0;
  double x1_m = 0.0;
  double y1_m = 0.0;
  double unseen_s = 0.0;  // time since the person was last seen
};

struct WalkCounters {
  std::uint32_t started = 0;
  std::uint32_t adopted = 0;    // a new track taken as a remembered walk's person
  std::uint32_t forgotten = 0;  // unseen for memory_s
  std::uint32_t dropped = 0;    // at kMaxWalks: the oldest unfed walk made way (or none could)
  std::uint32_t turns = 0;      // ends seen
  std::uint32_t merged = 0;     // two walks of one line made one
  std::uint32_t bad_input = 0;  // a non-finite time or track state, ignored
};

class WalkMemory {
 public:
  explicit WalkMemory(const WalkMemoryConfig& c = {}) : cfg_(c) {}
  void reset();

  // After the tracker's frame at t_s: feeds each walk from its track, adopts or starts walks
  // for walking tracks without one, and forgets the walks unseen for memory_s.
  void update(const PersonTracker& tracker, double t_s) { update(tracker.tracks(), t_s); }
  // The same from any tracks (ids unique and stable while a track lives).
  void update(std::span<const Track> tracks, double t_s);

  // True when the walk's line is trusted: then `out` is every place along its line where the
  // person may be at t_s, whatever the ends not seen (each turning point up to max_walk_m).
  [[nodiscard]] bool predict_span(const Walk& w, double t_s, WalkSpan& out) const;
  [[nodiscard]] bool trusted(const Walk& w) const;
  // Seen often enough over a long enough stretch to be a walk (trusted or not yet).
  [[nodiscard]] bool walked(const Walk& w) const;

  [[nodiscard]] std::span<const Walk> walks() const { return {walks_.data(), count_}; }
  [[nodiscard]] const WalkCounters& counters() const { return counters_; }

 private:
  void feed(Walk& w, const Track& t, double t_s);
  void follow(Walk& w, double v_along_mps, double x_m, double y_m, double t_s);
  void turned(Walk& w, double t_s);
  // predict_span's stretch as places along the walk's line (m from its mean).
  bool span_along(const Walk& w, double t_s, double& least_m, double& most_m) const;
  void merge_duplicates();
  Walk* adopt(const Track& t, double t_s);
  Walk* start(const Track& t);
  WalkMemoryConfig cfg_;
  std::array<Walk, kMaxWalks> walks_{};
  std::size_t count_ = 0;
  WalkCounters counters_{};
  double last_t_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace parallax::mapping
