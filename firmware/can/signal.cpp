#include "firmware/can/signal.hpp"

#include <cmath>

namespace parallax::can {

namespace {

// Position (0..63, byte*8 + bit-in-byte) of the i-th bit of the signal counting from its
// LSB. Intel runs upwards from the start bit; Motorola starts at the MSB and walks down
// within a byte, then on to bit 7 of the next byte.
unsigned bit_position(const SignalSpec& s, unsigned i_from_lsb) {
  if (s.order == ByteOrder::kLittleEndian) return s.start_bit + i_from_lsb;
  const unsigned i_from_msb = s.length - 1U - i_from_lsb;
  unsigned pos = s.start_bit;
  for (unsigned k = 0; k < i_from_msb; ++k)
    pos = (pos % 8U == 0U) ? pos + 15U : pos - 1U;
  return pos;
}

}  // namespace

std::uint64_t extract_raw(const Payload& data, const SignalSpec& s) {
  std::uint64_t raw = 0;
  for (unsigned i = 0; i < s.length && i < 64U; ++i) {
    const unsigned p = bit_position(s, i);
    if (p >= 64U) break;
    if (((data[p / 8U] >> (p % 8U)) & 1U) != 0U) raw |= (std::uint64_t{1} << i);
  }
  return raw;
}

void insert_raw(Payload& data, const SignalSpec& s, std::uint64_t raw) {
  for (unsigned i = 0; i < s.length && i < 64U; ++i) {
    const unsigned p = bit_position(s, i);
    if (p >= 64U) break;
    const auto mask = static_cast<std::uint8_t>(1U << (p % 8U));
    if (((raw >> i) & 1U) != 0U) {
      data[p / 8U] = static_cast<std::uint8_t>(data[p / 8U] | mask);
    } else {
      data[p / 8U] = static_cast<std::uint8_t>(data[p / 8U] & ~mask);
    }
  }
}

std::int64_t raw_to_int(std::uint64_t raw, const SignalSpec& s) {
  if (!s.is_signed || s.length == 0 || s.length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (s.length - 1U);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

std::uint8_t bytes_needed(const SignalSpec& s) {
  unsigned hi = 0;
  for (unsigned i = 0; i < s.length; ++i) {
    const unsigned p = bit_position(s, i);
    hi = p > hi ? p : hi;
  }
  return static_cast<std::uint8_t>(hi / 8U + 1U);
}

bool encode_physical(Payload& data, const SignalSpec& s, double value) {
  bool in_range = std::isfinite(value) && value >= s.min && value <= s.max;
  if (!std::isfinite(value)) value = 0.0;  // NaN/inf never reach the wire as garbage
  if (value < s.min) value = s.min;
  if (value > s.max) value = s.max;
  const double scaled = std::nearbyint((value - s.offset) / s.factor);
  const auto v = static_cast<std::int64_t>(scaled);
  insert_raw(data, s, static_cast<std::uint64_t>(v));
  return in_range;
}

bool decode_physical(const Payload& data, const SignalSpec& s, double& value) {
  const std::int64_t v = raw_to_int(extract_raw(data, s), s);
  value = static_cast<double>(v) * s.factor + s.offset;
  // Half a step of tolerance: a limit like 32.767 is not exactly representable.
  const double tol = 0.5 * std::fabs(s.factor);
  return value >= s.min - tol && value <= s.max + tol;
}

}  // namespace parallax::can
