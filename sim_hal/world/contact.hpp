// First contact of the robot's circle moving along a straight segment.
//
// The robot centre moves linearly from p0_m (at t0_s) to p1_m (at t1_s). Against a static
// part the problem is a point sweeping the part's footprint grown by the robot radius: a
// circle (one quadratic) or a rounded rectangle (two slabs and four corner circles).
// A walking person moves piecewise linearly with piecewise constant yaw, so in its own
// frame the relative motion is linear on each piece (obstacle_motion.hpp) and the same
// closed forms apply piece by piece: no time stepping, no tunnelling.
#pragma once

#include <optional>
#include <vector>

#include "sim_hal/world/footprint.hpp"

namespace parallax::sim {

struct Contact {
  bool hit = false;
  double t_s = 0.0;                      // first contact (t0_s if already touching)
  Eigen::Vector2d robot_centre_m{0, 0};  // robot centre at that time
  Eigen::Vector2d point_m{0, 0};         // the touched point of the part or wall
  int obstacle_id = 0;                   // 0 = a wall
};

// First τ in [0, 1] at which the point a + b τ is within radius_m of centre (0 if it
// starts within). Empty if it never comes that close.
std::optional<double> sweep_point_circle(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                         const Eigen::Vector2d& centre, double radius_m);

// Same for an axis-aligned rectangle centred at the origin with half extents h, grown by
// r (a rounded rectangle). a and b are in the rectangle's frame.
std::optional<double> sweep_point_rounded_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                              const Eigen::Vector2d& h, double r);

// First τ in [0, 1] at which a circle of radius_m centred at a + b τ touches footprint f.
std::optional<double> sweep_footprint(const Footprint& f, const Eigen::Vector2d& a,
                                      const Eigen::Vector2d& b, double radius_m);

// Among fixed footprints and the walls. t1_s < t0_s is treated as t1_s = t0_s; with
// t1_s == t0_s the sweep is purely geometric and a hit reports t0_s.
Contact first_contact_among(const std::vector<Footprint>& footprints, double size_x_m,
                            double size_y_m, const Eigen::Vector2d& p0_m,
                            const Eigen::Vector2d& p1_m, double t0_s, double t1_s, double radius_m);

// Against the world's walls and obstacles, walking persons moving as obstacle_pose_at says.
Contact first_contact(const World& w, const Eigen::Vector2d& p0_m, const Eigen::Vector2d& p1_m,
                      double t0_s, double t1_s, const RobotDisc& robot = {},
                      Movers movers = Movers::kInclude);

// Who is at fault for a contact. The robot is at fault when it was moving into what it
// touched: its velocity's component along the direction from its centre to the contact
// point exceeds kAtFaultSpeed_m_s. Hit while stopped, while turning on the spot or while
// moving away, it is not (a walker walked into it).
inline constexpr double kAtFaultSpeed_m_s = 0.05;

// The robot's speed towards the contact point (m/s; negative: moving away); 0 when the
// contact point is at the robot centre (no direction).
double speed_into_contact_m_s(const Contact& c, const Eigen::Vector2d& robot_velocity_m_s);

// speed_into_contact_m_s(c, v) > threshold_m_s, for a contact that hit.
bool robot_at_fault(const Contact& c, const Eigen::Vector2d& robot_velocity_m_s,
                    double threshold_m_s = kAtFaultSpeed_m_s);

}  // namespace parallax::sim
