// The optimised kernels (AVX-512 VNNI convolutions and AVX2 on x86-64, NEON on aarch64) give the
// same bytes as the reference kernels on random tensors of many shapes: odd widths, channel counts
// that are not multiples of 4/8/16/32, strides 1 and 2, padding, windows wider than the image,
// realistic and extreme requantisation parameters (saturation, every shift 1..62),
// misaligned scratch memory. Convolutions are checked on every SIMD set this CPU runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/perception/kernel_path.hpp"
#include "firmware/perception/kernels/optimised_kernels.hpp"
#include "firmware/perception/kernels/reference_kernels.hpp"
#include "firmware/perception/model_writer.hpp"
#include "tests/unit/perception/kernel_test_util.hpp"
#include "tests/unit/perception/test_rng.hpp"

namespace parallax::perception {
namespace {

using testing::i32_le;
using testing::OwnedTensor;
using testing::Rng;

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

void fill(OwnedTensor& t, Rng& rng) {
  for (auto& v : t.data)
    v = rng.int8();
}

std::array<std::int8_t, 256> random_table(Rng& rng) {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t)
    v = rng.int8();
  return t;
}

// Without SIMD the optimised entry points run the reference kernels, so every comparison
// below would compare the reference with itself: report a skip, not a pass.
#define PARALLAX_SKIP_WITHOUT_SIMD()                                                \
  if (!optimised_simd_available())                                                  \
  GTEST_SKIP() << "no AVX2+FMA or NEON on this CPU: the optimised kernels are the " \
                  "reference ones"

// Runs `check` once per SIMD set this CPU runs (the widest first), with kOptimised capped
// at it, and lifts the cap afterwards.
template <class Check>
void for_each_isa(Check check) {
  for (const char* isa : {"avx512vnni", "avx2", "neon"}) {
    if (!cap_optimised_isa(isa)) continue;
    SCOPED_TRACE(isa);
    check();
  }
  ASSERT_TRUE(cap_optimised_isa("best"));
}

TEST(OptimisedKernels, CapSelectsEachPathAndBestRestoresTheWidest) {
  const std::string best = optimised_isa();
  ASSERT_TRUE(cap_optimised_isa("none"));
  EXPECT_STREQ(optimised_isa(), "none");
  EXPECT_FALSE(cap_optimised_isa("sse9"));
  EXPECT_STREQ(optimised_isa(), "none") << "a refused cap must change nothing";
  ASSERT_TRUE(cap_optimised_isa("best"));
  EXPECT_EQ(optimised_isa(), best);
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    ASSERT_TRUE(cap_optimised_isa("avx2"));
    EXPECT_STREQ(optimised_isa(), "avx2");
  }
  EXPECT_FALSE(cap_optimised_isa("neon"));
  ASSERT_TRUE(cap_optimised_isa("best"));
#endif
}

TEST(OptimisedKernels, SimdIsActiveOnTheTargets) {
  RecordProperty("optimised_isa", optimised_isa());
#if defined(__aarch64__)
  EXPECT_STREQ(optimised_isa(), "neon");
#elif defined(__x86_64__)
  if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")))
    GTEST_SKIP() << "this x86-64 CPU has no AVX2+FMA";
  const bool vnni = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                    __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vnni") &&
                    __builtin_cpu_supports("avx512vbmi");
  EXPECT_STREQ(optimised_isa(), vnni ? "avx512vnni" : "avx2");
#endif
}

struct ConvCase {
  int h, w, cin, cout, k, stride, pad;
};

// kTies: power-of-two multipliers with shifts 1..3 above them, so products often land
// exactly on .5 and the tie rule (away from zero, also for negatives) is exercised.
enum class RequantMode { kRealistic, kExtreme, kEveryShift, kTies };

// kFull: any int8 weight (with many weights some are -128: NEON's int16 kernel). kExporter:
// [-127, 127] as the exporter writes them (NEON's int8 SMULL/SADALP kernel).
enum class Weights { kFull, kExporter };

