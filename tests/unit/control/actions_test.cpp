#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/control/actions.hpp"

namespace parallax::control {
namespace {

TEST(Actions, AngularRatesArePaperTable) {
  const ActionConfig c;
  EXPECT_DOUBLE_EQ(action_velocity(0, 0.0, c).omega_rad_s, 1.5);
  EXPECT_DOUBLE_EQ(action_velocity(1, 0.0, c).omega_rad_s, 0.75);
  EXPECT_DOUBLE_EQ(action_velocity(2, 0.0, c).omega_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(action_velocity(3, 0.0, c).omega_rad_s, -0.75);
  EXPECT_DOUBLE_EQ(action_velocity(4, 0.0, c).omega_rad_s, -1.5);
  EXPECT_DOUBLE_EQ(action_velocity(99, 0.0, c).omega_rad_s, 0.0);  // out of range → straight
}

TEST(Actions, SpeedIsBaseTimesPredictedHeadingFactor) {
  const ActionConfig c;
  // Facing the goal and going straight: full speed.
  EXPECT_DOUBLE_EQ(action_velocity(2, 0.0, c).v_m_s, 0.5);
  // Goal 0.15 rad to the left: turning left by 1.5 rad/s · 0.1 s lands on it exactly.
  EXPECT_NEAR(action_velocity(0, 0.15, c).v_m_s, 0.5, 1e-12);
  // Turning the wrong way is slower.
  EXPECT_LT(action_velocity(4, 0.15, c).v_m_s, action_velocity(0, 0.15, c).v_m_s);
  // Goal behind: floor speed.
  EXPECT_DOUBLE_EQ(action_velocity(2, std::numbers::pi, c).v_m_s, 0.5 * 0.2);
  EXPECT_DOUBLE_EQ(action_velocity(2, NAN, c).v_m_s, 0.5 * 0.2);
  // Half way: h(π/4) = 0.5.
  EXPECT_NEAR(action_velocity(2, std::numbers::pi / 4, c).v_m_s, 0.25, 1e-12);
}

}  // namespace
}  // namespace parallax::control
