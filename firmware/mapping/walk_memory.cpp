#include "firmware/mapping/walk_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace parallax::mapping {
namespace {

bool finite_track(const Track& t) {
  return std::isfinite(t.x_m()) && std::isfinite(t.y_m()) && std::isfinite(t.vx_mps()) &&
         std::isfinite(t.vy_mps());
}

// The scatter's eigenvalues, larger first.
void eigenvalues(const Walk& w, double& major_m2, double& minor_m2) {
  const double half_trace = 0.5 * (w.sxx_m2 + w.syy_m2);
  const double d = std::hypot(0.5 * (w.sxx_m2 - w.syy_m2), w.sxy_m2);
  major_m2 = half_trace + d;
  minor_m2 = std::max(0.0, half_trace - d);
}

// Where along a line a person is who left s going dir (+1 towards hi) and walked d further,
// turning back at lo and hi for ever.
double to_and_fro(double s, int dir, double d, double lo, double hi) {
  const double len = hi - lo;
  if (!(len > 1e-3)) return lo;
  // Unfold the line into a loop of twice its length.
  const double at = std::clamp(s - lo, 0.0, len);
  const double unfolded = std::fmod((dir > 0 ? at : 2.0 * len - at) + d, 2.0 * len);
  return unfolded <= len ? lo + unfolded : lo + 2.0 * len - unfolded;
}

}  // namespace

void WalkMemory::reset() {
  count_ = 0;
  last_t_s_ = -std::numeric_limits<double>::infinity();
}

bool WalkMemory::walked(const Walk& w) const {
  return w.samples >= cfg_.min_samples && w.hi_m() - w.lo_m() >= cfg_.min_extent_m;
}

bool WalkMemory::trusted(const Walk& w) const {
  if (!walked(w) || !w.ran || w.direction == 0 || !(w.pace_mps > 0.0)) return false;
  double major = 0.0;
  double minor = 0.0;
  eigenvalues(w, major, minor);
  return major > 0.0 && std::sqrt(minor / major) <= cfg_.max_line_ratio;
}

bool WalkMemory::span_along(const Walk& w, double t_s, double& least_m, double& most_m) const {
  if (!trusted(w) || !std::isfinite(t_s)) return false;
  const double dt = std::max(0.0, t_s - w.last_seen_t_s);
  const double lo = w.lo_m();
  const double hi = w.hi_m();
  const double s = w.along_m(w.last_x_m, w.last_y_m);
  const double d = w.pace_mps * dt;
  // Each pair of turning points the ends allow: the seen end, or for an end not seen each of
  // end_hypotheses points from the stretch's extent out to a walk max_walk_m long. The
  // person's place is continuous in the turning points, so the span runs from the least to
  // the most of them.
  const double free_m = std::max(0.0, cfg_.max_walk_m - (hi - lo));
  const int n = std::max(2, cfg_.end_hypotheses);
  const int n_lo = w.lo_is_end ? 1 : n;
  const int n_hi = w.hi_is_end ? 1 : n;
  // A person last seen this near the end they walked to may have turned there already: the
  // turn is noticed only turn_frames frames later, after the track's velocity has turned.
  const double may_have_turned_m = w.pace_mps * cfg_.turn_noticed_s + cfg_.end_noise_m;
  least_m = std::numeric_limits<double>::infinity();
  most_m = -least_m;
  for (int i = 0; i < n_lo; ++i) {
    const double e_lo = lo - free_m * i / (n - 1);
    for (int j = 0; j < n_hi; ++j) {
      const double e_hi = hi + free_m * j / (n - 1);
      if (e_hi - e_lo > std::max(cfg_.max_walk_m, hi - lo) + 1e-9) continue;
      const double at = to_and_fro(s, w.direction, d, e_lo, e_hi);
      least_m = std::min(least_m, at);
      most_m = std::max(most_m, at);
      const double to_end_m = w.direction > 0 ? e_hi - s : s - e_lo;
      if (to_end_m <= may_have_turned_m) {  // turned already: coming back from s
        const double back = to_and_fro(s, -w.direction, d, e_lo, e_hi);
        least_m = std::min(least_m, back);
        most_m = std::max(most_m, back);
      }
    }
  }
  return true;
}

bool WalkMemory::predict_span(const Walk& w, double t_s, WalkSpan& out) const {
  double least = 0.0;
  double most = 0.0;
  if (!span_along(w, t_s, least, most)) return false;
  out.x0_m = w.mean_x_m + least * w.ux;
  out.y0_m = w.mean_y_m + least * w.uy;
  out.x1_m = w.mean_x_m + most * w.ux;
  out.y1_m = w.mean_y_m + most * w.uy;
  out.unseen_s = std::max(0.0, t_s - w.last_seen_t_s);
  return true;
}