void check_conv(const ConvCase& c, Rng& rng, RequantMode mode, bool with_table,
                Weights weights = Weights::kFull) {
  SCOPED_TRACE(::testing::Message()
               << c.h << "x" << c.w << "x" << c.cin << " -> " << c.cout << " k" << c.k << " s"
               << c.stride << " p" << c.pad << " mode " << static_cast<int>(mode) << " table "
               << with_table << " weights " << static_cast<int>(weights));
  const int oh = (c.h + 2 * c.pad - c.k) / c.stride + 1;
  const int ow = (c.w + 2 * c.pad - c.k) / c.stride + 1;
  OwnedTensor in(c.h, c.w, c.cin);
  fill(in, rng);
  const int kk = c.k * c.k * c.cin;
  std::vector<std::int8_t> w(sz(c.cout) * sz(kk));
  const int w_min = weights == Weights::kExporter ? -127 : -128;
  for (auto& v : w)
    v = static_cast<std::int8_t>(rng.uniform(w_min, 127));
  std::vector<std::int32_t> bias(sz(c.cout));
  std::vector<std::int32_t> mult(sz(c.cout));
  std::vector<std::uint8_t> shift(sz(c.cout));
  for (int oc = 0; oc < c.cout; ++oc) {
    if (mode == RequantMode::kRealistic) {
      // Spread the typical accumulator (~ sqrt(K) * 74 * 74) over about +-80.
      const double real =
          80.0 / (std::sqrt(static_cast<double>(kk)) * 5500.0) * (0.5 + rng.uniform01());
      const FixedMultiplier m = quantize_multiplier(real);
      mult[sz(oc)] = m.multiplier;
      shift[sz(oc)] = static_cast<std::uint8_t>(m.shift);
      bias[sz(oc)] = rng.uniform(-20000, 20000);
    } else if (mode == RequantMode::kTies) {
      const int e = rng.uniform(0, 30);
      mult[sz(oc)] = std::int32_t{1} << e;
      shift[sz(oc)] = static_cast<std::uint8_t>(e + rng.uniform(1, 3) + (kk > 64 ? 6 : 0));
      bias[sz(oc)] = rng.uniform(-300, 300);
    } else {
      mult[sz(oc)] = static_cast<std::int32_t>(rng.next() & 0x7FFFFFFFU);
      shift[sz(oc)] = static_cast<std::uint8_t>(
          mode == RequantMode::kEveryShift ? 1 + oc % 62 : rng.uniform(1, 62));
      bias[sz(oc)] = rng.uniform(-(1 << 30), 1 << 30);
    }
  }
  const auto bias_le = i32_le(bias);
  const auto mult_le = i32_le(mult);
  const auto table = random_table(rng);
  const ConvParams p{c.k,
                     c.stride,
                     c.pad,
                     rng.uniform(-128, 127),
                     rng.uniform(-128, 127),
                     w.data(),
                     bias_le.data(),
                     mult_le.data(),
                     shift.data(),
                     with_table ? table.data() : nullptr};
  OwnedTensor ref(oh, ow, c.cout);
  OwnedTensor opt(oh, ow, c.cout);
  reference::conv2d(p, in.view(), ref.mut());
  // Deliberately misaligned scratch: the kernel must align it itself.
  std::vector<std::uint8_t> scratch(conv_scratch_bytes(c.k, c.cin, c.cout) + 3);
  for_each_isa([&] {
    std::fill(opt.data.begin(), opt.data.end(), std::int8_t{0x55});
    optimised::conv2d(p, in.view(), opt.mut(), {scratch.data() + 3, scratch.size() - 3});
    ASSERT_EQ(ref.data, opt.data);
  });
}

TEST(OptimisedConv, HandPickedShapes) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  const std::vector<ConvCase> cases{
      {1, 1, 1, 1, 1, 1, 0},   {5, 7, 1, 16, 3, 2, 1},   {7, 9, 3, 5, 3, 1, 1},
      {8, 8, 16, 16, 3, 1, 1}, {9, 11, 17, 33, 3, 2, 1}, {6, 5, 31, 7, 1, 1, 0},
      {4, 4, 33, 65, 1, 1, 0}, {13, 3, 8, 12, 5, 1, 2},  {3, 13, 2, 3, 5, 2, 2},
      {2, 2, 5, 4, 3, 1, 1},   {1, 5, 4, 4, 3, 1, 1},    {10, 10, 64, 64, 3, 1, 1},
      {6, 6, 24, 40, 3, 2, 1}, {5, 5, 7, 9, 7, 3, 3},    {7, 7, 15, 17, 3, 2, 0},
      {12, 9, 48, 3, 1, 1, 0}, {4, 6, 64, 64, 1, 1, 0},  {3, 3, 1, 1, 3, 1, 0},
      {11, 11, 1, 8, 3, 2, 1}, {2, 9, 32, 31, 3, 1, 2},
  };
  Rng rng(11);
  for (const ConvCase& c : cases) {
    for (const RequantMode m :
         {RequantMode::kRealistic, RequantMode::kExtreme, RequantMode::kTies}) {
      for (const Weights w : {Weights::kFull, Weights::kExporter}) {
        check_conv(c, rng, m, false, w);
        check_conv(c, rng, m, true, w);
      }
    }
  }
}

