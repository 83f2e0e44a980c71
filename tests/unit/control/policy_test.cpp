#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "firmware/control/policy.hpp"
#include "firmware/core/crc32.hpp"
#include "firmware/core/heap_monitor.hpp"

namespace parallax::control {
namespace {

PolicyWeights random_weights(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5F, 0.5F);
  PolicyWeights w;
  for (Eigen::Index i = 0; i < w.w1.size(); ++i)
    w.w1.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.w1_motion.size(); ++i)
    w.w1_motion.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.b1.size(); ++i)
    w.b1.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.w2.size(); ++i)
    w.w2.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.b2.size(); ++i)
    w.b2.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.w3.size(); ++i)
    w.w3.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < w.b3.size(); ++i)
    w.b3.data()[i] = u(rng);
  return w;
}

// Straightforward double-precision reference of the MLP.
std::array<double, kActions> reference_q(const PolicyWeights& w, const PolicyMeta& m,
                                         const PolicyState& s) {
  const std::size_t n = m.inputs();
  std::array<double, kMotionStateSize> x{};
  for (std::size_t i = 0; i < n; ++i)
    x[i] = (double{s[i]} - m.input_offset[i]) * m.input_scale[i];
  std::array<double, kHidden1> h1{};
  for (std::size_t o = 0; o < kHidden1; ++o) {
    const auto r = static_cast<Eigen::Index>(o);
    double a = w.b1(r);
    for (std::size_t i = 0; i < n; ++i) {
      const float wi = i < kStateSize ? w.w1(r, static_cast<Eigen::Index>(i))
                                      : w.w1_motion(r, static_cast<Eigen::Index>(i - kStateSize));
      a += double{wi} * x[i];
    }
    h1[o] = std::max(a, 0.0);
  }
  std::array<double, kHidden2> h2{};
  for (std::size_t o = 0; o < kHidden2; ++o) {
    double a = w.b2(static_cast<Eigen::Index>(o));
    for (std::size_t i = 0; i < kHidden1; ++i)
      a += double{w.w2(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(i))} * h1[i];
    h2[o] = std::max(a, 0.0);
  }
  std::array<double, kActions> q{};
  for (std::size_t o = 0; o < kActions; ++o) {
    double a = w.b3(static_cast<Eigen::Index>(o));
    for (std::size_t i = 0; i < kHidden2; ++i)
      a += double{w.w3(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(i))} * h2[i];
    q[o] = a;
  }
  return q;
}

struct Image {
  std::array<std::uint8_t, kPolicyMaxFileBytes + 16> bytes{};
  std::size_t size = 0;
  std::span<std::uint8_t> span() { return {bytes.data(), size}; }
};

Image make_image(std::uint32_t seed, PolicyMeta m = {}) {
  Image im;
  im.size = serialize_policy(random_weights(seed), m, im.bytes);
  return im;
}

