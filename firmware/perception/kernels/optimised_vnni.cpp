// AVX-512 VNNI convolution: eight output channels per 256-bit vector, four products summed
// into each int32 lane by one VPDPBUSD. This file alone is compiled with the AVX-512 flags
// (firmware/perception/CMakeLists.txt), and its entry point runs only after the
// dispatcher's __builtin_cpu_supports checks; everything else here has internal linkage and
// it includes only plain-data headers and always_inline helpers, so no AVX-512-encoded copy
// of shared inline code can leak into the portable code.
//
// Why the results equal the reference bytes:
// - VPDPBUSD multiplies unsigned by signed bytes. The patch holds u = x + 128 (x ^ 0x80), and
//   padding holds z_in + 128 (the reference's x - z_in = 0 there), so
//     sum (x - z_in) w = sum u w - (128 + z_in) sum w;
//   the second term, with the bias, is each output channel's start value.
// - VPDPBUSD adds its products without saturation and int32 addition wraps modulo 2^32, so in
//   any order the lane ends at the reference's accumulator, which the loader keeps below 2^31
//   (capacities.hpp); the start value is computed in 64 bits and reduced modulo 2^32.
// - Requantisation is quant.hpp's single 64-bit product and rounding; AVX-512 has the 64-bit
//   arithmetic shift and 64-bit min/max, so it is written as the reference states it.
// - The activation table is a byte permutation over its four 64-byte quarters
//   (vbmi::table_lookup, table_lookup_vbmi.cpp).
#include "firmware/perception/kernels/simd_kernels.hpp"

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && \
    defined(__AVX512VNNI__) && defined(__AVX512VBMI__)

#include <immintrin.h>

// GCC 12's AVX-512 headers build set1 and the masked loads from an explicitly undefined
// vector, which -Wuninitialized reports at every use (GCC bug 105593); the values are defined.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace parallax::perception::simd::vnni {
namespace {

constexpr int kGroup = 4;   // products per int32 lane
constexpr int kPixels = 8;  // output pixels whose patches are built together

// How the K = k·k·cin taps of a window fill the groups of four. Flat: in the weights' order,
// zero padded at the end. Rows (a kernel row of at most four bytes, e.g. 3x3 on one channel):
// each kernel row alone in a group, zero padded, so an interior pixel reads each group as four
// consecutive bytes of one input row.
struct Layout {
  bool rows;
  int row_bytes;  // k · cin
  int k4;         // bytes of one patch
  int groups;
};

Layout layout_of(int k, int cin) {
  const int kk = k * k * cin;
  const bool rows = k * cin <= kGroup && cin % kGroup != 0;
  const int k4 = rows ? k * kGroup : (kk + kGroup - 1) & ~(kGroup - 1);
  return {rows, k * cin, k4, k4 / kGroup};
}

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

std::uint8_t* align_up64(std::uint8_t* p) {
  const auto misalignment = reinterpret_cast<std::uintptr_t>(p) & 63U;
  return p + ((64U - misalignment) & 63U);
}

// The two vector widths: 8 output channels per 256-bit vector, or 16 per 512-bit vector for
// layers whose channels come in sixteens (one VPDPBUSD then does twice the work).
template <int L>
struct Lanes;
template <>
struct Lanes<8> {
  using V = __m256i;
  static V load(const std::uint8_t* p) { return _mm256_load_si256(reinterpret_cast<const V*>(p)); }
  static V load_start(const std::int32_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const V*>(p));
  }
  static V broadcast(std::int32_t x) { return _mm256_set1_epi32(x); }
  static V flip(V x) { return _mm256_xor_si256(x, _mm256_set1_epi8(static_cast<char>(0x80))); }
  static V dot(V acc, V x, V w) { return _mm256_dpbusd_epi32(acc, x, w); }
  static __m256i half(V v, int /*h*/) { return v; }
};
template <>
struct Lanes<16> {
  using V = __m512i;
  static V load(const std::uint8_t* p) { return _mm512_load_si512(p); }
  static V load_start(const std::int32_t* p) { return _mm512_loadu_si512(p); }
  static V broadcast(std::int32_t x) { return _mm512_set1_epi32(x); }
  static V flip(V x) { return _mm512_xor_si512(x, _mm512_set1_epi8(static_cast<char>(0x80))); }
  static V dot(V acc, V x, V w) { return _mm512_dpbusd_epi32(acc, x, w); }
  static __m256i half(V v, int h) {
    return h == 0 ? _mm512_castsi512_si256(v) : _mm512_extracti64x4_epi64(v, 1);
  }
};

