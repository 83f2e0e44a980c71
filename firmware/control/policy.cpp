#include "firmware/control/policy.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "firmware/core/crc32.hpp"

namespace parallax::control {
namespace {

constexpr std::array<std::uint8_t, 4> kMagic{'P', 'X', 'P', 'L'};

// Little-endian writer/reader over a span; bounds are checked by the callers (fixed sizes).
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void u16(std::uint16_t v) {
    out_[pos_++] = static_cast<std::uint8_t>(v & 0xFFU);
    out_[pos_++] = static_cast<std::uint8_t>(v >> 8U);
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      out_[pos_++] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
  }
  void f32(float f) {
    std::uint32_t v = 0;
    std::memcpy(&v, &f, sizeof v);
    u32(v);
  }
  void bytes(std::span<const std::uint8_t> b) {
    for (const std::uint8_t x : b)
      out_[pos_++] = x;
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint16_t u16() {
    const auto v = static_cast<std::uint16_t>(in_[pos_] | (in_[pos_ + 1] << 8U));
    pos_ += 2;
    return v;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(in_[pos_++]) << (8 * i);
    return v;
  }
  float f32() {
    const std::uint32_t v = u32();
    float f = 0;
    std::memcpy(&f, &v, sizeof f);
    return f;
  }
  void seek(std::size_t p) { pos_ = p; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

template <typename M>
void write_matrix(Writer& w, const M& m) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      w.f32(m(r, c));
}

template <typename M>
bool read_matrix(Reader& rd, M& m) {
  bool finite = true;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      m(r, c) = rd.f32();
      finite = finite && std::isfinite(m(r, c));
    }
  }
  return finite;
}

// The motion columns a file of n inputs (7 or 12) holds: 0 or 5.
Eigen::Index motion_columns(std::size_t n) {
  return n > kStateSize ? static_cast<Eigen::Index>(n - kStateSize) : 0;
}

// W1 row by row over the n inputs: the paper's seven columns, then the motion columns.
void write_w1(Writer& w, const PolicyWeights& pw, std::size_t n) {
  for (Eigen::Index r = 0; r < pw.w1.rows(); ++r) {
    for (Eigen::Index c = 0; c < pw.w1.cols(); ++c)
      w.f32(pw.w1(r, c));
    for (Eigen::Index c = 0; c < motion_columns(n); ++c)
      w.f32(pw.w1_motion(r, c));
  }
}

bool read_w1(Reader& rd, PolicyWeights& pw, std::size_t n) {
  bool finite = true;
  for (Eigen::Index r = 0; r < pw.w1.rows(); ++r) {
    for (Eigen::Index c = 0; c < pw.w1.cols(); ++c)
      finite = std::isfinite(pw.w1(r, c) = rd.f32()) && finite;
    for (Eigen::Index c = 0; c < motion_columns(n); ++c)
      finite = std::isfinite(pw.w1_motion(r, c) = rd.f32()) && finite;
  }
  return finite;
}

bool close_rel(float a, double b) {
  return std::fabs(static_cast<double>(a) - b) <= 1e-6 * std::max(1.0, std::fabs(b));
}

}  // namespace

