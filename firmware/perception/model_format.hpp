// Byte layout of the int8 detector model file, format version 1, as constants shared by
// the loader (model.cpp) and the writer (model_writer.cpp). MODEL_FORMAT.md is the prose
// specification; the two must agree (the writer/loader round-trip tests check this file).
// All integers are little-endian; scales are IEEE-754 binary32.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace parallax::perception::format {

inline constexpr std::uint8_t kMagic[4] = {'P', 'X', 'Q', '8'};
inline constexpr std::uint16_t kVersion = 1;

inline constexpr std::size_t kHeaderBytes = 32;
inline constexpr std::size_t kTensorRecordBytes = 16;
inline constexpr std::size_t kLayerRecordBytes = 64;
inline constexpr std::size_t kLevelRecordBytes = 8;
inline constexpr std::size_t kBlobAlignment = 16;  // blob start, from the file start
inline constexpr std::size_t kCrcBytes = 4;        // trailing CRC-32 of everything before it
inline constexpr std::uint16_t kNoTensor = 0xFFFF;

// Header field offsets.
namespace header {
inline constexpr std::size_t kMagic = 0;
inline constexpr std::size_t kVersion = 4;
inline constexpr std::size_t kHeaderBytes = 6;
inline constexpr std::size_t kFileBytes = 8;
inline constexpr std::size_t kTensorCount = 12;
inline constexpr std::size_t kLayerCount = 14;
inline constexpr std::size_t kLevelCount = 16;
inline constexpr std::size_t kInputTensor = 18;
inline constexpr std::size_t kRegMax = 20;
inline constexpr std::size_t kClassCount = 22;
inline constexpr std::size_t kBlobBytes = 24;
inline constexpr std::size_t kReserved = 28;
}  // namespace header

namespace tensor {
inline constexpr std::size_t kHeight = 0;
inline constexpr std::size_t kWidth = 2;
inline constexpr std::size_t kChannels = 4;
inline constexpr std::size_t kZeroPoint = 6;
inline constexpr std::size_t kScale = 8;
inline constexpr std::size_t kReserved = 12;
}  // namespace tensor

inline constexpr std::size_t kRecordInputs = 6;
inline constexpr std::size_t kRecordOutputs = 4;
namespace layer {
inline constexpr std::size_t kOp = 0;
inline constexpr std::size_t kFlags = 1;
inline constexpr std::size_t kInputCount = 2;
inline constexpr std::size_t kOutputCount = 3;
inline constexpr std::size_t kInputs = 4;    // u16[6]
inline constexpr std::size_t kOutputs = 16;  // u16[4]
inline constexpr std::size_t kKernel = 24;
inline constexpr std::size_t kStride = 25;
inline constexpr std::size_t kPad = 26;
inline constexpr std::size_t kReserved27 = 27;
inline constexpr std::size_t kRequantZeroPoint = 28;
inline constexpr std::size_t kReserved30 = 30;
inline constexpr std::size_t kWeightsOffset = 32;
inline constexpr std::size_t kBiasOffset = 36;
inline constexpr std::size_t kMultiplierOffset = 40;
inline constexpr std::size_t kShiftOffset = 44;
inline constexpr std::size_t kTableOffset = 48;
inline constexpr std::size_t kReserved52 = 52;  // 12 bytes
inline constexpr std::uint8_t kFlagTable = 0x01;
}  // namespace layer

namespace level {
inline constexpr std::size_t kBoxTensor = 0;
inline constexpr std::size_t kClassTensor = 2;
inline constexpr std::size_t kStride = 4;
inline constexpr std::size_t kReserved = 6;
}  // namespace level

enum class Op : std::uint8_t {
  kConv2d = 1,
  kMaxPool = 2,
  kUpsampleNearest = 3,
  kConcat = 4,
  kSplit = 5,
  kAdd = 6,
  kTable = 7,
};

inline constexpr std::size_t align_up(std::size_t n, std::size_t a) {
  return (n + a - 1) / a * a;
}

// Offsets of the sections, which follow the header in this fixed order.
inline constexpr std::size_t tensor_table_offset() {
  return kHeaderBytes;
}
inline constexpr std::size_t layer_table_offset(std::size_t tensors) {
  return kHeaderBytes + tensors * kTensorRecordBytes;
}
inline constexpr std::size_t level_table_offset(std::size_t tensors, std::size_t layers) {
  return layer_table_offset(tensors) + layers * kLayerRecordBytes;
}
inline constexpr std::size_t blob_offset(std::size_t tensors, std::size_t layers,
                                         std::size_t levels) {
  return align_up(level_table_offset(tensors, layers) + levels * kLevelRecordBytes, kBlobAlignment);
}

// Little-endian field access (memcpy: no alignment or aliasing assumptions).
inline std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::int16_t read_i16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(read_u16(p));
}
inline std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline std::int32_t read_i32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(read_u32(p));
}
inline float read_f32(const std::uint8_t* p) {
  const std::uint32_t bits = read_u32(p);
  float f = 0.0F;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace parallax::perception::format
