// The frozen DQN policy: a 7 → 32 → 32 → 5 ReLU MLP (paper §2.2), or 12 → 32 → 32 → 5 on
// the motion state (state_builder.hpp), run with fixed-size Eigen (no heap, no exceptions),
// and its versioned file format (.pxpl).
//
// File format, version 2, all fields little-endian; n = inputs (7, or 12 with flag bit 5),
// header_bytes = 68 + 8·n (124 or 164), total = header_bytes + 4·weight count + 4 bytes
// (kPolicyFileBytes = 6036 for n = 7, 6716 for n = 12):
//   off  size  field
//     0     4  magic "PXPL"
//     4     2  u16 version = 2
//     6     2  u16 header_bytes (offset of the weights)
//     8     8  u16 inputs = n, hidden1 = 32, hidden2 = 32, outputs = 5
//    16     4  u32 flags: bit 0 kPolicyFlagSectorMemory = the state's 5 sectors were the
//              SectorMemory's virtual sectors (sector_memory.hpp, default config), not the
//              camera's; bit 1 kPolicyFlagActionShield = the actions were masked by
//              action_shield.hpp (default ShieldConfig) in training and must be in use;
//              bit 2 kPolicyFlagOccupancyGrid = the 5 sectors were read from the rolling
//              occupancy grid (mapping::LocalMap, default config; excludes bit 0), and with
//              bit 1 the shield rolled out against that grid; bit 3 kPolicyFlagSubgoal = the
//              state's goal distance and heading were the grid planner's subgoal's (needs
//              bit 2); bit 4 kPolicyFlagPeople = people were tracked (walking people
//              out of the grid, into the sectors from their tracks, and the shield tested
//              where they would be: mapping::LocalMapConfig::track_people; needs bit 2);
//              bit 5 kPolicyFlagMotion = the motion state: 5 more inputs, the tracked
//              people's closing speed per sector (needs bit 4, and n = 12; n = 7 without);
//              other bits must be 0 (a file with unknown flags, or bits 0 and 2 together,
//              or bit 3 or 4 without bit 2, or bit 5 without bit 4, is refused)
//    20    12  f32 state min_range_m, max_range_m, goal_range_m (StateConfig it was trained on)
//    32    4n  f32 input_offset[n]   network input x' = (state − offset) · scale
//  32+4n   4n  f32 input_scale[n]
//  32+8n   20  f32 action angular_rad_s[5] (ActionConfig it was trained with)
//  52+8n   12  f32 v_base_m_s, min_speed_fraction, decision_period_s
//  64+8n    4  u32 weight count = 32·n + 1253 (1477 for n = 7)
//  68+8n       f32 W1[32][n] b1[32] W2[32][32] b2[32] W3[5][32] b3[5]  (row-major [out][in],
//              PyTorch nn.Linear layout)
//   end−4   4  u32 CRC-32/ISO-HDLC of every byte before it (parallax::core::crc32_ieee)
// Version 1 (the seven-input layout, flags always 0) did not record the state source and is
// refused (kUnsupportedVersion): the consumer could not know which state the policy expects.
// A dueling network is exported folded into this plain form (its head is linear in the
// last hidden layer: Q = V + A − mean(A)), so the firmware needs one network shape only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/control/actions.hpp"
#include "firmware/control/state_builder.hpp"