const char* to_string(PolicyStatus s) {
  switch (s) {
    case PolicyStatus::kOk:
      return "ok";
    case PolicyStatus::kTooShort:
      return "policy file shorter than its header";
    case PolicyStatus::kBadMagic:
      return "not a policy file (magic is not \"PXPL\")";
    case PolicyStatus::kUnsupportedVersion:
      return "unsupported policy format version (this firmware reads version 2; a version-1 "
             "file does not record its state source: re-export it with parallax-dqn)";
    case PolicyStatus::kBadHeaderSize:
      return "policy header size does not match its input count (124 bytes for 7 inputs, 164 "
             "for 12)";
    case PolicyStatus::kShapeMismatch:
      return "network shape is not 7-32-32-5, or 12-32-32-5 with the motion flag (bit 5)";
    case PolicyStatus::kBadWeightCount:
      return "weight count does not match the shape";
    case PolicyStatus::kSizeMismatch:
      return "policy file size does not match its header";
    case PolicyStatus::kCrcMismatch:
      return "policy file CRC-32 mismatch (corrupt file)";
    case PolicyStatus::kNonFiniteValue:
      return "policy file holds a NaN or infinite value";
    case PolicyStatus::kBadNormalisation:
      return "policy normalisation scale is zero";
    case PolicyStatus::kStateConfigMismatch:
      return "policy was trained with another state normalisation";
    case PolicyStatus::kActionConfigMismatch:
      return "policy was trained with another action table";
    case PolicyStatus::kUnknownFlags:
      return "policy header has unknown flag bits (written by a newer tool)";
    case PolicyStatus::kInconsistentFlags:
      return "policy header flags contradict each other (sector memory and occupancy grid "
             "together, a subgoal or people without the grid, or the motion state without "
             "people)";
    case PolicyStatus::kStateSourceMismatch:
      return "policy was trained with another state source (sector memory, occupancy grid, "
             "subgoal or motion state on/off differs)";
    case PolicyStatus::kShieldMismatch:
      return "policy was trained with another action shield setting (shield on/off differs)";
    case PolicyStatus::kBufferTooSmall:
      return "buffer too small for a policy file";
    case PolicyStatus::kFileOpenFailed:
      return "cannot open the policy file";
    case PolicyStatus::kFileReadFailed:
      return "cannot read the policy file";
    case PolicyStatus::kNotLoaded:
      return "no policy loaded";
  }
  return "unknown policy status";
}

bool policy_flags_consistent(std::uint32_t flags) {
  const bool memory = (flags & kPolicyFlagSectorMemory) != 0;
  const bool grid = (flags & kPolicyFlagOccupancyGrid) != 0;
  const bool subgoal = (flags & kPolicyFlagSubgoal) != 0;
  const bool people = (flags & kPolicyFlagPeople) != 0;
  const bool motion = (flags & kPolicyFlagMotion) != 0;
  return !(memory && grid) && (!subgoal || grid) && (!people || grid) && (!motion || people);
}

PolicyMeta make_policy_meta(const StateConfig& s, const ActionConfig& a, std::uint32_t flags) {
  PolicyMeta m;
  m.flags = flags;
  m.min_range_m = static_cast<float>(s.min_range_m);
  m.max_range_m = static_cast<float>(s.max_range_m);
  m.goal_range_m = static_cast<float>(s.goal_range_m);
  for (std::size_t i = 0; i < kActions; ++i)
    m.angular_rad_s[i] = static_cast<float>(a.angular_rad_s[i]);
  m.v_base_m_s = static_cast<float>(a.v_base_m_s);
  m.min_speed_fraction = static_cast<float>(a.min_speed_fraction);
  m.decision_period_s = static_cast<float>(a.decision_period_s);
  return m;
}

std::size_t serialize_policy(const PolicyWeights& w, const PolicyMeta& m,
                             std::span<std::uint8_t> out) {
  const std::size_t n = m.inputs();
  if (out.size() < policy_file_bytes(n)) return 0;
  Writer wr(out);
  wr.bytes(kMagic);
  wr.u16(kPolicyFormatVersion);
  wr.u16(static_cast<std::uint16_t>(policy_header_bytes(n)));
  wr.u16(static_cast<std::uint16_t>(n));
  wr.u16(static_cast<std::uint16_t>(kHidden1));
  wr.u16(static_cast<std::uint16_t>(kHidden2));
  wr.u16(static_cast<std::uint16_t>(kActions));
  wr.u32(m.flags);
  wr.f32(m.min_range_m);
  wr.f32(m.max_range_m);
  wr.f32(m.goal_range_m);
  for (std::size_t i = 0; i < n; ++i)
    wr.f32(m.input_offset[i]);
  for (std::size_t i = 0; i < n; ++i)
    wr.f32(m.input_scale[i]);
  for (const float v : m.angular_rad_s)
    wr.f32(v);
  wr.f32(m.v_base_m_s);
  wr.f32(m.min_speed_fraction);
  wr.f32(m.decision_period_s);
  wr.u32(static_cast<std::uint32_t>(policy_weight_count(n)));
  write_w1(wr, w, n);
  write_matrix(wr, w.b1);
  write_matrix(wr, w.w2);
  write_matrix(wr, w.b2);
  write_matrix(wr, w.w3);
  write_matrix(wr, w.b3);
  const std::size_t body = wr.pos();
  wr.u32(core::crc32_ieee(out.first(body)));
  return wr.pos();
}