TEST(OptimisedConv, RandomShapes) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  Rng rng(12);
  for (int i = 0; i < 120; ++i) {
    ConvCase c{rng.uniform(1, 12),
               rng.uniform(1, 12),
               rng.uniform(1, 40),
               rng.uniform(1, 40),
               std::array<int, 3>{1, 3, 5}[sz(rng.uniform(0, 2))],
               rng.uniform(1, 2),
               0};
    c.pad = rng.uniform(0, c.k - 1);
    if (c.h + 2 * c.pad < c.k || c.w + 2 * c.pad < c.k) c.pad = c.k - 1;
    if (c.h + 2 * c.pad < c.k || c.w + 2 * c.pad < c.k) continue;
    check_conv(c, rng, static_cast<RequantMode>(i % 4), rng.uniform(0, 1) == 1,
               i % 3 == 0 ? Weights::kFull : Weights::kExporter);
  }
}

// Every input and weight at the extremes of the int8 kernel's int16 pair sums (x w + x' w'
// at +-32512 and -32258), the input zero point at both ends (bias folding), 1x1 direct and
// 3x3 im2col shapes; and one weight of -128 in a layer (the int16 kernel must take over).
TEST(OptimisedConv, Int8KernelPairSumExtremesAndMinus128Fallback) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  struct Extreme {
    std::int8_t x, w;
    std::int32_t z_in;
  };
  const std::vector<Extreme> extremes{
      {-128, -127, 127}, {-128, 127, -128}, {127, -127, 127}, {127, 127, -128}, {-128, -127, -128}};
  const std::vector<ConvCase> shapes{{4, 4, 64, 8, 3, 1, 1},
                                     {3, 5, 64, 12, 1, 1, 0},
                                     {5, 3, 16, 5, 1, 1, 0},
                                     {4, 4, 9, 7, 3, 2, 1}};
  for (const ConvCase& c : shapes) {
    for (const Extreme& e : extremes) {
      for (const bool minus128 : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "cin " << c.cin << " k " << c.k << " x " << int{e.x}
                                          << " w " << int{e.w} << " minus128 " << minus128);
        const int oh = (c.h + 2 * c.pad - c.k) / c.stride + 1;
        const int ow = (c.w + 2 * c.pad - c.k) / c.stride + 1;
        OwnedTensor in(c.h, c.w, c.cin, std::vector<std::int8_t>(sz(c.h * c.w * c.cin), e.x));
        std::vector<std::int8_t> w(sz(c.cout * c.k * c.k * c.cin), e.w);
        if (minus128) w[w.size() / 2] = -128;
        std::vector<std::int32_t> bias(sz(c.cout), 1 << 30);
        bias[1] = -(1 << 30);
        std::vector<std::int32_t> mult(sz(c.cout), 0x7FFFFFFF);
        std::vector<std::uint8_t> shift(sz(c.cout));
        for (int oc = 0; oc < c.cout; ++oc)
          shift[sz(oc)] =
              static_cast<std::uint8_t>(std::array<int, 6>{1, 20, 31, 33, 40, 62}[sz(oc % 6)]);
        const auto bias_le = i32_le(bias);
        const auto mult_le = i32_le(mult);
        const ConvParams p{c.k,      c.stride,       c.pad,          e.z_in,       -3,
                           w.data(), bias_le.data(), mult_le.data(), shift.data(), nullptr};
        OwnedTensor ref(oh, ow, c.cout);
        OwnedTensor opt(oh, ow, c.cout);
        reference::conv2d(p, in.view(), ref.mut());
        std::vector<std::uint8_t> scratch(conv_scratch_bytes(c.k, c.cin, c.cout));
        for_each_isa([&] {
          optimised::conv2d(p, in.view(), opt.mut(), {scratch.data(), scratch.size()});
          EXPECT_EQ(ref.data, opt.data);
        });
      }
    }
  }
}

