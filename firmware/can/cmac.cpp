#include "firmware/can/cmac.hpp"

#include <mbedtls/cmac.h>

namespace parallax::can {

Cmac::Cmac() {
  mbedtls_cipher_init(&ctx_);
}

Cmac::~Cmac() {
  mbedtls_cipher_free(&ctx_);
}

bool Cmac::set_key(const CmacKey& key) {
  // A second key: start from a fresh context (cmac_starts allocates its CMAC state anew).
  mbedtls_cipher_free(&ctx_);
  mbedtls_cipher_init(&ctx_);
  keyed_ = false;
  const mbedtls_cipher_info_t* info = mbedtls_cipher_info_from_type(MBEDTLS_CIPHER_AES_128_ECB);
  if (info == nullptr || mbedtls_cipher_setup(&ctx_, info) != 0) return false;
  if (mbedtls_cipher_cmac_starts(&ctx_, key.data(), key.size() * 8) != 0) return false;
  keyed_ = true;
  return true;
}

bool Cmac::compute(std::span<const std::uint8_t> message, CmacTag& tag) {
  tag.fill(0);
  if (!keyed_) return false;
  // reset() keeps the key schedule and the CMAC subkeys: no allocation per message.
  if (mbedtls_cipher_cmac_reset(&ctx_) != 0) return false;
  if (mbedtls_cipher_cmac_update(&ctx_, message.data(), message.size()) != 0) return false;
  if (mbedtls_cipher_cmac_finish(&ctx_, tag.data()) != 0) {
    tag.fill(0);
    return false;
  }
  return true;
}

}  // namespace parallax::can
