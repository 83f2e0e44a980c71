// Result of loading a model or preparing the engine: a code for programs and a one-line
// human-readable message (fixed buffer, no allocation) for logs.
#pragma once

#include <array>
#include <cstdint>

namespace parallax::perception {

enum class StatusCode : std::uint8_t {
  kOk,
  kTruncated,           // file shorter than its header or than the size it declares
  kBadMagic,            // not a Parallax int8 model file
  kUnsupportedVersion,  // format version this firmware does not read
  kBadHeader,           // header fields inconsistent with each other or the file size
  kBadCrc,              // CRC-32 mismatch: the file is corrupt
  kCapacityExceeded,    // more tensors/layers/levels/channels than the engine's capacities
  kBadTensor,           // zero dimension, NaN/zero/negative scale, zero point out of range
  kBadLayer,            // unknown op, bad counts, index out of range, shape mismatch, order
  kBadBlobReference,    // parameter array outside the blob or misaligned
  kBadQuantisation,     // multiplier/shift/bias out of the ranges the arithmetic needs
  kBadOutputs,          // detection head description inconsistent with the graph
  kArenaTooSmall,       // caller's arena smaller than the planned requirement
  kBadInput,            // image size does not match the model's input tensor
  kNotReady,            // used before a successful load/init
};

struct Status {
  static constexpr std::size_t kMessageBytes = 160;
  StatusCode code = StatusCode::kOk;
  std::array<char, kMessageBytes> message{};  // NUL-terminated; empty when ok

  [[nodiscard]] bool ok() const { return code == StatusCode::kOk; }
  [[nodiscard]] const char* what() const { return message.data(); }
};

// printf-style constructor (snprintf into the fixed buffer, truncating).
[[gnu::format(printf, 2, 3)]] Status make_status(StatusCode code, const char* format, ...);
inline Status ok_status() {
  return Status{};
}

const char* to_string(StatusCode code);

}  // namespace parallax::perception