TEST(OptimisedConv, EveryShiftAndExtremeAccumulators) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  Rng rng(13);
  check_conv({3, 5, 37, 62, 3, 1, 1}, rng, RequantMode::kEveryShift, false);
  // Extreme accumulators: inputs at -128 with z_in = 127 (x - z = -255) and weights -128.
  const ConvCase c{4, 4, 64, 8, 3, 1, 1};
  OwnedTensor in(c.h, c.w, c.cin, std::vector<std::int8_t>(16 * 64, -128));
  const std::vector<std::int8_t> w(sz(c.cout) * 9 * 64, -128);
  std::vector<std::int32_t> bias(8, 1 << 30);
  bias[1] = -(1 << 30);
  std::vector<std::int32_t> mult(8, 0x7FFFFFFF);
  std::vector<std::uint8_t> shift{1, 2, 31, 40, 50, 60, 61, 62};
  const auto bias_le = i32_le(bias);
  const auto mult_le = i32_le(mult);
  const ConvParams p{3,      1, 1, 127, -3, w.data(), bias_le.data(), mult_le.data(), shift.data(),
                     nullptr};
  OwnedTensor ref(4, 4, 8);
  OwnedTensor opt(4, 4, 8);
  reference::conv2d(p, in.view(), ref.mut());
  std::vector<std::uint8_t> scratch(conv_scratch_bytes(3, 64, 8));
  for_each_isa([&] {
    optimised::conv2d(p, in.view(), opt.mut(), {scratch.data(), scratch.size()});
    EXPECT_EQ(ref.data, opt.data);
  });
}

TEST(OptimisedMaxPool, RandomShapesStridesAndPadding) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  Rng rng(21);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    const int k = std::array<int, 4>{1, 2, 3, 5}[sz(rng.uniform(0, 3))];
    const int stride = rng.uniform(1, 3) == 3 ? 2 : 1;
    const int pad = rng.uniform(0, k - 1);
    const int h = rng.uniform(1, 20);
    const int w = rng.uniform(1, 20);
    const int c = rng.uniform(1, 70);
    if (h + 2 * pad < k || w + 2 * pad < k) continue;
    SCOPED_TRACE(::testing::Message()
                 << h << "x" << w << "x" << c << " k" << k << " s" << stride << " p" << pad);
    OwnedTensor in(h, w, c);
    fill(in, rng);
    OwnedTensor ref((h + 2 * pad - k) / stride + 1, (w + 2 * pad - k) / stride + 1, c);
    OwnedTensor opt = ref;
    reference::max_pool({k, stride, pad}, in.view(), ref.mut());
    std::vector<std::uint8_t> scratch(max_pool_scratch_bytes(w, c) + 1);
    optimised::max_pool({k, stride, pad}, in.view(), opt.mut(),
                        {scratch.data() + 1, scratch.size() - 1});
    ASSERT_EQ(ref.data, opt.data);
    ++checked;
  }
  EXPECT_GT(checked, 150);
}

TEST(OptimisedAdd, RandomLengthsAndParameters) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  Rng rng(31);
  for (int i = 0; i < 150; ++i) {
    const int h = rng.uniform(1, 9);
    const int w = rng.uniform(1, 9);
    const int c = rng.uniform(1, 37);
    OwnedTensor a(h, w, c);
    OwnedTensor b(h, w, c);
    fill(a, rng);
    fill(b, rng);
    int shift = 1;
    std::array<std::int32_t, 2> m{};
    if (i % 3 == 2) {  // ties: 0.5 * (da + db)
      shift = 31;
      m = {1 << 30, 1 << 30};
    } else if (i % 3 == 0) {
      shift = rng.uniform(1, 62);
      m = {static_cast<std::int32_t>(rng.next() & 0x7FFFFFFFU),
           static_cast<std::int32_t>(rng.next() & 0x7FFFFFFFU)};
    } else {
      m = quantize_multiplier_pair(0.2 + rng.uniform01(), 0.2 + rng.uniform01(), shift);
    }
    const auto table = random_table(rng);
    const AddParams p{rng.uniform(-128, 127),
                      rng.uniform(-128, 127),
                      m[0],
                      m[1],
                      shift,
                      rng.uniform(-128, 127),
                      i % 2 == 0 ? table.data() : nullptr};
    OwnedTensor ref(h, w, c);
    OwnedTensor opt(h, w, c);
    reference::add(p, a.view(), b.view(), ref.mut());
    optimised::add(p, a.view(), b.view(), opt.mut());
    ASSERT_EQ(ref.data, opt.data) << "case " << i;
  }
}