// A layer's repacked weights and per-channel constants, written by prepare(): in the call's
// scratch, or once at init in storage the engine keeps (pack(), ConvParams::packed).
template <class Byte, class I32, class I64>
struct PreparedT {
  Byte* weights;  // [vector][group][L channels][4 taps], zero padded
  I32* start;     // [padded_cout]: bias − (128 + z_in) · Σw, modulo 2^32
  I64* multiplier;
  I64* shift;
  I64* half;  // 2^(shift − 1)
};
using Prepared = PreparedT<std::uint8_t, std::int32_t, std::int64_t>;  // being written
using PreparedView = PreparedT<const std::uint8_t, const std::int32_t, const std::int64_t>;

PreparedView view(const Prepared& w) {
  return {w.weights, w.start, w.multiplier, w.shift, w.half};
}

// Byte offsets of the prepared parts from `base`: weights, then the int32 starts, then the
// three int64 arrays, each part 64-byte aligned (vnni_packed_bytes).
struct PreparedOffsets {
  std::size_t weights, start, constants;
};
PreparedOffsets prepared_offsets(std::uintptr_t base, int k4, int padded_cout) {
  auto up = [base](std::size_t off) { return off + ((64U - ((base + off) & 63U)) & 63U); };
  PreparedOffsets o{};
  o.weights = up(0);
  o.start = up(o.weights + sz(k4) * sz(padded_cout));
  o.constants = up(o.start + 4 * sz(padded_cout));
  return o;
}

template <class P, class Byte>
P prepared_at(Byte* base, int k4, int padded_cout) {
  const PreparedOffsets o =
      prepared_offsets(reinterpret_cast<std::uintptr_t>(base), k4, padded_cout);
  P w{};
  w.weights = base + o.weights;
  w.start = reinterpret_cast<decltype(w.start)>(base + o.start);
  w.multiplier = reinterpret_cast<decltype(w.multiplier)>(base + o.constants);
  w.shift = w.multiplier + padded_cout;
  w.half = w.shift + padded_cout;
  return w;
}

// Scratch carved for one conv layer (sizes as in vnni_conv_scratch_bytes): the patches, the
// group offsets, and room for the prepared part when the layer has no packed one.
struct ConvScratch {
  PreparedView w;
  std::uint8_t* patches;  // [kPixels][k4]: u = x + 128
  std::int32_t* offset;   // [groups]: byte offset of each group's taps from the window's corner
};

ConvScratch carve(Scratch s, int k4, int padded_cout, Prepared& own) {
  std::uint8_t* p = align_up64(s.data);
  ConvScratch c{};
  c.patches = p;
  p += sz(kPixels) * sz(k4);  // k4 is a multiple of four: the offsets stay 4-byte aligned
  c.offset = reinterpret_cast<std::int32_t*>(p);
  p += sz(k4);  // one int32 per group of four bytes
  own = prepared_at<Prepared>(p, k4, padded_cout);
  c.w = view(own);
  return c;
}

// Σ w[i] over n int8 weights (|Σ| < 2^31: n · 128 is far below it).
std::int32_t weight_sum(const std::int8_t* w, int n) {
  __m256i acc = _mm256_setzero_si256();
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w + i));
    acc = _mm256_add_epi32(acc, _mm256_madd_epi16(_mm256_cvtepi8_epi16(_mm256_castsi256_si128(v)),
                                                  _mm256_set1_epi16(1)));
    acc = _mm256_add_epi32(acc,
                           _mm256_madd_epi16(_mm256_cvtepi8_epi16(_mm256_extracti128_si256(v, 1)),
                                             _mm256_set1_epi16(1)));
  }
  std::int32_t sum = _mm512_reduce_add_epi32(_mm512_castsi256_si512(acc));
  for (; i < n; ++i)
    sum += w[i];
  return sum;
}

