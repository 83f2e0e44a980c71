// AES-128-CMAC (RFC 4493, NIST SP 800-38B) computed by mbed TLS. The cipher context and
// the key schedule are set up once by set_key() (init: mbed TLS allocates them there);
// compute() then allocates nothing, so it may run in the 100 Hz control loop.
#pragma once

#include <mbedtls/cipher.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace parallax::can {

inline constexpr std::size_t kCmacKeyBytes = 16;
inline constexpr std::size_t kCmacBytes = 16;
using CmacKey = std::array<std::uint8_t, kCmacKeyBytes>;
using CmacTag = std::array<std::uint8_t, kCmacBytes>;

class Cmac {
 public:
  Cmac();
  ~Cmac();
  // The context points into mbed TLS's own allocations: neither copied nor moved.
  Cmac(const Cmac&) = delete;
  Cmac& operator=(const Cmac&) = delete;

  // Init only (allocates). False if mbed TLS refused; the object then stays unkeyed.
  bool set_key(const CmacKey& key);
  [[nodiscard]] bool keyed() const { return keyed_; }

  // The full 16-byte tag of `message`. False (tag zeroed) when unkeyed or mbed TLS failed.
  bool compute(std::span<const std::uint8_t> message, CmacTag& tag);

 private:
  mbedtls_cipher_context_t ctx_{};
  bool keyed_ = false;
};

}  // namespace parallax::can
