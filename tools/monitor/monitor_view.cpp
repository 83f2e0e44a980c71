#include "tools/monitor/monitor_view.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

namespace parallax::monitor {

namespace {

constexpr const char* kActionNames[] = {"hard left", "left", "straight", "right", "hard right"};
constexpr const char* kLevelNames[] = {"OK", "WARN", "ERROR", "STALE"};

class Screen {
 public:
  explicit Screen(const ViewOptions& o) : o_(o) {}
  void line(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    char buf[512];
    va_list a;
    va_start(a, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, a);
    va_end(a);
    out_ += buf;
    out_ += '\n';
  }
  [[nodiscard]] std::string colour(const std::string& s, const char* code) const {
    return o_.colour ? std::string("\x1b[") + code + "m" + s + "\x1b[0m" : s;
  }
  std::string take() { return std::move(out_); }

 private:
  const ViewOptions& o_;
  std::string out_;
};

const char* level_colour(int level) {
  switch (level) {
    case 0:
      return "32";  // green
    case 1:
      return "33";  // yellow
    default:
      return "31";  // red
  }
}

// "12.3 s ago" / "no data", coloured when stale.
std::string age(const Screen& sc, const Seen& seen, Clock_ns now, double stale_s) {
  if (seen.count == 0) return sc.colour("no data", "31");
  const double a = 1e-9 * static_cast<double>(now - seen.last_ns);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%llu msgs, %.1f s ago",
                static_cast<unsigned long long>(seen.count), a);
  return a > stale_s ? sc.colour(std::string(buf) + " STALE", "31") : std::string(buf);
}

const std::string* value_of(const MonitorState& s, const char* status, const char* key) {
  for (const auto& st : s.diagnostics) {
    if (st.name != status) continue;
    for (const auto& [k, v] : st.values) {
      if (k == key) return &v;
    }
  }
  return nullptr;
}

}  // namespace

std::string render(const MonitorState& s, Clock_ns now, const ViewOptions& o) {
  Screen sc(o);
  const double stale = o.stale_after_s;
  sc.line("%s   domain %u   Ctrl-C quits", sc.colour("parallax-monitor", "1").c_str(), o.domain);
  sc.line("%s", std::string(static_cast<std::size_t>(o.width > 20 ? o.width : 20), '-').c_str());

  const std::string* state = value_of(s, "parallax: safety supervisor", "state");
  const std::string* cause = value_of(s, "parallax: safety supervisor", "last_cause");
  sc.line("ROBOT      supervisor %s   last cause %s",
          state != nullptr ? sc.colour(*state, "1").c_str() : "?",
          cause != nullptr ? cause->c_str() : "?");
  sc.line("  odom     x %7.3f m  y %7.3f m  yaw %7.1f deg   v %6.3f m/s  w %6.3f rad/s   [%s]",
          s.odom.x_m, s.odom.y_m, s.odom.yaw_rad * 180.0 / std::numbers::pi, s.odom.v_m_s,
          s.odom.w_rad_s, age(sc, s.odom_seen, now, stale).c_str());
  sc.line("  cmd_vel  v %6.3f m/s  w %6.3f rad/s   [%s]", s.cmd_vel.v_m_s, s.cmd_vel.w_rad_s,
          age(sc, s.cmd_vel_seen, now, stale).c_str());
  sc.line("%s", "");

  const DecisionView& d = s.decision;
  const int a = d.action;
  sc.line("DECISION   #%llu  action %d (%s)  v %.3f m/s  w %.3f rad/s   [%s]",
          static_cast<unsigned long long>(d.index), a,
          a >= 0 && a < 5 ? kActionNames[a] : "invalid", d.v_m_s, d.w_rad_s,
          age(sc, s.decision_seen, now, stale).c_str());
  sc.line("  state    sectors %5.2f %5.2f %5.2f %5.2f %5.2f | goal dist %5.2f heading %+5.2f",
          static_cast<double>(d.state[0]), static_cast<double>(d.state[1]),
          static_cast<double>(d.state[2]), static_cast<double>(d.state[3]),
          static_cast<double>(d.state[4]), static_cast<double>(d.state[5]),
          static_cast<double>(d.state[6]));
  std::string q = "  Q       ";
  for (int i = 0; i < 5; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %c%8.3f", i == a ? '*' : ' ',
                  static_cast<double>(d.q[static_cast<std::size_t>(i)]));
    q += i == a ? sc.colour(buf, "1") : std::string(buf);
  }
  sc.line("%s", q.c_str());
  sc.line("%s", "");

  sc.line("DETECTIONS %zu   [%s]", s.detections.size(),
          age(sc, s.detections_seen, now, stale).c_str());
  std::size_t shown = 0;
  for (const auto& det : s.detections) {
    if (++shown > 6) {
      sc.line("  ... %zu more", s.detections.size() - 6);
      break;
    }
    char pos[64] = "no depth";
    if (det.has_position)
      std::snprintf(pos, sizeof pos, "at x %.2f m  y %+.2f m", det.x_m, det.y_m);
    sc.line("  %-8s %.2f  centre (%5.1f, %5.1f) px  %5.1f x %5.1f px  %s", det.class_id.c_str(),
            det.score, det.cx_px, det.cy_px, det.w_px, det.h_px, pos);
  }
  sc.line("%s", "");

  sc.line("DIAGNOSTICS   [%s]", age(sc, s.diagnostics_seen, now, stale).c_str());
  for (const auto& st : s.diagnostics) {
    const int lvl = st.level >= 0 && st.level <= 3 ? st.level : 2;
    char head[32];
    std::snprintf(head, sizeof head, "%-5s", kLevelNames[lvl]);
    sc.line("  %s %-28s %s", sc.colour(head, level_colour(lvl)).c_str(), st.name.c_str(),
            st.message.c_str());
    // key=value pairs, wrapped to the width.
    std::string row = "        ";
    for (const auto& [k, v] : st.values) {
      std::string item = k;
      item += '=';
      item += v;
      item += "  ";
      if (row.size() + item.size() > static_cast<std::size_t>(o.width) && row.size() > 8) {
        sc.line("%s", row.c_str());
        row = "        ";
      }
      row += item;
    }
    if (row.size() > 8) sc.line("%s", row.c_str());
  }
  if (!o.status_line.empty()) {
    sc.line("%s", "");
    sc.line("%s", o.status_line.c_str());
  }
  return sc.take();
}

}  // namespace parallax::monitor
