#include "firmware/can/key_holder.hpp"

#include <mbedtls/platform_util.h>

namespace parallax::can {

void secure_zero(std::span<std::uint8_t> bytes) {
  mbedtls_platform_zeroize(bytes.data(), bytes.size());
}

}  // namespace parallax::can