void WalkMemory::feed(Walk& w, const Track& t, double t_s) {
  const double x = t.x_m();
  const double y = t.y_m();
  if (w.samples == 0) {
    w.mean_x_m = x;
    w.mean_y_m = y;
    const double v = t.speed_mps();
    w.ux = v > 0.0 ? t.vx_mps() / v : 1.0;
    w.uy = v > 0.0 ? t.vy_mps() / v : 0.0;
    w.lo_x_m = w.hi_x_m = x;
    w.lo_y_m = w.hi_y_m = y;
  }
  ++w.samples;
  const double n = w.samples;
  const double dx = x - w.mean_x_m;
  const double dy = y - w.mean_y_m;
  w.mean_x_m += dx / n;
  w.mean_y_m += dy / n;
  w.sxx_m2 += dx * (x - w.mean_x_m);
  w.sxy_m2 += dx * (y - w.mean_y_m);
  w.syy_m2 += dy * (y - w.mean_y_m);
  if (w.samples >= 3) {
    // The principal axis, kept pointing the way it did so that lo and hi keep their sides.
    const double theta = 0.5 * std::atan2(2.0 * w.sxy_m2, w.sxx_m2 - w.syy_m2);
    double ux = std::cos(theta);
    double uy = std::sin(theta);
    if (ux * w.ux + uy * w.uy < 0.0) {
      ux = -ux;
      uy = -uy;
    }
    w.ux = ux;
    w.uy = uy;
  }
  // The stretch seen. Past an end by more than the tracks' noise, the person did not turn
  // there after all; within it, the end stays where the turn was seen (were it moved with
  // each noisy sighting, a person walking on past it would carry the end along).
  const double s = w.along_m(x, y);
  if (s > w.hi_m() && (!w.hi_is_end || s > w.hi_m() + cfg_.end_noise_m)) {
    w.hi_is_end = false;
    w.hi_x_m = x;
    w.hi_y_m = y;
  }
  if (s < w.lo_m() && (!w.lo_is_end || s < w.lo_m() - cfg_.end_noise_m)) {
    w.lo_is_end = false;
    w.lo_x_m = x;
    w.lo_y_m = y;
  }
  follow(w, t.vx_mps() * w.ux + t.vy_mps() * w.uy, x, y, t_s);
  w.last_x_m = x;
  w.last_y_m = y;
  w.last_seen_t_s = t_s;
}

// The way the person goes along the line (v_along_mps: + towards hi): turns, the pace, and
// the run one way that makes the walk trusted.
void WalkMemory::follow(Walk& w, double v_along_mps, double x_m, double y_m, double t_s) {
  if (std::abs(v_along_mps) > cfg_.turn_speed_mps) {
    const int dir = v_along_mps > 0.0 ? 1 : -1;
    w.against = w.direction != 0 && dir != w.direction ? w.against + 1 : 0;
    // A turn is the other way for turn_frames seen frames in a row: one noisy velocity is not.
    if (w.direction == 0 || w.against >= cfg_.turn_frames) {
      if (w.direction != 0) turned(w, t_s);
      w.direction = dir;
      w.against = 0;
      w.run_from_x_m = x_m;
      w.run_from_y_m = y_m;
      w.run_from_t_s = t_s;
    }
    if (dir == w.direction) {
      w.speed_mps = w.speed_mps > 0.0
                        ? w.speed_mps + cfg_.pace_gain * (std::abs(v_along_mps) - w.speed_mps)
                        : std::abs(v_along_mps);
      if (w.against == 0) {
        if (t_s - w.direction_seen_t_s > cfg_.turn_gap_s) {  // a gap: a new run from here
          w.run_from_x_m = x_m;
          w.run_from_y_m = y_m;
          w.run_from_t_s = t_s;
        }
        w.direction_seen_t_s = t_s;
        const double run_m =
            std::abs((x_m - w.run_from_x_m) * w.ux + (y_m - w.run_from_y_m) * w.uy);
        if (run_m >= cfg_.min_run_m && t_s > w.run_from_t_s &&
            run_m / (t_s - w.run_from_t_s) >= cfg_.min_speed_mps)
          w.ran = true;
      }
    }
    if (!w.pace_timed) w.pace_mps = w.speed_mps;
  }
}

void WalkMemory::turned(Walk& w, double t_s) {
  // Seen going the old way until turn_frames before now: the turn was seen, where the
  // stretch seen ends. Otherwise the person turned out of view, somewhere past it: no end
  // is known, and no end-to-end time.
  if (t_s - w.direction_seen_t_s > cfg_.turn_gap_s) {
    w.last_turn_end = 0;
    return;
  }
  (w.direction > 0 ? w.hi_is_end : w.lo_is_end) = true;
  ++counters_.turns;
  // From one end to the other: the pace over the whole stretch, which the filtered velocity
  // (lagging at every turn) gives less well; both turns are seen with the same lag, so it
  // cancels. An end-to-end time far from the filtered speed is a turn that was not one.
  if (w.last_turn_end == -w.direction && t_s > w.last_turn_t_s) {
    const double timed = (w.hi_m() - w.lo_m()) / (t_s - w.last_turn_t_s);
    if (timed > 0.5 * w.speed_mps && timed < 2.0 * w.speed_mps) {
      w.pace_mps = timed;
      w.pace_timed = true;
    }
  }
  w.last_turn_end = w.direction;
  w.last_turn_t_s = t_s;
}

