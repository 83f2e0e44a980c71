// Dispatcher for the optimised path plus its portable kernels (data movement needs no
// SIMD: memcpy runs; requantisation is a 256-entry table, applied with the SIMD set's byte
// lookups where there is one).
#include "firmware/perception/kernels/optimised_kernels.hpp"

#include <array>
#include <atomic>
#include <cstring>

#include "firmware/perception/kernel_path.hpp"
#include "firmware/perception/kernels/reference_kernels.hpp"
#include "firmware/perception/kernels/simd_kernels.hpp"
#include "firmware/perception/quant.hpp"
#if defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
#include "firmware/perception/kernels/neon_requant.hpp"
#endif

namespace parallax::perception {

namespace {
std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// The widest instruction set kOptimised may use (cap_optimised_isa); relaxed atomics because
// tests set it between invocations, never during one.
enum class Isa : int { kNone = 0, kBaseline = 1, kVnni = 2 };
std::atomic<int> g_isa_cap{static_cast<int>(Isa::kVnni)};

bool capped_below(Isa isa) {
  return g_isa_cap.load(std::memory_order_relaxed) < static_cast<int>(isa);
}

#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
bool cpu_has_avx2() {
  // -mfma is part of the AVX2 file's flags, so require FMA too.
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
// Everything the VNNI file is compiled for (its flags in CMakeLists.txt); libgcc's check also
// asks the OS (XCR0) whether it saves the AVX-512 registers.
bool cpu_has_vnni() {
  static const bool has =
      cpu_has_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vnni") &&
      __builtin_cpu_supports("avx512vbmi");
  return has;
}
bool use_avx2() {
  return cpu_has_avx2() && !capped_below(Isa::kBaseline);
}
bool use_vnni() {
  return cpu_has_vnni() && !capped_below(Isa::kVnni);
}
// Whether conv2d_rows runs the VNNI kernel on p (and so whether pack_conv packs it): its patch
// stores x − z_in + 128 of a padded tap as a byte, so z_in must be int8.
bool vnni_conv(const ConvParams& p) {
  return use_vnni() && p.input_zero_point >= -128 && p.input_zero_point <= 127;
}
#endif
#if defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
bool use_neon() {
  return !capped_below(Isa::kBaseline);
}
#endif
}  // namespace

const char* optimised_isa() {
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  if (use_vnni()) return "avx512vnni";
  return use_avx2() ? "avx2" : "none";
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
  return use_neon() ? "neon" : "none";
#else
  return "none";
#endif
}

bool optimised_simd_available() {
  return std::strcmp(optimised_isa(), "none") != 0;
}

bool cap_optimised_isa(const char* isa) {
  Isa cap = Isa::kNone;
  bool runs = true;
  if (std::strcmp(isa, "best") == 0) {
    cap = Isa::kVnni;
  } else if (std::strcmp(isa, "none") == 0) {
    cap = Isa::kNone;
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  } else if (std::strcmp(isa, "avx2") == 0) {
    cap = Isa::kBaseline;
    runs = cpu_has_avx2();
  } else if (std::strcmp(isa, "avx512vnni") == 0) {
    cap = Isa::kVnni;
    runs = cpu_has_vnni();
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
  } else if (std::strcmp(isa, "neon") == 0) {
    cap = Isa::kBaseline;
#endif
  } else {
    runs = false;
  }
  if (!runs) return false;
  g_isa_cap.store(static_cast<int>(cap), std::memory_order_relaxed);
  return true;
}

namespace optimised {

void conv2d(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch) {
  conv2d_rows(p, in, out, scratch, {0, out.height});
}

void conv2d_rows(const ConvParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch,
                 OutputRows rows) {
  rows.begin = rows.begin < 0 ? 0 : rows.begin;
  rows.end = rows.end > out.height ? out.height : rows.end;
  if (rows.begin >= rows.end) return;
  // Never trust a short scratch: fall back rather than write past it.
  if (scratch.bytes >= conv_scratch_bytes(p.kernel, in.channels, out.channels)) {
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
    if (vnni_conv(p)) return simd::vnni::conv2d(p, in, out, scratch, rows);
    if (use_avx2()) return simd::avx2::conv2d(p, in, out, scratch, rows);
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
    if (use_neon()) return simd::neon::conv2d(p, in, out, scratch, rows);
#endif
  }
  reference::conv2d_rows(p, in, out, rows);
}

std::size_t conv_packed_bytes(const ConvParams& p, int in_c, int out_c) {
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  if (vnni_conv(p)) return vnni_packed_bytes(p.kernel, in_c, out_c);  // only its layout packs
#else
  (void)p;
  (void)in_c;
  (void)out_c;
#endif
  return 0;
}

bool pack_conv(const ConvParams& p, int in_c, int out_c, std::span<std::uint8_t> dst) {
  const std::size_t need = conv_packed_bytes(p, in_c, out_c);
  if (need == 0 || dst.size() < need) return false;
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  simd::vnni::pack(p, in_c, out_c, dst.data());
  return true;
#else
  return false;
#endif
}

void max_pool(const PoolParams& p, ConstTensor8 in, Tensor8 out, Scratch scratch) {
  if (p.stride == 1 && scratch.bytes >= max_pool_scratch_bytes(in.width, in.channels)) {
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
    if (use_avx2()) return simd::avx2::max_pool_s1(p, in, out, scratch);
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
    if (use_neon()) return simd::neon::max_pool_s1(p, in, out, scratch);
#endif
  }
  reference::max_pool(p, in, out);
}

void add(const AddParams& p, ConstTensor8 a, ConstTensor8 b, Tensor8 out) {
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  if (use_avx2()) return simd::avx2::add(p, a, b, out);
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
  if (use_neon()) return simd::neon::add(p, a, b, out);
#endif
  reference::add(p, a, b, out);
}

void upsample_nearest(int factor, ConstTensor8 in, Tensor8 out) {
  const std::size_t c = sz(in.channels);
  const std::size_t out_row = sz(out.width) * c;
  for (int iy = 0; iy < in.height; ++iy) {
    std::int8_t* first = out.data + sz(iy * factor) * out_row;
    const std::int8_t* src = in.data + sz(iy) * sz(in.width) * c;
    for (int ix = 0; ix < in.width; ++ix) {
      for (int f = 0; f < factor; ++f)
        std::memcpy(first + sz(ix * factor + f) * c, src + sz(ix) * c, c);
    }
    for (int f = 1; f < factor; ++f)
      std::memcpy(first + sz(f) * out_row, first, out_row);
  }
}

namespace {
// Each pixel's c channels from src, whose pixels are src_step apart, into dst, whose pixels
// are dst_step apart (concat spreads inputs out, split gathers outputs in): a compile-time
// c lets memcpy become a few moves instead of a library call per pixel.
template <std::size_t C>
void copy_channels(std::int8_t* dst, std::size_t dst_step, const std::int8_t* src,
                   std::size_t src_step, std::size_t pixels) {
  for (std::size_t px = 0; px < pixels; ++px)
    std::memcpy(dst + px * dst_step, src + px * src_step, C);
}

void copy_channels(std::int8_t* dst, std::size_t dst_step, const std::int8_t* src,
                   std::size_t src_step, std::size_t pixels, std::size_t c) {
  switch (c) {
    case 8:
      return copy_channels<8>(dst, dst_step, src, src_step, pixels);
    case 16:
      return copy_channels<16>(dst, dst_step, src, src_step, pixels);
    case 32:
      return copy_channels<32>(dst, dst_step, src, src_step, pixels);
    case 48:
      return copy_channels<48>(dst, dst_step, src, src_step, pixels);
    case 64:
      return copy_channels<64>(dst, dst_step, src, src_step, pixels);
    default:
      for (std::size_t px = 0; px < pixels; ++px)
        std::memcpy(dst + px * dst_step, src + px * src_step, c);
  }
}

// dst[px · out_c + ch] = t[src[px · c + ch] + 128]: one input's requantisation into its
// channels of the output. The SIMD lookups want contiguous bytes, so whole pixels go through
// a stack buffer and are then spread out like an identity input's.
void lookup_channels(const std::int8_t* t, const std::int8_t* src, std::size_t pixels,
                     std::size_t c, std::int8_t* dst, std::size_t out_c) {
  constexpr std::size_t kBufferBytes = 4096;
  bool simd = false;
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  simd = use_vnni();
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
  simd = use_neon();
#endif
  if (simd && c <= kBufferBytes) {
    // Not zeroed: each pass writes the k · c bytes it then reads.
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-member-init)
    alignas(64) std::array<std::int8_t, kBufferBytes> buffer;
    const std::size_t step = kBufferBytes / c;  // pixels per pass, at least one
    for (std::size_t px = 0; px < pixels; px += step) {
      const std::size_t k = pixels - px < step ? pixels - px : step;
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
      simd::vbmi::table_lookup(t, src + px * c, k * c, buffer.data());
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
      std::memcpy(buffer.data(), src + px * c, k * c);
      simd::neon::apply_table_n(t, buffer.data(), k * c);
#endif
      copy_channels(dst + px * out_c, out_c, buffer.data(), c, k, c);
    }
    return;
  }
  for (std::size_t px = 0; px < pixels; ++px) {
    for (std::size_t ch = 0; ch < c; ++ch)
      dst[px * out_c + ch] = apply_table(t, src[px * c + ch]);
  }
}
}  // namespace

void concat(const ConcatParams& p, Tensor8 out) {
  // Requantisation of one int8 input is a function of 256 values: tabulate it with the
  // reference rule, and copy runs outright where the table is the identity.
  std::array<std::array<std::int8_t, 256>, kMaxLayerInputs> lut{};
  std::array<bool, kMaxLayerInputs> identity{};
  for (int i = 0; i < p.input_count; ++i) {
    identity[sz(i)] = true;
    for (int q = -128; q < 128; ++q) {
      const std::int8_t r =
          requantize(q - p.zero_point[i], p.multiplier[i], p.shift[i], p.output_zero_point);
      lut[sz(i)][sz(q + 128)] = r;
      identity[sz(i)] = identity[sz(i)] && r == q;
    }
  }
  const std::size_t pixels = sz(out.height) * sz(out.width);
  const std::size_t out_c = sz(out.channels);
  std::size_t offset = 0;
  for (int i = 0; i < p.input_count; ++i) {
    const std::size_t c = sz(p.inputs[i].channels);
    const std::int8_t* src = p.inputs[i].data;
    std::int8_t* dst = out.data + offset;
    if (identity[sz(i)]) {
      copy_channels(dst, out_c, src, c, pixels, c);
    } else {
      lookup_channels(lut[sz(i)].data(), src, pixels, c, dst, out_c);
    }
    offset += c;
  }
}

void split(ConstTensor8 in, const SplitParams& p) {
  const std::size_t pixels = sz(in.height) * sz(in.width);
  const std::size_t in_c = sz(in.channels);
  std::size_t offset = 0;
  for (int i = 0; i < p.output_count; ++i) {
    const std::size_t c = sz(p.outputs[i].channels);
    copy_channels(p.outputs[i].data, c, in.data + offset, in_c, pixels, c);
    offset += c;
  }
}

void table_lookup(const std::int8_t* table, ConstTensor8 in, Tensor8 out) {
  const std::size_t n = sz(out.height) * sz(out.width) * sz(out.channels);
#if defined(PARALLAX_PERCEPTION_HAVE_AVX2_TU)
  if (use_vnni()) return simd::vbmi::table_lookup(table, in.data, n, out.data);
#elif defined(PARALLAX_PERCEPTION_HAVE_NEON_TU)
  if (use_neon()) {
    if (out.data != in.data) std::memmove(out.data, in.data, n);
    return simd::neon::apply_table_n(table, out.data, n);
  }
#endif
  reference::table_lookup(table, in, out);
}

}  // namespace optimised
}  // namespace parallax::perception