void put_u32(std::span<std::uint8_t> b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i)
    b[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void refresh_crc(std::span<std::uint8_t> b) {
  put_u32(b, b.size() - 4, core::crc32_ieee(b.first(b.size() - 4)));
}

TEST(Policy, FileHasDocumentedSizeAndRoundTrips) {
  EXPECT_EQ(kPolicyWeightCount, 1477U);
  EXPECT_EQ(kPolicyFileBytes, 6036U);
  PolicyMeta meta;
  meta.input_offset[6] = 0.25F;
  meta.input_scale[5] = 2.0F;
  Image im = make_image(7, meta);
  ASSERT_EQ(im.size, kPolicyFileBytes);
  Policy p;
  ASSERT_EQ(p.load(im.span()), PolicyStatus::kOk);
  EXPECT_TRUE(p.loaded());
  EXPECT_EQ(p.meta().input_offset[6], 0.25F);
  EXPECT_EQ(p.meta().input_scale[5], 2.0F);
  EXPECT_TRUE(p.weights().w2.isApprox(random_weights(7).w2, 0.0F));
}

TEST(Policy, MatchesDoubleReferenceOn1000RandomStates) {
  PolicyMeta meta;
  meta.input_offset[6] = 0.1F;
  meta.input_scale[0] = 1.5F;
  const PolicyWeights w = random_weights(11);
  Policy p;
  p.set(w, meta);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u01(0.0F, 1.0F);
  std::uniform_real_distribution<float> u11(-1.0F, 1.0F);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    PolicyState s{};
    for (std::size_t i = 0; i < 6; ++i)
      s[i] = u01(rng);
    s[6] = u11(rng);
    const QValues q = p.q_values(s);
    const auto r = reference_q(w, meta, s);
    for (std::size_t a = 0; a < kActions; ++a)
      worst = std::max(worst, std::fabs(q[a] - r[a]));
    std::size_t best = 0;
    for (std::size_t a = 1; a < kActions; ++a)
      if (q[a] > q[best]) best = a;
    EXPECT_EQ(p.greedy_action(s), best);
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(Policy, InferenceAndLoadDoNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  Image im = make_image(5);
  static Policy p;  // ~6 KB: static, as the firmware holds it
  core::HeapRegion region;
  ASSERT_EQ(p.load(im.span()), PolicyStatus::kOk);
  float sum = 0;
  for (int k = 0; k < 100; ++k) {
    const PolicyState s{0.1F * static_cast<float>(k % 10), 0.5F, 0.5F, 0.5F, 0.5F, 0.3F, 0.0F};
    sum += p.q_values(s)[0] + static_cast<float>(p.greedy_action(s));
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(Policy, RefusesCorruptFilesWithClearStatus) {
  Policy p;
  {
    Image im = make_image(1);
    EXPECT_EQ(p.load(im.span().first(100)), PolicyStatus::kTooShort);
  }
  {
    Image im = make_image(1);
    im.bytes[0] = 'X';
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kBadMagic);
    EXPECT_STREQ(to_string(PolicyStatus::kBadMagic), "not a policy file (magic is not \"PXPL\")");
  }
  for (const int version : {1, 3}) {  // 1: the old format without the state source
    Image im = make_image(1);
    im.bytes[4] = static_cast<std::uint8_t>(version);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kUnsupportedVersion) << version;
    EXPECT_FALSE(p.loaded());
  }
  {
    Image im = make_image(1);
    put_u32(im.span(), 16, kPolicyFlagSectorMemory | 0x80U);  // an unknown flag, valid CRC
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kUnknownFlags);
  }
  // Contradicting state sources: memory and grid together, a subgoal or tracked people
  // without the grid.
  for (const std::uint32_t flags :
       {kPolicyFlagSectorMemory | kPolicyFlagOccupancyGrid, kPolicyFlagSubgoal,
        kPolicyFlagSectorMemory | kPolicyFlagSubgoal, kPolicyFlagPeople,
        kPolicyFlagSectorMemory | kPolicyFlagPeople}) {
    Image im = make_image(1);
    put_u32(im.span(), 16, flags);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kInconsistentFlags) << flags;
    EXPECT_FALSE(p.loaded());
  }
  for (const std::uint32_t flags :
       {kPolicyFlagOccupancyGrid, kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal,
        kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal | kPolicyFlagActionShield,
        kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal | kPolicyFlagActionShield |
            kPolicyFlagPeople}) {
    Image im = make_image(1);
    put_u32(im.span(), 16, flags);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kOk) << flags;
    EXPECT_EQ(p.meta().uses_occupancy_grid(), true);
    EXPECT_EQ(p.meta().uses_subgoal(), (flags & kPolicyFlagSubgoal) != 0);
    EXPECT_EQ(p.meta().tracks_people(), (flags & kPolicyFlagPeople) != 0);
  }
  {
    Image im = make_image(1);
    im.bytes[10] = 64;  // hidden1 = 64
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kShapeMismatch);
  }
  {
    Image im = make_image(1);
    put_u32(im.span(), 120, 1000);
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kBadWeightCount);
  }
  {
    Image im = make_image(1);
    EXPECT_EQ(p.load(im.span().first(kPolicyFileBytes - 1)), PolicyStatus::kSizeMismatch);
    im.size = kPolicyFileBytes + 1;
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kSizeMismatch);
  }
  {
    // Every single-bit flip in the body is caught by the CRC (or an earlier check).
    Image im = make_image(1);
    for (std::size_t byte = 0; byte < kPolicyFileBytes; byte += 97) {
      im.bytes[byte] ^= 0x10U;
      EXPECT_NE(p.load(im.span()), PolicyStatus::kOk) << "byte " << byte;
      EXPECT_FALSE(p.loaded());
      im.bytes[byte] ^= 0x10U;
    }
    im.bytes[2000] ^= 1U;
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kCrcMismatch);
  }
  {
    Image im = make_image(1);
    put_u32(im.span(), kPolicyHeaderBytes + 8, 0x7FC00000U);  // a NaN weight, valid CRC
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kNonFiniteValue);
  }
  {
    Image im = make_image(1);
    put_u32(im.span(), 60, 0);  // input_scale[0] = 0, valid CRC
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kBadNormalisation);
  }
  std::array<std::uint8_t, 16> small{};
  EXPECT_EQ(serialize_policy(PolicyWeights{}, PolicyMeta{}, small), 0U);
}

