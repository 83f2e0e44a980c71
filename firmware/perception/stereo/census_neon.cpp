// NEON census and Hamming costs of the census matcher (census_neon.hpp says why the costs are
// the scalar matcher's). Per 16 pixels the census is 48 compares of 16 bytes, each shifted
// into its plane (acc · 2 − mask: the mask is 0xFF = −1 where the neighbour is darker); per
// pixel and 16 candidates the cost is six XOR + CNT of 16 bytes and five adds, instead of 16
// scalar popcounts (each a round trip through a SIMD register on aarch64).
#include "firmware/perception/stereo/census_neon.hpp"

#if defined(PARALLAX_STEREO_NEON_CENSUS)

#include <arm_neon.h>

#include <algorithm>

#include "firmware/perception/stereo/census_pixel.hpp"

namespace parallax::perception::census_neon {
namespace {

constexpr int kRadius = 3;
constexpr std::uint8_t kOutsideCost = 48;  // kCensusBits: a candidate beyond the image

int clampi(int v, int lo, int hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

struct Rows {
  const std::uint8_t* r[2 * kRadius + 1];
};

// One pixel with clamped columns (census_pixel.hpp).
void census_pixel(const Rows& rows, int x, int w, bool reversed, std::uint8_t* planes,
                  std::size_t stride) {
  census_detail::census_pixel(rows.r, x, w, reversed, planes, stride);
}

// Pixels x .. x + 15, every neighbour inside the image.
void census16(const Rows& rows, int x, int w, bool reversed, std::uint8_t* planes,
              std::size_t stride) {
  const uint8x16_t c = vld1q_u8(rows.r[kRadius] + x);
  uint8x16_t acc[kPlanes];
  for (uint8x16_t& a : acc)
    a = vdupq_n_u8(0);
  int n = 0;
#pragma GCC unroll 7
  for (int dy = 0; dy <= 2 * kRadius; ++dy) {
#pragma GCC unroll 7
    for (int dx = -kRadius; dx <= kRadius; ++dx) {
      if (dy == kRadius && dx == 0) continue;
      const uint8x16_t darker = vcltq_u8(vld1q_u8(rows.r[dy] + x + dx), c);
      uint8x16_t& a = acc[n >> 3];
      a = vsubq_u8(vaddq_u8(a, a), darker);
      ++n;
    }
  }
  for (int j = 0; j < kPlanes; ++j) {
    uint8x16_t v = acc[j];
    std::size_t i = sz(x);
    if (reversed) {
      v = vrev64q_u8(v);
      v = vextq_u8(v, v, 8);
      i = sz(w - 16 - x);
    }
    vst1q_u8(planes + sz(j) * stride + i, v);
  }
}

}  // namespace

void census_planes(const GreyView& img, int y, int xa, int xb, bool reversed, std::uint8_t* planes,
                   std::size_t stride) {
  const int w = img.width_px;
  const int h = img.height_px;
  Rows rows{};
  for (int k = -kRadius; k <= kRadius; ++k)
    rows.r[k + kRadius] = img.row(clampi(y + k, 0, h - 1));
  const int ia = std::max(xa, kRadius);  // vector columns: neighbours need no clamping
  const int ib = std::min(xb, w - 1 - kRadius);
  if (ib - ia + 1 < 16) {
    for (int x = xa; x <= xb; ++x)
      census_pixel(rows, x, w, reversed, planes, stride);
    return;
  }
  for (int x = xa; x < ia; ++x)
    census_pixel(rows, x, w, reversed, planes, stride);
  int x = ia;
  for (; x + 15 <= ib; x += 16)
    census16(rows, x, w, reversed, planes, stride);
  if (x <= ib) census16(rows, ib - 15, w, reversed, planes, stride);  // overlaps, same bytes
  for (x = ib + 1; x <= xb; ++x)
    census_pixel(rows, x, w, reversed, planes, stride);
}

void pixel_costs(const std::uint8_t* left, const std::uint8_t* right_rev, std::size_t stride,
                 int width_px, int pa, int pb, int d, std::uint8_t* cost) {
  for (int x = pa; x <= pb; ++x) {
    uint8x16_t l[kPlanes];
    for (int j = 0; j < kPlanes; ++j)
      l[j] = vld1q_dup_u8(left + sz(j) * stride + sz(x));
    // Right pixel x − k is reversed entry (width − 1 − x) + k: ascending in k.
    const std::uint8_t* r = right_rev + sz(width_px - 1 - x);
    std::uint8_t* out = cost + sz(x) * sz(d);
    for (int k = 0; k < d; k += 16) {
      uint8x16_t sum = vcntq_u8(veorq_u8(l[0], vld1q_u8(r + k)));
      for (int j = 1; j < kPlanes; ++j)
        sum = vaddq_u8(sum, vcntq_u8(veorq_u8(l[j], vld1q_u8(r + sz(j) * stride + sz(k)))));
      vst1q_u8(out + k, sum);
    }
    for (int k = x + 1; k < d; ++k)
      out[k] = kOutsideCost;
  }
}

}  // namespace parallax::perception::census_neon

#endif  // PARALLAX_STEREO_NEON_CENSUS