template <int L>
void prepare(const ConvParams& p, int kk, const Layout& l, int cout, int padded_cout,
             const Prepared& s) {
  const int whole = kk / kGroup;  // flat: groups with four real taps
  std::memset(s.weights, 0, sz(l.k4) * sz(padded_cout));
  for (int oc = 0; oc < padded_cout; ++oc) {
    const bool real = oc < cout;
    std::int64_t sum = 0;
    if (real) {
      const std::int8_t* w = p.weights + sz(oc) * sz(kk);
      std::uint8_t* dst =
          s.weights + sz(oc / L) * sz(l.groups) * (L * kGroup) + sz(oc % L) * kGroup;
      if (l.rows) {
        for (int g = 0; g < l.groups; ++g)
          std::memcpy(dst + sz(g) * (L * kGroup), w + sz(g) * sz(l.row_bytes), sz(l.row_bytes));
      } else {
        for (int g = 0; g < whole; ++g)
          std::memcpy(dst + sz(g) * (L * kGroup), w + sz(g) * kGroup, kGroup);
        for (int k = whole * kGroup; k < kk; ++k)
          dst[sz(whole) * (L * kGroup) + sz(k % kGroup)] = static_cast<std::uint8_t>(w[k]);
      }
      sum = weight_sum(w, kk);
    }
    const int t = real ? p.shift[oc] : 1;
    const std::int64_t start = (real ? std::int64_t{load_i32le(p.bias, oc)} : 0) -
                               (128 + std::int64_t{p.input_zero_point}) * sum;
    s.start[oc] = static_cast<std::int32_t>(static_cast<std::uint32_t>(start));
    s.multiplier[oc] = real ? load_i32le(p.multiplier, oc) : 0;
    s.shift[oc] = t;
    s.half[oc] = std::int64_t{1} << (t - 1);
  }
}

__mmask32 first_bytes(int n) {
  return n >= 32 ? ~__mmask32{0} : static_cast<__mmask32>((1U << static_cast<unsigned>(n)) - 1U);
}

// dst[i] = src[i] + 128 as unsigned bytes, n elements (masked loads: never past src + n).
void copy_offset(const std::int8_t* src, int n, std::uint8_t* dst) {
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  for (int i = 0; i < n; i += 32) {
    const __mmask32 m = first_bytes(n - i);
    const __m256i v = _mm256_maskz_loadu_epi8(m, src + i);
    _mm256_mask_storeu_epi8(dst + i, m, _mm256_xor_si256(v, flip));
  }
}

void im2col(const ConvParams& p, ConstTensor8 in, int oy, int ox, const Layout& l,
            std::uint8_t* patch) {
  const int k = p.kernel;
  const int cin = in.channels;
  const auto pad = static_cast<std::uint8_t>(p.input_zero_point + 128);
  const int iy0 = oy * p.stride - p.pad;
  const int ix0 = ox * p.stride - p.pad;
  const bool columns_inside = ix0 >= 0 && ix0 + k <= in.width;
  const int row_gap = l.rows ? kGroup - l.row_bytes : 0;  // zero bytes after each kernel row
  std::uint8_t* d = patch;
  for (int ky = 0; ky < k; ++ky) {
    const int iy = iy0 + ky;
    if (iy < 0 || iy >= in.height) {
      std::memset(d, pad, sz(k) * sz(cin));
    } else if (columns_inside) {  // the k taps of this row are one contiguous run in NHWC
      copy_offset(in.data + (sz(iy) * sz(in.width) + sz(ix0)) * sz(cin), k * cin, d);
    } else {
      const std::int8_t* row = in.data + sz(iy) * sz(in.width) * sz(cin);
      for (int kx = 0; kx < k; ++kx) {
        const int ix = ix0 + kx;
        if (ix < 0 || ix >= in.width) {
          std::memset(d + sz(kx) * sz(cin), pad, sz(cin));
        } else {
          copy_offset(row + sz(ix) * sz(cin), cin, d + sz(kx) * sz(cin));
        }
      }
    }
    d += k * cin;
    if (row_gap > 0) {
      std::memset(d, 0, sz(row_gap));
      d += row_gap;
    }
  }
  std::memset(d, 0, sz(l.k4 - static_cast<int>(d - patch)));  // their weights are zero
}

