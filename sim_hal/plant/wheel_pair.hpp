// A value per driven wheel. The plant has its own wheel names so that it does not depend on
// the CAN codec (parallax::can::Wheel); the motor controllers map one to the other.
#pragma once

#include <cstdint>

namespace parallax::sim {

enum class Side : std::uint8_t { kLeft = 0, kRight = 1 };

template <class T>
struct WheelPair {
  T left{};
  T right{};

  [[nodiscard]] constexpr T& operator[](Side s) { return s == Side::kLeft ? left : right; }
  [[nodiscard]] constexpr const T& operator[](Side s) const {
    return s == Side::kLeft ? left : right;
  }
  friend constexpr bool operator==(const WheelPair&, const WheelPair&) = default;
};

}  // namespace parallax::sim