PolicyStatus Policy::load(std::span<const std::uint8_t> bytes) {
  loaded_ = false;
  if (bytes.size() < kPolicyHeaderBytes) return PolicyStatus::kTooShort;
  if (std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) return PolicyStatus::kBadMagic;
  Reader rd(bytes);
  rd.seek(4);
  if (rd.u16() != kPolicyFormatVersion) return PolicyStatus::kUnsupportedVersion;
  const std::uint16_t header_bytes = rd.u16();
  const std::uint16_t n_in = rd.u16();
  const std::uint16_t n_h1 = rd.u16();
  const std::uint16_t n_h2 = rd.u16();
  const std::uint16_t n_out = rd.u16();
  // The sizes follow from the input count (7, or 12 for the motion state); the flags are
  // read once the CRC has vouched for them, and must agree with it.
  const std::size_t n = n_in;
  if ((n != kStateSize && n != kMotionStateSize) || n_h1 != kHidden1 || n_h2 != kHidden2 ||
      n_out != kActions)
    return PolicyStatus::kShapeMismatch;
  if (header_bytes != policy_header_bytes(n)) return PolicyStatus::kBadHeaderSize;
  if (bytes.size() < policy_header_bytes(n)) return PolicyStatus::kTooShort;
  rd.seek(policy_header_bytes(n) - 4);
  if (rd.u32() != policy_weight_count(n)) return PolicyStatus::kBadWeightCount;
  const std::size_t file_bytes = policy_file_bytes(n);
  if (bytes.size() != file_bytes) return PolicyStatus::kSizeMismatch;
  Reader crc_rd(bytes);
  crc_rd.seek(file_bytes - 4);
  if (crc_rd.u32() != core::crc32_ieee(bytes.first(file_bytes - 4)))
    return PolicyStatus::kCrcMismatch;

  PolicyMeta m;
  rd.seek(16);
  m.flags = rd.u32();
  if ((m.flags & ~kPolicyKnownFlags) != 0) return PolicyStatus::kUnknownFlags;
  if (!policy_flags_consistent(m.flags)) return PolicyStatus::kInconsistentFlags;
  if (m.inputs() != n) return PolicyStatus::kShapeMismatch;  // motion flag ⇔ 12 inputs
  m.min_range_m = rd.f32();
  m.max_range_m = rd.f32();
  m.goal_range_m = rd.f32();
  bool finite =
      std::isfinite(m.min_range_m) && std::isfinite(m.max_range_m) && std::isfinite(m.goal_range_m);
  bool scales_ok = true;
  for (std::size_t i = 0; i < n; ++i)
    finite = finite && std::isfinite(m.input_offset[i] = rd.f32());
  for (std::size_t i = 0; i < n; ++i) {
    const float v = rd.f32();
    m.input_scale[i] = v;
    finite = finite && std::isfinite(v);
    scales_ok = scales_ok && v != 0.0F;
  }
  for (float& v : m.angular_rad_s)
    finite = finite && std::isfinite(v = rd.f32());
  m.v_base_m_s = rd.f32();
  m.min_speed_fraction = rd.f32();
  m.decision_period_s = rd.f32();
  finite = finite && std::isfinite(m.v_base_m_s) && std::isfinite(m.min_speed_fraction) &&
           std::isfinite(m.decision_period_s);
  rd.seek(policy_header_bytes(n));
  PolicyWeights w;
  finite = read_w1(rd, w, n) && finite;
  finite = read_matrix(rd, w.b1) && finite;
  finite = read_matrix(rd, w.w2) && finite;
  finite = read_matrix(rd, w.b2) && finite;
  finite = read_matrix(rd, w.w3) && finite;
  finite = read_matrix(rd, w.b3) && finite;
  if (!finite) return PolicyStatus::kNonFiniteValue;
  if (!scales_ok) return PolicyStatus::kBadNormalisation;
  w_ = w;
  meta_ = m;
  loaded_ = true;
  return PolicyStatus::kOk;
}

