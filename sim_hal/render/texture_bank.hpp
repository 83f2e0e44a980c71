// A seeded, tileable grey noise texture with a mip chain: the source of every surface's
// fine texture. Stereo block matching needs texture at all scales, so the tile mixes
// per-texel speckle with smooth value noise at 8 and 32 texels; the mip chain keeps far or
// oblique surfaces from aliasing (which would make the two eyes disagree).
//
// Generated once per world seed (the only allocation, fixed size); sampling is a lookup.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace parallax::sim {

class TextureBank {
 public:
  static constexpr int kLog2Size = 8;
  static constexpr int kSize = 1 << kLog2Size;  // texels per side of level 0
  static constexpr int kLevels = kLog2Size + 1;

  // Regenerates the tile for `seed` (no-op if it already holds that seed).
  void generate(std::uint64_t seed);
  [[nodiscard]] bool ready() const { return !data_.empty(); }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }

  // Texel at level-0 coordinates (iu, iv), any integers (the tile repeats), read from mip
  // `level` (0 = finest, kLevels − 1 = the mean). Values are centred on 128.
  [[gnu::always_inline]] [[nodiscard]] std::uint8_t sample(int level, int iu, int iv) const {
    const int log2_side = kLog2Size - level;
    const int mask = (1 << log2_side) - 1;
    // >> on negative ints is an arithmetic (floor) shift in C++20: the tile repeats.
    const int x = (iu >> level) & mask;
    const int y = (iv >> level) & mask;
    return data_[offset_[static_cast<std::size_t>(level)] +
                 (static_cast<std::size_t>(y) << log2_side) + static_cast<std::size_t>(x)];
  }

  // Brightness factor (0.82..1.18) of floor tile (ti, tj); repeats every 32 tiles.
  [[nodiscard]] float tile_gain(unsigned ti, unsigned tj) const {
    return tiles_[((tj & 31U) << 5) | (ti & 31U)];
  }
  // The same by packed index ((tj & 31) << 5) | (ti & 31).
  [[nodiscard]] float tile_gain_at(int packed) const {
    return tiles_[static_cast<std::size_t>(packed) & 1023U];
  }

  // Row-major texels of one mip level, (kSize >> level) on a side.
  [[nodiscard]] const std::uint8_t* level_data(int level) const {
    return data_.data() + offset_[static_cast<std::size_t>(level)];
  }

 private:
  std::vector<std::uint8_t> data_;
  std::array<std::size_t, kLevels> offset_{};
  std::array<float, 32 * 32> tiles_{};
  std::uint64_t seed_ = 0;
};

}  // namespace parallax::sim
