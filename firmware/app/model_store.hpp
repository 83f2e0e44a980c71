// The firmware's model files, loaded and checked once at start-up: the int8 detector
// (.pxq8: size, magic, version, CRC-32, every table — perception::Model::load), the DQN
// policy (.pxpl: magic, version, shapes, CRC, finite values — control::Policy::load_file)
// and the stereo calibration (.yaml: perception::load_calibration). A file that fails its
// checks is named in the message; the mission must not start (supervisor FAULT).
//
// The detector's parameters stay in the file bytes (Model keeps pointers into them), so the
// bytes live here, in fixed storage, for the whole run. Allocate the store once, at init.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/policy.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/stereo/calibration.hpp"

namespace parallax::app {

inline constexpr std::size_t kMaxDetectorFileBytes = 4U << 20;

struct ModelPaths {
  const char* detector = nullptr;
  const char* policy = nullptr;
  const char* calibration = nullptr;
};

class ModelStore {
 public:
  // Loads all three; stops at the first failure. True when all passed their checks.
  bool load(const ModelPaths& paths);

  [[nodiscard]] const char* error() const { return error_.data(); }
  [[nodiscard]] const perception::Model& detector() const { return detector_; }
  [[nodiscard]] const control::Policy& policy() const { return policy_; }
  [[nodiscard]] const perception::StereoCalibration& calibration() const { return calibration_; }
  [[nodiscard]] std::size_t detector_bytes() const { return detector_size_; }

 private:
  bool load_detector(const char* path);
  bool load_policy(const char* path);
  bool load_calibration(const char* path);

  std::array<char, 320> error_{};
  std::array<std::uint8_t, kMaxDetectorFileBytes> detector_file_{};
  std::size_t detector_size_ = 0;
  perception::Model detector_{};
  std::array<std::uint8_t, control::kPolicyMaxFileBytes + 1> policy_buffer_{};
  control::Policy policy_{};
  perception::StereoCalibration calibration_{};
};

}  // namespace parallax::app
