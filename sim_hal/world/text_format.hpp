// Number formatting for error messages: short, and the same everywhere ("(0.5,0.5)").
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <string>

namespace parallax::sim {

// Up to 3 decimals, trailing zeros dropped: 0.5 -> "0.5", 2 -> "2", 0.125 -> "0.125".
inline std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0')
      s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

inline std::string fmt_point(const Eigen::Vector2d& p) {
  return "(" + fmt_num(p.x()) + "," + fmt_num(p.y()) + ")";
}

// Fixed two decimals for lengths quoted as a size ("0.20 m").
inline std::string fmt_m2(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

}  // namespace parallax::sim