// One concat case: n inputs of random channel counts in [1, max_c] over h × w pixels, each
// either of the output's quantisation (an identity copy) or requantised (a table).
void check_concat_case(Rng& rng, int h, int w, int max_c, int case_index) {
  const int n = rng.uniform(2, static_cast<int>(kMaxLayerInputs));
  std::vector<OwnedTensor> ins;
  ConcatParams p{};
  p.input_count = n;
  p.output_zero_point = rng.uniform(-128, 127);
  int channels = 0;
  for (int k = 0; k < n; ++k) {
    ins.emplace_back(h, w, rng.uniform(1, max_c));
    fill(ins.back(), rng);
    channels += ins.back().channels;
  }
  for (int k = 0; k < n; ++k) {
    p.inputs[k] = ins[sz(k)].view();
    if (rng.uniform(0, 2) == 0) {  // identity: same quantisation as the output
      p.zero_point[k] = p.output_zero_point;
      p.multiplier[k] = 1 << 30;
      p.shift[k] = 30;
    } else {
      const FixedMultiplier m = quantize_multiplier(0.1 + 2.0 * rng.uniform01());
      p.zero_point[k] = rng.uniform(-128, 127);
      p.multiplier[k] = m.multiplier;
      p.shift[k] = m.shift;
    }
  }
  OwnedTensor ref(h, w, channels);
  OwnedTensor opt(h, w, channels);
  reference::concat(p, ref.mut());
  optimised::concat(p, opt.mut());
  ASSERT_EQ(ref.data, opt.data) << "case " << case_index;
}

TEST(OptimisedConcat, IdentityAndRequantisedInputs) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  for_each_isa([] {
    Rng rng(41);
    for (int i = 0; i < 100; ++i)
      check_concat_case(rng, rng.uniform(1, 7), rng.uniform(1, 7), 20, i);
  });
}

// The detector's shapes: whole 64-byte vectors, masked tails, and inputs larger than the
// requantisation's stack buffer (4096 bytes), so that it takes several passes.
TEST(OptimisedConcat, DetectorSizedInputs) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  for_each_isa([] {
    Rng rng(43);
    for (int i = 0; i < 12; ++i)
      check_concat_case(rng, rng.uniform(8, 64), rng.uniform(10, 80), 96, i);
  });
}

// The table_lookup op on contiguous tensors of every length class (< 16, < 64, several
// vectors with a tail), in place and not.
TEST(OptimisedTableLookup, EqualsTheReferenceInPlaceAndNot) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  for_each_isa([] {
    Rng rng(47);
    for (int i = 0; i < 40; ++i) {
      OwnedTensor in(rng.uniform(1, 9), rng.uniform(1, 9), rng.uniform(1, 70));
      fill(in, rng);
      const auto table = random_table(rng);
      OwnedTensor ref(in.height, in.width, in.channels);
      OwnedTensor opt(in.height, in.width, in.channels);
      reference::table_lookup(table.data(), in.view(), ref.mut());
      optimised::table_lookup(table.data(), in.view(), opt.mut());
      ASSERT_EQ(ref.data, opt.data) << "case " << i;
      OwnedTensor inplace = in;
      optimised::table_lookup(table.data(), inplace.view(), inplace.mut());
      ASSERT_EQ(ref.data, inplace.data) << "in place, case " << i;
    }
  });
}

TEST(OptimisedSplitAndUpsample, RandomShapes) {
  PARALLAX_SKIP_WITHOUT_SIMD();
  Rng rng(51);
  for (int i = 0; i < 60; ++i) {
    const int h = rng.uniform(1, 8);
    const int w = rng.uniform(1, 8);
    const int n = rng.uniform(2, static_cast<int>(kMaxLayerOutputs));
    std::vector<int> cs;
    int total = 0;
    for (int k = 0; k < n; ++k)
      total += cs.emplace_back(rng.uniform(1, 17));
    OwnedTensor in(h, w, total);
    fill(in, rng);
    std::vector<OwnedTensor> ref;
    std::vector<OwnedTensor> opt;
    SplitParams pr{};
    SplitParams po{};
    pr.output_count = po.output_count = n;
    for (int k = 0; k < n; ++k) {
      ref.emplace_back(h, w, cs[sz(k)]);
      opt.emplace_back(h, w, cs[sz(k)]);
    }
    for (int k = 0; k < n; ++k) {
      pr.outputs[k] = ref[sz(k)].mut();
      po.outputs[k] = opt[sz(k)].mut();
    }
    reference::split(in.view(), pr);
    optimised::split(in.view(), po);
    for (int k = 0; k < n; ++k)
      ASSERT_EQ(ref[sz(k)].data, opt[sz(k)].data);

    const int f = rng.uniform(2, kMaxUpsampleFactor);
    OwnedTensor ur(h * f, w * f, total);
    OwnedTensor uo(h * f, w * f, total);
    reference::upsample_nearest(f, in.view(), ur.mut());
    optimised::upsample_nearest(f, in.view(), uo.mut());
    ASSERT_EQ(ur.data, uo.data);
  }
}

}  // namespace
}  // namespace parallax::perception