PolicyStatus Policy::load_file(const char* path, std::span<std::uint8_t> buffer) {
  loaded_ = false;
  if (buffer.size() < kPolicyMaxFileBytes + 1) return PolicyStatus::kBufferTooSmall;
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return PolicyStatus::kFileOpenFailed;
  // One byte more than a valid file, so a longer file is seen as a size mismatch.
  const std::size_t n = std::fread(buffer.data(), 1, kPolicyMaxFileBytes + 1, f);
  const bool err = std::ferror(f) != 0;
  std::fclose(f);
  if (err) return PolicyStatus::kFileReadFailed;
  return load(buffer.first(n));
}

PolicyStatus Policy::check_compatible(const StateConfig& s, const ActionConfig& a) const {
  if (!loaded_) return PolicyStatus::kNotLoaded;
  if (!close_rel(meta_.min_range_m, s.min_range_m) ||
      !close_rel(meta_.max_range_m, s.max_range_m) ||
      !close_rel(meta_.goal_range_m, s.goal_range_m))
    return PolicyStatus::kStateConfigMismatch;
  for (std::size_t i = 0; i < kActions; ++i)
    if (!close_rel(meta_.angular_rad_s[i], a.angular_rad_s[i]))
      return PolicyStatus::kActionConfigMismatch;
  if (!close_rel(meta_.v_base_m_s, a.v_base_m_s) ||
      !close_rel(meta_.min_speed_fraction, a.min_speed_fraction) ||
      !close_rel(meta_.decision_period_s, a.decision_period_s))
    return PolicyStatus::kActionConfigMismatch;
  return PolicyStatus::kOk;
}

PolicyStatus Policy::check_compatible(const StateConfig& s, const ActionConfig& a,
                                      std::uint32_t flags) const {
  const PolicyStatus st = check_compatible(s, a);
  if (st != PolicyStatus::kOk) return st;
  constexpr std::uint32_t kStateSource =
      kPolicyFlagSectorMemory | kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal | kPolicyFlagMotion;
  if (((meta_.flags ^ flags) & kStateSource) != 0) return PolicyStatus::kStateSourceMismatch;
  if (((meta_.flags ^ flags) & kPolicyFlagActionShield) != 0) return PolicyStatus::kShieldMismatch;
  return PolicyStatus::kOk;
}

QValues Policy::q_values(const PolicyState& state) const {
  QValues q{};
  if (!loaded_) return q;
  Eigen::Matrix<float, kStateSize, 1> x;
  for (std::size_t i = 0; i < kStateSize; ++i)
    x(static_cast<Eigen::Index>(i)) = (state[i] - meta_.input_offset[i]) * meta_.input_scale[i];
  // lazyProduct: coefficient-wise fixed-size kernels (no GEMV dispatch, no temporaries).
  Eigen::Matrix<float, kHidden1, 1> h1;
  if (meta_.uses_motion()) {
    Eigen::Matrix<float, kSectors, 1> xm;
    for (std::size_t i = 0; i < kSectors; ++i) {
      const std::size_t k = kStateSize + i;
      xm(static_cast<Eigen::Index>(i)) = (state[k] - meta_.input_offset[k]) * meta_.input_scale[k];
    }
    h1 = (w_.w1.lazyProduct(x) + w_.w1_motion.lazyProduct(xm) + w_.b1).cwiseMax(0.0F);
  } else {
    h1 = (w_.w1.lazyProduct(x) + w_.b1).cwiseMax(0.0F);
  }
  const Eigen::Matrix<float, kHidden2, 1> h2 = (w_.w2.lazyProduct(h1) + w_.b2).cwiseMax(0.0F);
  const Eigen::Matrix<float, kActions, 1> out = w_.w3.lazyProduct(h2) + w_.b3;
  for (std::size_t i = 0; i < kActions; ++i)
    q[i] = out(static_cast<Eigen::Index>(i));
  return q;
}

std::size_t Policy::greedy_action(const PolicyState& state) const {
  if (!loaded_) return kActions / 2;
  const QValues q = q_values(state);
  std::size_t best = 0;
  for (std::size_t i = 1; i < kActions; ++i)
    if (q[i] > q[best]) best = i;
  return best;
}

void Policy::set(const PolicyWeights& w, const PolicyMeta& m) {
  w_ = w;
  meta_ = m;
  loaded_ = true;
}

}  // namespace parallax::control