TEST(Policy, HeaderRecordsTheStateSource) {
  EXPECT_EQ(kPolicyFormatVersion, 2U);
  for (std::uint32_t flags = 0; flags < 4; ++flags) {
    Image im = make_image(3, make_policy_meta(StateConfig{}, ActionConfig{}, flags));
    EXPECT_EQ(im.bytes[4], 2U);
    EXPECT_EQ(im.bytes[16], flags);  // flags: bit 0 memory, bit 1 shield
    Policy p;
    ASSERT_EQ(p.load(im.span()), PolicyStatus::kOk);
    EXPECT_EQ(p.meta().uses_sector_memory(), (flags & 1U) != 0);
    EXPECT_EQ(p.meta().uses_action_shield(), (flags & 2U) != 0);
    EXPECT_EQ(p.check_compatible({}, {}, flags), PolicyStatus::kOk);
    EXPECT_EQ(p.check_compatible({}, {}, flags ^ kPolicyFlagSectorMemory),
              PolicyStatus::kStateSourceMismatch);
    EXPECT_EQ(p.check_compatible({}, {}, flags ^ kPolicyFlagActionShield),
              PolicyStatus::kShieldMismatch);
    EXPECT_EQ(p.check_compatible({}, {}), PolicyStatus::kOk);  // ignores the flags
  }
  EXPECT_NE(std::string(to_string(PolicyStatus::kStateSourceMismatch)).find("sector memory"),
            std::string::npos);
  EXPECT_NE(std::string(to_string(PolicyStatus::kUnsupportedVersion)).find("version 2"),
            std::string::npos);
}

TEST(Policy, CompatibilityWithStateAndActionConfig) {
  Policy p;
  EXPECT_EQ(p.check_compatible({}, {}), PolicyStatus::kNotLoaded);
  EXPECT_EQ(p.greedy_action(PolicyState{}), 2U);
  p.set(PolicyWeights{}, make_policy_meta(StateConfig{}, ActionConfig{}));
  EXPECT_EQ(p.check_compatible({}, {}), PolicyStatus::kOk);
  StateConfig s;
  s.max_range_m = 4.0;
  EXPECT_EQ(p.check_compatible(s, {}), PolicyStatus::kStateConfigMismatch);
  ActionConfig a;
  a.angular_rad_s[0] = 1.0;
  EXPECT_EQ(p.check_compatible({}, a), PolicyStatus::kActionConfigMismatch);
}

TEST(Policy, LoadsFromFileThroughCallerBuffer) {
  Image im = make_image(9);
  const std::string path = ::testing::TempDir() + "policy_test.pxpl";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(im.bytes.data(), 1, im.size, f), im.size);
  std::fclose(f);
  static std::array<std::uint8_t, kPolicyMaxFileBytes + 1> buffer{};
  Policy p;
  EXPECT_EQ(p.load_file(path.c_str(), buffer), PolicyStatus::kOk);
  EXPECT_EQ(p.load_file("/nonexistent/x.pxpl", buffer), PolicyStatus::kFileOpenFailed);
  EXPECT_EQ(p.load_file(path.c_str(), std::span<std::uint8_t>(buffer).first(10)),
            PolicyStatus::kBufferTooSmall);
  std::remove(path.c_str());
}

// The motion state's policy: 12 inputs (the closing speeds after the paper's seven), a larger
// header and file, the same checks; it reads the five extra values, a seven-input policy
// never does.
constexpr std::uint32_t kMotionFlags = kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal |
                                       kPolicyFlagActionShield | kPolicyFlagPeople |
                                       kPolicyFlagMotion;

