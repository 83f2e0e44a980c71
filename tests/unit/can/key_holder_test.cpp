// firmware/can/key_holder.hpp: the CAN key's holder wipes its bytes on reset() (and so in
// its destructor, which only calls reset(): reading a destroyed object would be undefined).
#include "firmware/can/key_holder.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>

namespace parallax::can {
namespace {

TEST(KeyHolder, ResetZeroesTheKeyBytes) {
  KeyHolder holder;
  EXPECT_EQ(holder.key(), SecOcKey{});  // starts empty
  holder.key().fill(0xA5);
  holder.key()[3] = 0x01;
  holder.reset();
  EXPECT_EQ(holder.key(), SecOcKey{});
}

TEST(KeyHolder, SecureZeroWipesExactlyTheGivenBytes) {
  std::array<std::uint8_t, 20> buf{};
  buf.fill(0xFF);
  secure_zero(std::span<std::uint8_t>(buf).subspan(2, 16));
  EXPECT_EQ(buf[0], 0xFF);
  EXPECT_EQ(buf[1], 0xFF);
  for (std::size_t i = 2; i < 18; ++i)
    EXPECT_EQ(buf[i], 0) << i;
  EXPECT_EQ(buf[18], 0xFF);
  EXPECT_EQ(buf[19], 0xFF);
}

}  // namespace
}  // namespace parallax::can
