#include "firmware/app/model_store.hpp"

#include <cstdio>

namespace parallax::app {

bool ModelStore::load(const ModelPaths& paths) {
  error_[0] = '\0';
  return load_detector(paths.detector) && load_policy(paths.policy) &&
         load_calibration(paths.calibration);
}

bool ModelStore::load_detector(const char* path) {
  std::FILE* f = path != nullptr ? std::fopen(path, "rb") : nullptr;
  if (f == nullptr) {
    std::snprintf(error_.data(), error_.size(), "detector model %s: cannot open the file",
                  path != nullptr ? path : "(none)");
    return false;
  }
  detector_size_ = std::fread(detector_file_.data(), 1, detector_file_.size(), f);
  const bool too_big = detector_size_ == detector_file_.size() && std::fgetc(f) != EOF;
  std::fclose(f);
  if (too_big) {
    std::snprintf(error_.data(), error_.size(),
                  "detector model %s: larger than the firmware's %zu-byte model store", path,
                  detector_file_.size());
    return false;
  }
  const perception::Status s =
      detector_.load(std::span<const std::uint8_t>(detector_file_.data(), detector_size_));
  if (!s.ok()) {
    std::snprintf(error_.data(), error_.size(), "detector model %s: %s", path, s.what());
    return false;
  }
  return true;
}

bool ModelStore::load_policy(const char* path) {
  if (path == nullptr) {
    std::snprintf(error_.data(), error_.size(), "policy (none given)");
    return false;
  }
  const control::PolicyStatus s = policy_.load_file(path, policy_buffer_);
  if (s != control::PolicyStatus::kOk) {
    std::snprintf(error_.data(), error_.size(), "policy %s: %s", path, control::to_string(s));
    return false;
  }
  return true;
}

bool ModelStore::load_calibration(const char* path) {
  std::array<char, 128> why{};
  if (path == nullptr ||
      perception::load_calibration(path, calibration_, &why) != perception::StereoStatus::kOk) {
    std::snprintf(error_.data(), error_.size(), "calibration %s: %s",
                  path != nullptr ? path : "(none)", why.data());
    return false;
  }
  return true;
}

}  // namespace parallax::app