TEST(PolicyMotion, FileHasDocumentedSizeAndMatchesTheReference) {
  EXPECT_EQ(policy_header_bytes(kMotionStateSize), 164U);
  EXPECT_EQ(policy_weight_count(kMotionStateSize), 1637U);
  EXPECT_EQ(kPolicyMaxFileBytes, 6716U);
  PolicyMeta meta = make_policy_meta({}, {}, kMotionFlags);
  meta.input_scale[kStateSize + 1] = 0.5F;
  meta.input_offset[kStateSize + 4] = 0.25F;
  Image im = make_image(21, meta);
  ASSERT_EQ(im.size, kPolicyMaxFileBytes);
  EXPECT_EQ(im.bytes[6], 164U);  // header bytes
  EXPECT_EQ(im.bytes[8], 12U);   // inputs
  Policy p;
  ASSERT_EQ(p.load(im.span()), PolicyStatus::kOk);
  EXPECT_TRUE(p.meta().uses_motion());
  EXPECT_EQ(p.meta().inputs(), kMotionStateSize);
  EXPECT_EQ(p.meta().input_scale[kStateSize + 1], 0.5F);
  EXPECT_EQ(p.check_compatible({}, {}, kMotionFlags), PolicyStatus::kOk);
  EXPECT_EQ(p.check_compatible({}, {}, kMotionFlags & ~kPolicyFlagMotion),
            PolicyStatus::kStateSourceMismatch);
  const PolicyWeights w = random_weights(21);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.0F, 1.0F);
  double worst = 0;
  bool motion_matters = false;
  for (int k = 0; k < 500; ++k) {
    PolicyState s{};
    for (float& v : s)
      v = u(rng);
    const QValues q = p.q_values(s);
    const auto r = reference_q(w, p.meta(), s);
    for (std::size_t a = 0; a < kActions; ++a)
      worst = std::max(worst, std::fabs(q[a] - r[a]));
    PolicyState still = s;
    for (std::size_t i = kStateSize; i < kMotionStateSize; ++i)
      still[i] = 0.0F;
    motion_matters = motion_matters || p.q_values(still) != q;
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_TRUE(motion_matters);
  // A seven-input policy ignores the five extra values.
  Policy seven;
  ASSERT_EQ(seven.load(make_image(21).span()), PolicyStatus::kOk);
  PolicyState a{0.1F, 0.2F, 0.3F, 0.4F, 0.5F, 0.6F, 0.7F};
  PolicyState b = a;
  for (std::size_t i = kStateSize; i < kMotionStateSize; ++i)
    b[i] = 1.0F;
  EXPECT_EQ(seven.q_values(a), seven.q_values(b));
}

TEST(PolicyMotion, RefusesAMotionFlagThatDisagreesWithTheShape) {
  Policy p;
  {
    // The flag on a seven-input file: the shape does not match.
    Image im = make_image(2, make_policy_meta({}, {}, kMotionFlags & ~kPolicyFlagMotion));
    put_u32(im.span(), 16, kMotionFlags);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kShapeMismatch);
  }
  {
    // Twelve inputs without the flag.
    Image im = make_image(2, make_policy_meta({}, {}, kMotionFlags));
    put_u32(im.span(), 16, kMotionFlags & ~kPolicyFlagMotion);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kShapeMismatch);
  }
  {
    // The motion state without tracked people.
    Image im = make_image(2, make_policy_meta({}, {}, kMotionFlags));
    put_u32(im.span(), 16, kMotionFlags & ~kPolicyFlagPeople);
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kInconsistentFlags);
  }
  {
    // A header size that is not the twelve-input one.
    Image im = make_image(2, make_policy_meta({}, {}, kMotionFlags));
    im.bytes[6] = 124;
    refresh_crc(im.span());
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kBadHeaderSize);
  }
  {
    Image im = make_image(2, make_policy_meta({}, {}, kMotionFlags));
    EXPECT_EQ(p.load(im.span().first(kPolicyFileBytes)), PolicyStatus::kSizeMismatch);
    im.bytes[4000] ^= 4U;
    EXPECT_EQ(p.load(im.span()), PolicyStatus::kCrcMismatch);
  }
  EXPECT_FALSE(p.loaded());
  std::array<std::uint8_t, kPolicyFileBytes> seven_sized{};
  EXPECT_EQ(serialize_policy(PolicyWeights{}, make_policy_meta({}, {}, kMotionFlags), seven_sized),
            0U);
}

}  // namespace
}  // namespace parallax::control
