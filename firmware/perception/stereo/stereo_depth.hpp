// Stereo depth for the policy: distance of each detected box, a dense
// coarse obstacle band, and the fusion of both into the state builder's sectors.
//
//   BoxDepthEstimator  census matching inside the box's shrunk interior (full resolution,
//                      sub-pixel), robust aggregate = median of the nearest strong cluster
//                      of the disparity histogram, Z = fx·T/d. measure_frame() measures a
//                      frame's boxes nearest first and removes from each box the pixels of
//                      the nearer boxes (box_occlusion.hpp) before aggregating; a box with
//                      too little left is kOccluded instead of getting the occluder's
//                      distance.
//   ObstacleBand       the lower image band (horizon − margin .. bottom) at half (or
//                      quarter) resolution; a pixel counts as an obstacle only if it stands
//                      above the floor plane (the known camera height and pitch give every
//                      row's floor disparity); per image column, the nearest supported
//                      obstacle distance. StereoDepth runs two: the half-resolution band
//                      (Z ≥ 0.43 m with this camera) and a quarter-resolution near band
//                      whose same candidate count reaches twice the disparity (Z ≥ 0.2 m).
//   StereoDepth        rectify + both of the above for one frame, in "objects only" (the
//                      paper) or "fused" mode; accumulate_sectors() feeds the policy.
//
// Distances are Z along the optical axis (what f·T/d measures), in metres. All buffers are
// sized by init(); measure()/compute()/process() do not allocate, throw or loop unbounded.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "firmware/control/state_builder.hpp"
#include "firmware/perception/detections.hpp"
#include "firmware/perception/stereo/box_occlusion.hpp"
#include "firmware/perception/stereo/calibration.hpp"
#include "firmware/perception/stereo/census_matcher.hpp"
#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception {

// ---------------------------------------------------------------------------------------
// Per-box distance.

struct BoxDepthConfig {
  MatcherConfig matcher{};      // full resolution, 64 candidates by default
  float shrink_x = 0.25F;       // fraction of the width cut from each side
  float shrink_top = 0.15F;     // fraction of the height cut from the top
  float shrink_bottom = 0.25F;  // ... and from the bottom (floor contact, shadows)
  int max_roi_width_px = 96;    // interior cropped around its centre to at most this
  int max_roi_height_px = 64;
  int min_box_px = 4;     // boxes narrower or lower than this: kEmptyBox
  int min_valid_px = 12;  // fewer valid disparities: no measurement
  // Of the interior's textured pixels. Where fewer match, the survivors are mostly false:
  // half-occluded pixels at the left image border (their match lies outside the right
  // image). 0.20 gave a lower p95 distance error than 0.10 on held-out rendered frames at
  // the cost of slightly fewer objects measured (parallax-eval-perception; the record is in
  // docs/experiments/perception-eval-2026-12.md).
  float min_valid_fraction = 0.20F;
  float min_texture_fraction = 0.10F;
  float min_disparity_px = 1.0F;       // smaller robust disparity: kOutOfRange (Z > fx·T)
  float cluster_keep_fraction = 0.5F;  // nearest histogram peak at least this × the top peak
  float inlier_halfwidth_px = 1.0F;    // around the chosen peak (or 6 % of d if larger)
  // Occlusion by nearer boxes (measure_frame / measure with occluders): a nearer box,
  // grown by the margin (the census window's foreground fattening reaches window radius
  // + 1 px past a silhouette), claims its pixels with disparity ≥ its own − max(band_px,
  // band_fraction·d) (its pixels, including a slanted face's farther side).
  int occluder_margin_px = 4;
  float occluder_band_fraction = 0.10F;
  float occluder_band_px = 1.0F;
  // Fewer of the interior's valid disparities left than this fraction (or than
  // min_valid_px): kOccluded.
  float min_visible_fraction = 0.40F;
};

struct BoxDepth {
  StereoStatus status = StereoStatus::kNotInitialised;
  float disparity_px = 0.0F;  // robust sub-pixel disparity (valid only when status == kOk)
  float distance_m = 0.0F;    // fx·T / disparity_px
  float spread_px = 0.0F;     // median absolute deviation of the inliers
  PixelRect roi{};            // interior that was matched (left-image pixels)
  int roi_px = 0;
  int textured_px = 0;
  int valid_px = 0;
  int inliers = 0;
  // Occlusion by nearer detected boxes (1 / 0 / 0 when measured without occluders).
  float visible_fraction = 1.0F;  // valid disparities kept / valid disparities matched
  int occluded_px = 0;            // valid disparities removed as a nearer box's
  float occluder_m = 0.0F;        // nearest measured occluder that removed any (0: none); with
                                  // kOccluded a lower bound of this object's distance
  [[nodiscard]] bool ok() const { return status == StereoStatus::kOk; }
  [[nodiscard]] bool occluded() const { return status == StereoStatus::kOccluded; }
  [[nodiscard]] bool partly_occluded() const { return occluded_px > 0; }
};

