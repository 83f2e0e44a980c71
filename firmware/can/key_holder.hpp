// The CAN key while it is being loaded and handed to the cipher (firmware/can/SECOC.md).
// Its destructor wipes the bytes, so every path out of a scope — an early return, a
// refusal — leaves no copy of the key on the stack. The wipe is mbedtls_platform_zeroize,
// which the compiler may not drop the way it may drop a plain fill of a dying buffer.
#pragma once

#include <cstdint>
#include <span>

#include "firmware/can/secoc.hpp"

namespace parallax::can {

// Overwrites `bytes` with zeros in a way the optimiser keeps.
void secure_zero(std::span<std::uint8_t> bytes);

class KeyHolder {
 public:
  KeyHolder() = default;
  ~KeyHolder() { reset(); }
  KeyHolder(const KeyHolder&) = delete;
  KeyHolder& operator=(const KeyHolder&) = delete;
  KeyHolder(KeyHolder&&) = delete;
  KeyHolder& operator=(KeyHolder&&) = delete;

  SecOcKey& key() { return key_; }
  [[nodiscard]] const SecOcKey& key() const { return key_; }
  // Wipes the key now (once the cipher holds its schedule, no other copy is needed).
  void reset() { secure_zero(key_); }

 private:
  SecOcKey key_{};
};

}  // namespace parallax::can
