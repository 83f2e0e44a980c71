// Transposes a column-major image (column u at src + u·height) into a row-major one
// (row v at dst + v·width). The column caster renders column by column into contiguous
// buffers and hands out row-major images, so this runs for every output once per frame:
// with SSE2 in register blocks (16×16 bytes, 8×8 halfwords, 4×4 floats), else by scalar
// cache blocks.
#pragma once

#include <cstdint>

namespace parallax::sim {

void transpose_to_rows(const std::uint8_t* src, int width, int height, std::uint8_t* dst);
void transpose_to_rows(const std::uint16_t* src, int width, int height, std::uint16_t* dst);
void transpose_to_rows(const float* src, int width, int height, float* dst);

}  // namespace parallax::sim
