// Census block matcher: the one disparity kernel of parallax_stereo, used for the boxes,
// the coarse lower band and the full-resolution dense map (Cones evaluation).
//
// Per pixel: 7×7 census transform (48 bits), Hamming cost for every candidate disparity
// d in [0, max_disparity_px), cost aggregated over a (2r+1)² box window, optionally
// refined by scanline optimisation (SGM-style, along the row in both directions and down
// the image; streaming, so memory is O(width · disparities), not O(pixels · disparities)).
// Winner-take-all, then checks: texture (mean |∂I/∂x| in the window), uniqueness (no
// candidate more than 1 px away within uniqueness_percent of the best), left-right
// consistency (the right image's best match for the matched pixel points back), and a
// equiangular (V) fit for the sub-pixel disparity. A pixel that fails any check is kNoDisparity.
//
// Rows are streamed: costs are computed once per image row and kept in rings of 2r+1
// rows. All buffers are sized by init() for the largest image; match() never allocates,
// has no exceptions and bounded loops (width × height × disparities).
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception {

inline constexpr int kCensusRadius = 3;  // 7×7 census
inline constexpr int kCensusBits = (2 * kCensusRadius + 1) * (2 * kCensusRadius + 1) - 1;  // 48
inline constexpr int kMaxDisparityCandidates = 128;
inline constexpr int kMaxWindowRadius = 5;

struct MatcherConfig {
  int max_disparity_px = 64;       // candidates 0 .. max_disparity_px − 1
  int window_radius_px = 3;        // aggregation window (2r+1)², 0..kMaxWindowRadius
  int uniqueness_percent = 10;     // runner-up (|Δd| > 1) must cost ≥ best·100/(100−u)
  int lr_tolerance_px = 1;         // left-right check tolerance; < 0 disables the check
  float texture_min_grey = 1.0F;   // mean |I(x+1) − I(x−1)| / 2 in the window, grey levels
  bool search_left_border = true;  // x < max_disparity: search 0..x instead of rejecting
  bool subpixel = true;            // equiangular fit on the aggregated cost
  // Scanline optimisation on top of the box aggregation: 0 = off; otherwise paths along
  // the row (→ and ←) and down the image (↓), with SGM penalties P1 (|Δd| = 1) and P2.
  bool scanline = false;
  int p1 = 8;
  int p2 = 32;
  // x86-64: the AVX2 census and costs when the CPU has AVX2 (equal to the scalar ones);
  // false forces the scalar path (the tests compare the two). aarch64 always uses NEON.
  bool simd = true;
  // ... and with it, the costs with AVX-512's byte popcount, the window sums and the winner
  // selection on AVX-512 vectors where the CPU has AVX512_BITALG (the same results; false: the
  // AVX2 ones, for the tests).
  bool avx512 = true;
};

struct MatchStats {
  int pixels = 0;    // output pixels
  int textured = 0;  // passed the texture check
  int valid = 0;     // have a disparity
};

class CensusMatcher {
 public:
  // Sizes every buffer for images up to max_width_px wide (any height). Allocates; call
  // once at start-up. Returns kBadInput for an unusable configuration.
  StereoStatus init(int max_width_px, const MatcherConfig& config);

  // Disparity of every left-image pixel in `roi` into `out`. The ROI is first clipped to
  // the image; out is relative to the clipped ROI c: out.row(y − c.y0)[x − c.x0]. left and right
  // must have the same size, at most the init width; out must be at least roi-sized. No allocation.
  StereoStatus match(const GreyView& left, const GreyView& right, PixelRect roi,
                     const DisparityView& out, MatchStats* stats = nullptr);

  [[nodiscard]] bool initialised() const { return max_width_px_ > 0; }
  [[nodiscard]] const MatcherConfig& config() const { return cfg_; }
  // Changes the checks (not the sizes): max_disparity_px and window_radius_px must not
  // exceed the init values.
  StereoStatus reconfigure(const MatcherConfig& config);

 private:
  void census_row(const GreyView& img, int y, int xa, int xb, std::uint64_t* out) const;
  void scalar_pixel_costs(int y_img, int pa, int pb, const GreyView& left, const GreyView& right);
  void scalar_window_sums(int xa, int xb, int pa, int pb, std::uint16_t* h_out);
  void set_simd();
  void cost_row(int y_img, int xa, int xb, const GreyView& left, const GreyView& right,
                std::uint16_t* h_out, std::uint16_t* t_out);
  // cost_row's parts: the x86 SIMD census and costs (true when it also did the window sums),
  // the texture sums, and match()'s reset of the sums and its x86 select.
  bool x86_costs(int y_img, int xa, int xb, int pa, int pb, const GreyView& left,
                 const GreyView& right, std::uint16_t* h_out);
  void texture_sums(int y_img, int xa, int xb, const GreyView& left, std::uint16_t* t_out);
  void reset_sums(int xa, int xb);
  void select_row_x86(int x0, int x1, int xb, std::uint32_t tex_min, float* orow, MatchStats& st);
  void scanline_row(int xa, int xb, bool first_row);
  template <typename Cost>
  void select_row(const Cost* cost, int x0, int x1, int xb, std::uint32_t tex_min, float* orow,
                  MatchStats& st) const;

  MatcherConfig cfg_{};
  int max_width_px_ = 0;
  int init_disparities_ = 0;
  int init_radius_ = 0;
  int d_ = 0;                // candidates in use
  int r_ = 0;                // window radius in use
  bool use_avx2_ = false;    // cfg_.simd and the CPU has AVX2
  bool use_avx512_ = false;  // ... and cfg_.avx512 and the CPU has AVX512_BITALG

  std::vector<std::uint64_t> census_l_;  // one row
  std::vector<std::uint64_t> census_r_;
  std::vector<std::uint8_t> census_planes_;  // SIMD paths: left and right census byte planes
  std::vector<std::uint8_t> pixel_cost_;     // width × d (+ 32)
  std::vector<std::uint16_t> h_ring_;        // (2r+1) × width × d, horizontal window sums
  std::vector<std::uint16_t> v_sum_;         // width × d, window sums (the aggregated cost)
  std::vector<std::uint32_t> right_best_;    // AVX2 select: the right image's packed winners
  std::vector<std::uint16_t> tex_ring_;      // (2r+1) × width, horizontal |gradient| sums
  std::vector<std::uint32_t> tex_sum_;       // width
  static constexpr int kGradOffset = kMaxWindowRadius + 1;
  std::vector<std::uint16_t> grad_;  // |I(x+1) − I(x−1)| of one row, columns −kGradOffset ..
  std::vector<std::uint16_t> sgm_prev_;   // width × d, ↓ path costs of the previous row
  std::vector<std::uint16_t> sgm_lr_;     // width × d, → path
  std::vector<std::uint32_t> sgm_total_;  // width × d, sum of paths (the cost WTA sees)
};

}  // namespace parallax::perception