inline constexpr int kMaxBoxRoiPx = 128 * 96;

class BoxDepthEstimator {
 public:
  StereoStatus init(const StereoCalibration& calibration, const BoxDepthConfig& config = {});
  // Distance of the object in box `d` (left-image pixels) from a rectified pair, alone.
  BoxDepth measure(const GreyView& left, const GreyView& right, const Detection& d);
  // ... without the pixels that the nearer boxes `nearer` claim.
  BoxDepth measure(const GreyView& left, const GreyView& right, const Detection& d,
                   std::span<const Occluder> nearer);
  // Every box of one frame, nearest first (occlusion_order), each without the pixels of
  // the boxes measured before it. out[i] belongs to dets.items[i]; returns the count
  // (min(dets.count, kMaxDetections)).
  std::size_t measure_frame(const GreyView& left, const GreyView& right, const Detections& dets,
                            std::array<BoxDepth, kMaxDetections>& out);
  // measure_frame() in three steps, so that two threads can share the matching, which is
  // nearly all of the work and needs no other box: begin_frame() fixes the order and returns
  // the box count; match_next(worker) claims the next unmatched box (an atomic counter) and
  // matches it with that worker's own matcher into the box's own buffer, false when none is
  // left — call it on worker 0 and, at the same time, on worker 1 until both return false;
  // finish_frame(), after both have stopped (a happens-before edge, e.g. HelperThread::wait),
  // removes the nearer boxes' pixels nearest first and aggregates. The results are
  // measure_frame()'s. The pair must stay unchanged until finish_frame() has returned.
  static constexpr int kMatchWorkers = 2;
  std::size_t begin_frame(const GreyView& left, const GreyView& right, const Detections& dets);
  bool match_next(int worker);
  std::size_t finish_frame(std::array<BoxDepth, kMaxDetections>& out);
  // The disparities of the last measure() (ROI-relative, roi_w × roi_h).
  [[nodiscard]] DisparityView last_disparity() const { return last_; }
  [[nodiscard]] const BoxDepthConfig& config() const { return cfg_; }

 private:
  bool box_roi(const Detection& det, int width_px, int height_px, BoxDepth& r) const;
  // The matching half of measure(): checks, ROI, census matching into `buffer` (a max-ROI
  // float image of `stride` floats per row); false with r.status set when it failed.
  bool match_box(CensusMatcher& matcher, const GreyView& left, const GreyView& right,
                 const Detection& det, float* buffer, std::size_t stride, BoxDepth& r,
                 DisparityView& out) const;
  // The rest: the texture and validity checks, occlusion by `nearer`, the cluster.
  void evaluate(BoxDepth& r, const DisparityView& out, std::span<const Occluder> nearer);
  bool nearest_cluster(const DisparityView& out, BoxDepth& r);

  // One box of the frame being measured in steps (slot = its place in the order).
  struct Slot {
    BoxDepth result;
    DisparityView disparity{};
    bool matched = false;
  };

  StereoCalibration cal_{};
  BoxDepthConfig cfg_{};
  CensusMatcher matcher_;
  CensusMatcher helper_matcher_;  // match_next(1)'s
  cv::Mat slot_disp_;             // kMaxDetections max-ROI images stacked, CV_32F
  std::array<Slot, kMaxDetections> slots_{};
  std::atomic<int> next_slot_{0};
  std::size_t frame_boxes_ = 0;
  const Detections* frame_dets_ = nullptr;
  GreyView frame_left_{}, frame_right_{};
  cv::Mat disp_;                // max ROI, CV_32F
  std::vector<float> samples_;  // kMaxBoxRoiPx
  std::vector<int> histogram_;  // 2 bins per disparity px
  std::array<Occluder, kMaxDetections> occluders_{};
  std::array<std::uint8_t, kMaxDetections> order_{};
  DisparityView last_{};
  bool ready_ = false;
};

