// DBC signal packing: the small bit-exact kernel under the codec. A signal is described
// exactly as a DBC SG_ line describes it (start bit, length, byte order, sign, factor,
// offset, min, max), so the test that parses the DBC can compare the two field by field.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace parallax::can {

enum class ByteOrder : std::uint8_t {
  kLittleEndian,  // DBC "@1" (Intel): start bit is the LSB
  kBigEndian,     // DBC "@0" (Motorola): start bit is the MSB, sawtooth numbering
};

struct SignalSpec {
  std::string_view name;  // without the message prefix: "Counter", "LeftOmega"
  std::uint8_t start_bit;
  std::uint8_t length;  // 1..64
  ByteOrder order;
  bool is_signed;
  double factor;
  double offset;
  double min;  // physical limits, as in the DBC [min|max]
  double max;
  std::string_view unit;
};

using Payload = std::array<std::uint8_t, 8>;

// Raw (unscaled) bits of `s`, zero-extended.
std::uint64_t extract_raw(const Payload& data, const SignalSpec& s);
// Writes the low s.length bits of `raw` into the signal's bits, leaving other bits alone.
void insert_raw(Payload& data, const SignalSpec& s, std::uint64_t raw);
// Sign-extends a raw value of `length` bits when the signal is signed.
std::int64_t raw_to_int(std::uint64_t raw, const SignalSpec& s);
// Highest payload byte the signal touches, +1 (so a frame must have at least this DLC).
std::uint8_t bytes_needed(const SignalSpec& s);

// Physical → raw with rounding, saturating at the DBC limits. Returns true when the value
// was inside [min, max] (and finite); false when it had to be clamped.
bool encode_physical(Payload& data, const SignalSpec& s, double value);
// Raw → physical. Returns false when the decoded value lies outside [min, max].
bool decode_physical(const Payload& data, const SignalSpec& s, double& value);

}  // namespace parallax::can