std::int32_t load_u32(const std::uint8_t* p) {
  std::int32_t v = 0;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Where a tile's pixels read their taps: each pixel's first byte, and the byte offset of
// group g from it (patch: 4g, unsigned already; direct: a tap of the input tensor, int8, so the
// broadcast is offset by 128 as im2col would have done).
struct Source {
  const std::uint8_t* pixel[kPixels];
  const std::int32_t* offset;  // [groups], direct only
};

// acc[i][v]: pixel i's taps against output-channel vector v (L channels), over all groups.
template <int L, int P, int V, bool Direct>
[[gnu::always_inline]] inline void tile(const Source& src, int pixel0, const std::uint8_t* w,
                                        int groups, const std::int32_t* start,
                                        typename Lanes<L>::V (&acc)[P][V]) {
  using Op = Lanes<L>;
  const std::size_t w_stride = sz(groups) * (L * kGroup);
  const std::uint8_t* x[P];
  for (int i = 0; i < P; ++i)
    x[i] = src.pixel[pixel0 + i];
  for (int v = 0; v < V; ++v) {
    const typename Op::V s = Op::load_start(start + v * L);
    for (int i = 0; i < P; ++i)
      acc[i][v] = s;
  }
  for (int g = 0; g < groups; ++g) {
    typename Op::V wv[V];
    for (int v = 0; v < V; ++v)
      wv[v] = Op::load(w + sz(v) * w_stride + sz(g) * (L * kGroup));
    const std::size_t off = Direct ? static_cast<std::size_t>(src.offset[g]) : sz(g) * kGroup;
    for (int i = 0; i < P; ++i) {
      typename Op::V xb = Op::broadcast(load_u32(x[i] + off));
      if constexpr (Direct) xb = Op::flip(xb);
      for (int v = 0; v < V; ++v)
        acc[i][v] = Op::dot(acc[i][v], xb, wv[v]);
    }
  }
}

// Eight accumulators → eight int8 (quant.hpp's requantize), in the low 8 bytes.
__m128i requant8(__m256i acc, const ConvScratch& s, int oc, std::int32_t zero_point) {
  const __m512i prod =
      _mm512_mul_epi32(_mm512_cvtepi32_epi64(acc), _mm512_loadu_si512(s.w.multiplier + oc));
  const __m512i neg = _mm512_srai_epi64(prod, 63);  // −1 where the product is negative
  const __m512i rounded = _mm512_srav_epi64(
      _mm512_add_epi64(_mm512_add_epi64(prod, _mm512_loadu_si512(s.w.half + oc)), neg),
      _mm512_loadu_si512(s.w.shift + oc));
  __m512i q = _mm512_add_epi64(rounded, _mm512_set1_epi64(zero_point));
  q = _mm512_min_epi64(_mm512_max_epi64(q, _mm512_set1_epi64(-128)), _mm512_set1_epi64(127));
  return _mm512_cvtepi64_epi8(q);
}

template <int L, int P, int V, bool Direct>
void tile_and_store(const ConvScratch& s, const Source& src, int groups, int vector0, int pixel0,
                    int pixels, int cout, std::int32_t zero_point, std::int8_t* dst) {
  typename Lanes<L>::V acc[P][V];
  const int oc0 = vector0 * L;
  tile<L, P, V, Direct>(src, pixel0, s.w.weights + sz(vector0) * sz(groups) * (L * kGroup), groups,
                        s.w.start + oc0, acc);
  for (int i = 0; i < P && pixel0 + i < pixels; ++i) {
    std::int8_t* o = dst + sz(pixel0 + i) * sz(cout);
    for (int v = 0; v < V; ++v) {
      for (int h = 0; h < L / 8; ++h) {  // eight channels at a time
        const int oc = oc0 + v * L + h * 8;
        if (oc >= cout) break;
        const int count = cout - oc < 8 ? cout - oc : 8;
        _mm_mask_storeu_epi8(o + oc,
                             static_cast<__mmask16>((1U << static_cast<unsigned>(count)) - 1U),
                             requant8(Lanes<L>::half(acc[i][v], h), s, oc, zero_point));
      }
    }
  }
}

// Up to kPixels consecutive output pixels of one row, every output channel.
template <int L, bool Direct>
void run_pixels(const ConvScratch& s, const Source& src, int groups, int vectors, int pixels,
                int cout, std::int32_t zp, std::int8_t* dst) {
  int v = 0;
  for (; v + 4 <= vectors; v += 4) {
    tile_and_store<L, 4, 4, Direct>(s, src, groups, v, 0, pixels, cout, zp, dst);
    if (pixels > 4) tile_and_store<L, 4, 4, Direct>(s, src, groups, v, 4, pixels, cout, zp, dst);
  }
  for (; v + 2 <= vectors; v += 2)
    tile_and_store<L, kPixels, 2, Direct>(s, src, groups, v, 0, pixels, cout, zp, dst);
  for (; v < vectors; ++v)
    tile_and_store<L, kPixels, 1, Direct>(s, src, groups, v, 0, pixels, cout, zp, dst);
}

template <int L>
void conv2d_lanes(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch,
                  OutputRows rows) {
  const int k = p.kernel;
  const int cin = in.channels;
  const int kk = k * k * cin;
  const Layout l = layout_of(k, cin);
  const int k4 = l.k4;
  const int groups = l.groups;
  const int cout = out.channels;
  const int vectors = (cout + L - 1) / L;
  const int padded_cout = vectors * L;
  Prepared own{};
  ConvScratch s = carve(scratch, k4, padded_cout, own);
  if (p.packed != nullptr) {
    s.w = prepared_at<PreparedView>(p.packed, k4, padded_cout);
  } else {
    prepare<L>(p, kk, l, cout, padded_cout, own);
  }
  // Interior pixels read their taps where they are when every group is four bytes of one input
  // row: always with the rows layout, with the flat one when cin is a multiple of four. Reading
  // in place costs a byte flip per broadcast, and splitting rows into border and interior runs
  // leaves more short tiles: it pays for few output channels and for wide 1x1 layers (measured
  // per layer on the shipped detector), the rest go through im2col.
  const bool direct = l.rows || (cin % kGroup == 0 && (cout <= 16 || (k == 1 && out.width >= 32)));
  int need_cols = k;  // input columns an in-place pixel reads from ix0
  if (direct) {
    for (int g = 0; g < groups; ++g) {
      const int tap = g * kGroup / cin;
      s.offset[g] =
          l.rows ? g * in.width * cin : ((tap / k) * in.width + tap % k) * cin + (g * kGroup) % cin;
    }
    if (l.rows) need_cols = (kGroup + cin - 1) / cin;
  }
  const int ox_lo = (p.pad + p.stride - 1) / p.stride;  // first ox with ix0 >= 0
  const int ox_hi =
      in.width + p.pad - need_cols < 0 ? -1 : (in.width + p.pad - need_cols) / p.stride;
  const std::int32_t zp = p.output_zero_point;
  for (int oy = rows.begin; oy < rows.end; ++oy) {
    const int iy0 = oy * p.stride - p.pad;
    const bool rows_inside = direct && iy0 >= 0 && iy0 + k <= in.height;
    for (int ox = 0; ox < out.width;) {
      const bool inside = rows_inside && ox >= ox_lo && ox <= ox_hi;
      // The run of pixels of the same kind, at most one tile.
      const int run_end = inside ? ox_hi + 1 : (rows_inside && ox < ox_lo ? ox_lo : out.width);
      const int pixels = run_end - ox < kPixels ? run_end - ox : kPixels;
      Source src{};
      if (inside) {
        const std::uint8_t* first = reinterpret_cast<const std::uint8_t*>(
            in.data + (sz(iy0) * sz(in.width) + sz(ox * p.stride - p.pad)) * sz(cin));
        for (int i = 0; i < kPixels; ++i)  // a short tile repeats its last pixel
          src.pixel[i] = first + sz(i < pixels ? i : pixels - 1) * sz(p.stride) * sz(cin);
        src.offset = s.offset;
      } else {
        for (int i = 0; i < kPixels; ++i) {
          src.pixel[i] = s.patches + sz(i) * sz(k4);
          if (i < pixels) im2col(p, in, oy, ox + i, l, s.patches + sz(i) * sz(k4));
        }
        if (pixels < kPixels) {  // the tile's unused rows: computed, never stored
          std::memset(s.patches + sz(pixels) * sz(k4), 0, sz(kPixels - pixels) * sz(k4));
        }
      }
      std::int8_t* dst = out.data + (sz(oy) * sz(out.width) + sz(ox)) * sz(cout);
      if (inside) {
        run_pixels<L, true>(s, src, groups, vectors, pixels, cout, zp, dst);
      } else {
        run_pixels<L, false>(s, src, groups, vectors, pixels, cout, zp, dst);
      }
      if (p.table != nullptr) vbmi::table_lookup(p.table, dst, sz(pixels) * sz(cout), dst);
      ox += pixels;
    }
  }
}

}  // namespace

void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch, OutputRows rows) {
  if (out.channels % 16 == 0) return conv2d_lanes<16>(p, in, out, scratch, rows);
  conv2d_lanes<8>(p, in, out, scratch, rows);
}

void pack(const ConvParams& p, int in_c, int out_c, std::uint8_t* dst) {
  const int kk = p.kernel * p.kernel * in_c;
  const Layout l = layout_of(p.kernel, in_c);
  const int lanes = out_c % 16 == 0 ? 16 : 8;  // as conv2d chooses
  const int padded_cout = (out_c + lanes - 1) / lanes * lanes;
  const Prepared w = prepared_at<Prepared>(dst, l.k4, padded_cout);
  if (lanes == 16) {
    prepare<16>(p, kk, l, out_c, padded_cout, w);
  } else {
    prepare<8>(p, kk, l, out_c, padded_cout, w);
  }
}

}  // namespace parallax::perception::simd::vnni

#endif