// ---------------------------------------------------------------------------------------
// Dense coarse band and floor removal.

inline constexpr int kMaxBandColumns = 256;  // half-resolution columns (images ≤ 512 wide)

struct BandConfig {
  MatcherConfig matcher = [] {
    MatcherConfig m;
    m.max_disparity_px = 33;  // at `scale`: 0..32 half-res ≙ 0..64 px at full resolution
    m.window_radius_px = 2;
    m.texture_min_grey = 1.0F;
    m.uniqueness_percent = 15;
    return m;
  }();
  int scale = 2;  // full-resolution pixels per band pixel (each way): 2 or 4
  // Full-resolution disparities below this are left to another band (0: keep all).
  float min_disparity_px = 0.0F;
  int rows_above_horizon_px = 24;  // full-resolution rows above the horizon included (< 0: the
                                   // band starts that many rows below it)
  float min_height_m = 0.06F;      // a point this far above the floor plane is an obstacle
  float max_height_m = 0.60F;      // ... up to this height (above: cannot be hit)
  // Far floor near the horizon has tiny disparities: a 1 px error there lifts it by
  // centimetres. So a pixel must also be this much nearer than the floor at its row.
  float min_floor_margin_px = 1.5F;  // full-resolution disparity above the floor's
  int min_support_px = 4;            // agreeing obstacle pixels a column needs (at scale)
  // ... and the floor pixels a column needs to vouch for free floor (BandResult::free_to_m):
  // the floor is seen free up to the depth that this many floor pixels reach.
  int min_floor_support_px = 4;
  float support_tolerance = 0.10F;  // ... all within this relative depth of each other
  float max_range_m = 8.0F;         // farther obstacle pixels are ignored
};

// The near band: quarter resolution, so that 35 candidates (0..34) reach 136 px at full
// resolution (Z ≥ fx·T/136 ≈ 0.2 m, the stereo limit), where the half-resolution band stops
// at 64 px (0.43 m). It keeps only what the half band cannot measure (≥ 60 px, Z ≤ 0.46 m),
// and starts 16 rows below the horizon (rounded up the image to a 4-row cell: 13 rows with
// this camera): a near obstacle's lower part (6–22 cm high at 0.46 m) is all below that,
// while the rows around the horizon show far walls, whose periodic texture at quarter
// resolution matched at 18–28 px (0.25–0.37 m) in an empty room.
inline BandConfig near_band_config() {
  BandConfig b;
  b.scale = 4;
  b.rows_above_horizon_px = -16;
  b.matcher.max_disparity_px = 35;
  b.min_disparity_px = 60.0F;
  b.min_support_px = 3;
  return b;
}

struct BandResult {
  StereoStatus status = StereoStatus::kNotInitialised;
  int columns = 0;     // band columns in use (at scale)
  int scale = 2;       // full-resolution pixels per band column
  int top_row_px = 0;  // first full-resolution row of the band
  // Nearest obstacle Z per column, 0 = nothing (or too little support) in that column.
  std::array<float, kMaxBandColumns> nearest_m{};
  // Per column, how far the band saw free floor: the depth that min_floor_support_px of its
  // floor pixels (matched, below the horizon, within min_height_m of the floor plane) reach;
  // 0 when fewer matched. A column that reads no obstacle (nearest_m 0) because its pixels
  // did not match is not free space: a pale post whose texture the census cannot lock on
  // still hides the floor behind it, so its column's floor ends at the post.
  std::array<float, kMaxBandColumns> free_to_m{};
  int obstacle_px = 0;  // band pixels classified as standing above the floor
  int valid_px = 0;
  int band_px = 0;
  // Column c covers full-resolution columns [c·scale, c·scale + scale − 1].
  [[nodiscard]] float column_left_px(int c) const { return static_cast<float>(c * scale); }
  [[nodiscard]] float column_right_px(int c) const {
    return static_cast<float>(c * scale + scale - 1);
  }
};

class ObstacleBand {
 public:
  StereoStatus init(const StereoCalibration& calibration, const BandConfig& config = {});
  StereoStatus compute(const GreyView& left, const GreyView& right, BandResult& out);
  // Floor disparity (full resolution) at full-resolution row v; ≤ 0 above the horizon.
  [[nodiscard]] double floor_disparity_px(double v_px) const;
  // Height above the floor of the point seen at row v_px with depth Z.
  [[nodiscard]] double height_above_floor_m(double v_px, double depth_m) const;
  [[nodiscard]] const cv::Mat& last_disparity() const { return disp_; }  // at cfg.scale
  [[nodiscard]] const cv::Mat& last_obstacle_mask() const { return mask_; }

