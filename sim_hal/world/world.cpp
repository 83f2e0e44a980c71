#include "sim_hal/world/world.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace parallax::sim {

const char* to_string(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::kPerson:
      return "person";
    case ObstacleKind::kBox:
      return "box";
    case ObstacleKind::kPillar:
      return "pillar";
  }
  return "?";
}

const char* to_string(WalkerBehaviour b) {
  return b == WalkerBehaviour::kReactive ? "reactive" : "blind";
}

bool parse_walker_behaviour(const std::string& s, WalkerBehaviour& b) {
  if (s == "blind") {
    b = WalkerBehaviour::kBlind;
  } else if (s == "reactive") {
    b = WalkerBehaviour::kReactive;
  } else {
    return false;
  }
  return true;
}

namespace {

Pose2d track_pose_at(const WalkerTrack& tr, double t_s) {
  const std::vector<Pose2d>& p = tr.poses;
  if (!(t_s > 0.0)) return p.front();
  const double k_real = t_s / tr.step_s;
  if (!(k_real < static_cast<double>(p.size() - 1))) return p.back();
  const auto k = static_cast<std::size_t>(k_real);
  const double f = k_real - static_cast<double>(k);
  const Pose2d& a = p[k];
  const Pose2d& b = p[k + 1];
  // Heading constant within a step (the step's end), as the collision code assumes.
  return {a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m), b.yaw_rad};
}

}  // namespace

Pose2d obstacle_pose_at(const Obstacle& o, double t_s) {
  if (o.stepped()) return track_pose_at(o.track, t_s);
  return polyline_pose_at(o, t_s);
}

Pose2d polyline_pose_at(const Obstacle& o, double t_s) {
  if (!o.moving()) return {o.position_m.x(), o.position_m.y(), o.yaw_rad};
  // Walk the polyline forth and back (ping-pong) at constant speed.
  const auto& w = o.waypoints_m;
  double total_m = 0.0;
  for (std::size_t i = 1; i < w.size(); ++i)
    total_m += (w[i] - w[i - 1]).norm();
  if (total_m <= 0.0) return {w[0].x(), w[0].y(), o.yaw_rad};
  double s = std::fmod(o.speed_m_s * std::max(t_s, 0.0), 2.0 * total_m);
  bool back = false;
  if (s > total_m) {
    s = 2.0 * total_m - s;
    back = true;
  }
  for (std::size_t i = 1; i < w.size(); ++i) {
    const Eigen::Vector2d seg = w[i] - w[i - 1];
    const double len = seg.norm();
    if (s <= len || i + 1 == w.size()) {
      const double f = len > 0.0 ? std::min(s / len, 1.0) : 0.0;
      const Eigen::Vector2d p = w[i - 1] + f * seg;
      const Eigen::Vector2d dir = back ? Eigen::Vector2d(-seg) : seg;
      return {p.x(), p.y(), std::atan2(dir.y(), dir.x())};
    }
    s -= len;
  }
  return {w.back().x(), w.back().y(), o.yaw_rad};
}

void place_parts(const World& w, double t_s, std::vector<PlacedPart>& out) {
  out.clear();
  for (const Obstacle& o : w.obstacles) {
    const Pose2d pose = obstacle_pose_at(o, t_s);
    const Eigen::Rotation2Dd rot(pose.yaw_rad);
    const Eigen::Vector2d origin(pose.x_m, pose.y_m);
    for (const Part& p : o.parts) {
      PlacedPart pp;
      pp.part = &p;
      pp.obstacle_id = o.id;
      pp.kind = o.kind;
      pp.centre_m = origin + rot * p.centre_m;
      pp.yaw_rad = pose.yaw_rad + p.yaw_rad;
      out.push_back(pp);
    }
  }
}

}  // namespace parallax::sim