namespace parallax::control {

inline constexpr std::size_t kHidden1 = 32;
inline constexpr std::size_t kHidden2 = 32;
inline constexpr std::uint16_t kPolicyFormatVersion = 2;
// Header flag bits (offset 16).
inline constexpr std::uint32_t kPolicyFlagSectorMemory = 1U << 0U;
inline constexpr std::uint32_t kPolicyFlagActionShield = 1U << 1U;
inline constexpr std::uint32_t kPolicyFlagOccupancyGrid = 1U << 2U;
inline constexpr std::uint32_t kPolicyFlagSubgoal = 1U << 3U;
inline constexpr std::uint32_t kPolicyFlagPeople = 1U << 4U;
inline constexpr std::uint32_t kPolicyFlagMotion = 1U << 5U;
inline constexpr std::uint32_t kPolicyKnownFlags =
    kPolicyFlagSectorMemory | kPolicyFlagActionShield | kPolicyFlagOccupancyGrid |
    kPolicyFlagSubgoal | kPolicyFlagPeople | kPolicyFlagMotion;

// The network's input count for a file's flags: the motion state's 12, else the paper's 7.
constexpr std::size_t policy_inputs(std::uint32_t flags) {
  return (flags & kPolicyFlagMotion) != 0 ? kMotionStateSize : kStateSize;
}
constexpr std::size_t policy_header_bytes(std::size_t inputs) {
  return 68 + 8 * inputs;
}
constexpr std::size_t policy_weight_count(std::size_t inputs) {
  return kHidden1 * inputs + kHidden1 + kHidden2 * kHidden1 + kHidden2 + kActions * kHidden2 +
         kActions;
}
constexpr std::size_t policy_file_bytes(std::size_t inputs) {
  return policy_header_bytes(inputs) + 4 * policy_weight_count(inputs) + 4;
}
// The seven-input file's sizes (the paper's state), and the largest file (buffers).
inline constexpr std::size_t kPolicyHeaderBytes = policy_header_bytes(kStateSize);
inline constexpr std::size_t kPolicyWeightCount = policy_weight_count(kStateSize);
inline constexpr std::size_t kPolicyFileBytes = policy_file_bytes(kStateSize);
inline constexpr std::size_t kPolicyMaxFileBytes = policy_file_bytes(kMotionStateSize);

enum class PolicyStatus : std::uint8_t {
  kOk,
  kTooShort,
  kBadMagic,
  kUnsupportedVersion,
  kBadHeaderSize,
  kShapeMismatch,
  kBadWeightCount,
  kSizeMismatch,
  kCrcMismatch,
  kNonFiniteValue,
  kBadNormalisation,
  kStateConfigMismatch,
  kActionConfigMismatch,
  kUnknownFlags,
  kInconsistentFlags,
  kStateSourceMismatch,
  kShieldMismatch,
  kBufferTooSmall,
  kFileOpenFailed,
  kFileReadFailed,
  kNotLoaded,
};
const char* to_string(PolicyStatus s);

using QValues = std::array<float, kActions>;

struct PolicyMeta {
  float min_range_m = 0.2F;
  float max_range_m = 5.0F;
  float goal_range_m = 10.0F;
  // The first inputs() values are the file's; the rest are unused.
  std::array<float, kMotionStateSize> input_offset{};
  std::array<float, kMotionStateSize> input_scale{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  std::array<float, kActions> angular_rad_s{1.5F, 0.75F, 0.0F, -0.75F, -1.5F};
  float v_base_m_s = 0.5F;
  float min_speed_fraction = 0.2F;
  float decision_period_s = 0.1F;
  std::uint32_t flags = 0;  // kPolicyFlag* bits
  [[nodiscard]] bool uses_sector_memory() const { return (flags & kPolicyFlagSectorMemory) != 0; }
  [[nodiscard]] bool uses_action_shield() const { return (flags & kPolicyFlagActionShield) != 0; }
  [[nodiscard]] bool uses_occupancy_grid() const { return (flags & kPolicyFlagOccupancyGrid) != 0; }
  [[nodiscard]] bool uses_subgoal() const { return (flags & kPolicyFlagSubgoal) != 0; }
  [[nodiscard]] bool tracks_people() const { return (flags & kPolicyFlagPeople) != 0; }
  [[nodiscard]] bool uses_motion() const { return (flags & kPolicyFlagMotion) != 0; }
  [[nodiscard]] std::size_t inputs() const { return policy_inputs(flags); }
};

// True unless the bits contradict each other: the sectors come from one source (memory or
// grid, not both), a subgoal or tracked people need the grid, and the motion state needs
// tracked people.
[[nodiscard]] bool policy_flags_consistent(std::uint32_t flags);

// The header flags of a consumer that runs the state and shield so (kPolicyFlag* bits).
constexpr std::uint32_t policy_flags(bool sector_memory, bool action_shield, bool occupancy_grid,
                                     bool subgoal, bool people = false, bool motion = false) {
  return (sector_memory ? kPolicyFlagSectorMemory : 0U) |
         (action_shield ? kPolicyFlagActionShield : 0U) |
         (occupancy_grid ? kPolicyFlagOccupancyGrid : 0U) | (subgoal ? kPolicyFlagSubgoal : 0U) |
         (people ? kPolicyFlagPeople : 0U) | (motion ? kPolicyFlagMotion : 0U);
}

// flags = 0 (camera sectors, no shield) unless given (kPolicyFlag* bits).
PolicyMeta make_policy_meta(const StateConfig& s, const ActionConfig& a, std::uint32_t flags = 0);

struct PolicyWeights {
  Eigen::Matrix<float, kHidden1, kStateSize, Eigen::RowMajor> w1 =
      Eigen::Matrix<float, kHidden1, kStateSize, Eigen::RowMajor>::Zero();
  // W1's columns for the motion state's five inputs (used only with kPolicyFlagMotion): kept
  // apart so that a seven-input policy runs exactly the arithmetic it always ran.
  Eigen::Matrix<float, kHidden1, kSectors, Eigen::RowMajor> w1_motion =
      Eigen::Matrix<float, kHidden1, kSectors, Eigen::RowMajor>::Zero();
  Eigen::Matrix<float, kHidden1, 1> b1 = Eigen::Matrix<float, kHidden1, 1>::Zero();
  Eigen::Matrix<float, kHidden2, kHidden1, Eigen::RowMajor> w2 =
      Eigen::Matrix<float, kHidden2, kHidden1, Eigen::RowMajor>::Zero();
  Eigen::Matrix<float, kHidden2, 1> b2 = Eigen::Matrix<float, kHidden2, 1>::Zero();
  Eigen::Matrix<float, kActions, kHidden2, Eigen::RowMajor> w3 =
      Eigen::Matrix<float, kActions, kHidden2, Eigen::RowMajor>::Zero();
  Eigen::Matrix<float, kActions, 1> b3 = Eigen::Matrix<float, kActions, 1>::Zero();
};

// Writes the file image into `out` (at least policy_file_bytes(m.inputs())); returns the byte
// count, or 0 if `out` is too small. No heap.
std::size_t serialize_policy(const PolicyWeights& w, const PolicyMeta& m,
                             std::span<std::uint8_t> out);

class Policy {
 public:
  // Parses and verifies a file image (magic, version, shapes, size, CRC, finite values,
  // non-zero scales). On failure the policy is left unloaded.
  PolicyStatus load(std::span<const std::uint8_t> bytes);
  // Reads a file through `buffer` (≥ kPolicyMaxFileBytes + 1, caller-owned) and loads it.
  PolicyStatus load_file(const char* path, std::span<std::uint8_t> buffer);
  // Refuses a policy trained with another state normalisation or action table (1e-6 rel).
  [[nodiscard]] PolicyStatus check_compatible(const StateConfig& s, const ActionConfig& a) const;
  // The same, and also refuses a policy whose flags differ from the consumer's `flags`
  // (kPolicyFlag* bits it uses): kStateSourceMismatch (sector memory, occupancy grid,
  // subgoal or motion state on/off), kShieldMismatch (action shield on/off).
  [[nodiscard]] PolicyStatus check_compatible(const StateConfig& s, const ActionConfig& a,
                                              std::uint32_t flags) const;

  // Q-values for a state from build_state() (and set_closing_speeds() for a motion policy:
  // the first meta().inputs() values are read); all zero when not loaded.
  [[nodiscard]] QValues q_values(const PolicyState& state) const;
  // argmax of q_values (lowest index on ties); the straight action when not loaded.
  [[nodiscard]] std::size_t greedy_action(const PolicyState& state) const;

  [[nodiscard]] bool loaded() const { return loaded_; }
  [[nodiscard]] const PolicyMeta& meta() const { return meta_; }
  [[nodiscard]] const PolicyWeights& weights() const { return w_; }
  // For tools and tests: install weights directly (marks the policy loaded).
  void set(const PolicyWeights& w, const PolicyMeta& m);

 private:
  PolicyWeights w_{};
  PolicyMeta meta_{};
  bool loaded_ = false;
};

}  // namespace parallax::control