 private:
  void downscale(const GreyView& left, const GreyView& right);

  StereoCalibration cal_{};
  double cos_pitch_ = 1.0;  // of cal_.mount_pitch_rad
  double sin_pitch_ = 0.0;
  BandConfig cfg_{};
  CensusMatcher matcher_;
  cv::Mat small_l_, small_r_, disp_, mask_;
  std::vector<float> column_z_;  // band rows, per column scratch
  int top_ = 0;
  bool ready_ = false;
};

// ---------------------------------------------------------------------------------------
// One frame.

enum class DepthMode : std::uint8_t {
  kObjectsOnly,  // the paper: sectors from detected boxes only
  kFused,        // sectors: nearer of the detected boxes and the dense band
};

struct StereoDepthConfig {
  BoxDepthConfig box{};
  BandConfig band{};
  BandConfig near_band = near_band_config();
  bool use_near_band = true;  // fused mode only
  DepthMode mode = DepthMode::kFused;
};

struct StereoFrameDepth {
  std::array<BoxDepth, kMaxDetections> boxes{};  // boxes[i] belongs to detections.items[i]
  std::size_t box_count = 0;
  BandResult band{};       // status kNotInitialised in objects-only mode
  BandResult near_band{};  // ... and when the near band is off
  DepthMode mode = DepthMode::kFused;
  StereoStatus status = StereoStatus::kNotInitialised;  // rectification / input status
};

class StereoDepth {
 public:
  StereoStatus init(const StereoCalibration& calibration, const StereoDepthConfig& config = {});
  // Raw pair (calibration-sized) → rectified → per-box distances (measure_frame: nearest
  // first, occluders removed) (+ band in fused mode).
  StereoStatus process(const GreyView& left_raw, const GreyView& right_raw,
                       const Detections& detections, StereoFrameDepth& out);
  // process() in parts, for a pair that is already rectified (FramePipeline rectifies once,
  // before the detector): begin_rectified() first; then measure_boxes() and measure_bands()
  // in either order, or at the same time on two threads: they read only the pair and write
  // disjoint state (the box estimator / the bands) and disjoint fields of `out` (boxes and
  // box_count / band and near_band). The pair must stay unchanged until both are done.
  StereoStatus begin_rectified(const GreyView& left, const GreyView& right, StereoFrameDepth& out);
  void measure_boxes(const Detections& detections, StereoFrameDepth& out);
  // measure_boxes() in BoxDepthEstimator's three steps (begin_frame, match_next on two
  // threads, finish_frame); begin_boxes() returns the box count (0 when out has no pair).
  std::size_t begin_boxes(const Detections& detections, const StereoFrameDepth& out);
  bool match_next_box(int worker) { return boxes_.match_next(worker); }
  void finish_boxes(StereoFrameDepth& out);
  void measure_bands(StereoFrameDepth& out);
  void set_mode(DepthMode m) { cfg_.mode = m; }
  [[nodiscard]] const StereoCalibration& calibration() const { return cal_; }
  [[nodiscard]] GreyView rectified_left() const { return rect_l_; }
  [[nodiscard]] const ObstacleBand& band() const { return band_; }
  [[nodiscard]] const ObstacleBand& near_band() const { return near_band_; }
  [[nodiscard]] const BoxDepthEstimator& box_estimator() const { return boxes_; }
  [[nodiscard]] GreyView rectified_right() const { return rect_r_; }

 private:
  StereoCalibration cal_{};
  StereoDepthConfig cfg_{};
  Rectifier rectifier_;
  BoxDepthEstimator boxes_;
  ObstacleBand band_;
  ObstacleBand near_band_;
  GreyView rect_l_{}, rect_r_{};
  bool ready_ = false;
};

// Adds a frame's distances to the sectors: every ok box over its columns; in fused mode
// also every column of either band with an obstacle. The accumulator keeps the nearest per sector.
// A kOccluded box adds nothing, like any box without a measurement: its occluder is a
// detected box of its own and holds the sector minimum over the columns they share; its
// other columns come from the band in fused mode (and its occluder_m lower bound is left to
// callers that want it).
void accumulate_sectors(const StereoFrameDepth& frame, const Detections& detections,
                        control::SectorAccumulator& sectors);

}  // namespace parallax::perception
