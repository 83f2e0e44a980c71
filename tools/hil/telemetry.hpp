// The firmware's telemetry lines (parallax-fw --telemetry FILE.jsonl), one per decision,
// read leniently: the names below are the agreed ones, and a few spellings are accepted
// for each so that the tool keeps working while the firmware's format settles. A field
// that is missing stays at its "unknown" value.
//
//   {"t": s | "t_ns": ns, "frame": counter, "pose": {"x","y","yaw"} | [x, y, yaw],
//    "state": [...7], "q": [...5], "action": i, "v": m/s, "w": rad/s,
//    "detections": [{"class": "person"|id, "score", "box": [x0, y0, x1, y1] |
//                    {"x0","y0","x1","y1"}, "distance": m}],
//    "supervisor": "RUN" | {"state": "RUN", ...}, "e2e_us": µs,
//    "target": [x, y], "subgoal": bool, "plan": "...", "shield": "...",
//    "people": [{"id", "x", "y", "vx", "vy", "sigma", "confirmed"}]}
// parallax-fw writes {"kind": "decision", "t", "state": "RUN" (the supervisor's; the
// 7-vector is "state7"), "pose": [x, y, yaw], "frame", "t_capture", ...}, and also
// "transition" and "diagnostics" lines, which carry no detections.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace parallax::hil {

struct TelemetryDetection {
  std::string class_name;  // "person", "box", "pillar" (or the id as text)
  double score = 0.0;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // box corners, image pixels
  double distance_m = -1.0;               // < 0: unknown
};

// One of the person tracker's tracks in a decision ("people", parallax-fw with people tracked):
// odometry frame, metres, m/s.
struct TelemetryPerson {
  std::uint32_t id = 0;
  double x_m = 0, y_m = 0;
  double vx_m_s = 0, vy_m_s = 0;
  double sigma_m = 0;
  bool confirmed = false;
};

struct TelemetryRecord {
  std::string kind = "decision";       // parallax-fw: decision | transition | diagnostics
  double t_s = -1.0;                   // < 0: unknown
  std::optional<std::uint64_t> frame;  // camera frame counter the decision used
  std::optional<double> frame_time_s;  // capture time of that frame
  bool has_pose = false;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  std::string supervisor;  // empty: unknown
  int action = -1;
  double v_m_s = 0, w_rad_s = 0;
  std::optional<double> e2e_us;
  // The local map's target (parallax-fw with an occupancy-grid policy: "target",
  // "subgoal", "plan", "shield"): the subgoal when subgoal_active, else the goal.
  bool has_target = false;
  double target_x_m = 0, target_y_m = 0;
  bool subgoal_active = false;
  std::string plan;    // mapping::PlanStatus name; empty: none in the line
  std::string shield;  // control::ShieldReason name; empty: none in the line
  std::vector<TelemetryDetection> detections;
  bool has_people = false;  // the line had "people" (the tracker ran), maybe empty
  std::vector<TelemetryPerson> people;
};

TelemetryRecord parse_telemetry(const nlohmann::json& line);
std::vector<TelemetryRecord> load_telemetry(const std::string& path);

// The class name for a detector class id (perception::DetectorClass order).
std::string detector_class_name(int id);

// The record that decided on camera frame `counter` captured at capture_t_s: the one that
// names the frame, else the first decision at or after the capture and less than
// period_s later. Null when there is none.
const TelemetryRecord* record_for_frame(const std::vector<TelemetryRecord>& records,
                                        std::uint64_t counter, double capture_t_s, double period_s);

}  // namespace parallax::hil