// Two walks of one line (the same person, whose new track was not adopted): the one seen
// less gives way, its live track going to the other.
void WalkMemory::merge_duplicates() {
  const double parallel = std::cos(0.45);
  for (std::size_t i = 0; i < count_; ++i) {
    for (std::size_t j = i + 1; j < count_; ++j) {
      Walk& a = walks_[i];
      Walk& b = walks_[j];
      if (!walked(a) || !walked(b)) continue;
      if (a.track_id != 0 && b.track_id != 0) continue;  // two people at once
      if (std::abs(a.ux * b.ux + a.uy * b.uy) < parallel) continue;
      const double across =
          std::abs(-(b.mean_x_m - a.mean_x_m) * a.uy + (b.mean_y_m - a.mean_y_m) * a.ux);
      if (across > cfg_.adopt_line_m) continue;
      const double b_lo = std::min(a.along_m(b.lo_x_m, b.lo_y_m), a.along_m(b.hi_x_m, b.hi_y_m));
      const double b_hi = std::max(a.along_m(b.lo_x_m, b.lo_y_m), a.along_m(b.hi_x_m, b.hi_y_m));
      if (b_hi < a.lo_m() || b_lo > a.hi_m()) continue;  // end to end on one line: two walks
      Walk& keep = a.samples >= b.samples ? a : b;
      Walk& drop = a.samples >= b.samples ? b : a;
      if (keep.track_id == 0) keep.track_id = drop.track_id;
      drop.samples = -1;  // removed below
      ++counters_.merged;
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    if (walks_[i].samples < 0) continue;
    if (kept != i) walks_[kept] = walks_[i];
    ++kept;
  }
  count_ = kept;
}

Walk* WalkMemory::adopt(const Track& t, double t_s) {
  Walk* best = nullptr;
  double best_d = cfg_.adopt_radius_m;
  for (std::size_t i = 0; i < count_; ++i) {
    Walk& w = walks_[i];
    // Anywhere the walk's person may be (its span: with an end not seen, the person may have
    // turned anywhere past it), not only where the walk's best guess puts them.
    double from = 0.0;
    double to = 0.0;
    if (w.track_id != 0 || !span_along(w, t_s, from, to)) continue;
    const double across = std::abs(-(t.x_m() - w.mean_x_m) * w.uy + (t.y_m() - w.mean_y_m) * w.ux);
    const double along = w.along_m(t.x_m(), t.y_m());
    const double d = std::hypot(along - std::clamp(along, from, to), across);
    if (across <= cfg_.adopt_line_m && d <= best_d) {
      best = &w;
      best_d = d;
    }
  }
  if (best != nullptr) {
    best->track_id = t.id;
    ++counters_.adopted;
  }
  return best;
}

Walk* WalkMemory::start(const Track& t) {
  Walk* w = nullptr;
  if (count_ < walks_.size()) {
    w = &walks_[count_++];
  } else {
    // Full: the walk unfed the longest makes way, if any is unfed.
    for (std::size_t i = 0; i < count_; ++i) {
      Walk& c = walks_[i];
      if (c.track_id == 0 && (w == nullptr || c.last_seen_t_s < w->last_seen_t_s)) w = &c;
    }
    ++counters_.dropped;
    if (w == nullptr) return nullptr;
  }
  *w = Walk{};
  w->track_id = t.id;
  ++counters_.started;
  return w;
}

void WalkMemory::update(std::span<const Track> tracks, double t_s) {
  if (!std::isfinite(t_s)) {
    ++counters_.bad_input;
    return;
  }
  if (t_s < last_t_s_) reset();  // time went back: a new mission
  last_t_s_ = t_s;
  for (std::size_t i = 0; i < count_; ++i) {
    Walk& w = walks_[i];
    if (w.track_id == 0) continue;
    const bool live = std::any_of(tracks.begin(), tracks.end(),
                                  [&](const Track& t) { return t.id == w.track_id; });
    if (!live) w.track_id = 0;
  }
  for (const Track& t : tracks) {
    if (!t.confirmed()) continue;
    if (!finite_track(t)) {
      ++counters_.bad_input;
      continue;
    }
    Walk* w = nullptr;
    for (std::size_t i = 0; i < count_ && w == nullptr; ++i)
      if (walks_[i].track_id == t.id) w = &walks_[i];
    if (w == nullptr) {
      if (!t.seen || !t.walking(cfg_.min_speed_mps)) continue;
      w = adopt(t, t_s);
      if (w == nullptr) w = start(t);
      if (w == nullptr) continue;
    }
    if (t.seen) feed(*w, t, t_s);
  }
  merge_duplicates();
  // Forget the walks unseen for memory_s (keeping the others in order).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Walk& w = walks_[i];
    if (w.track_id == 0 && t_s - w.last_seen_t_s > cfg_.memory_s) {
      ++counters_.forgotten;
      continue;
    }
    if (kept != i) walks_[kept] = w;
    ++kept;
  }
  count_ = kept;
}

}  // namespace parallax::mapping
