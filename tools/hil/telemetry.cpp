#include "tools/hil/telemetry.hpp"
#include "firmware/perception/detections.hpp"

#include <cctype>

#include "tools/hil/json_lines.hpp"
#include "tools/hil/json_lookup.hpp"

namespace parallax::hil {

namespace {

using nlohmann::json;

TelemetryDetection parse_detection(const json& d) {
  TelemetryDetection out;
  if (const json* c = find_any(d, {"class", "class_name", "cls", "class_id", "label"})) {
    out.class_name = c->is_string()   ? c->get<std::string>()
                     : c->is_number() ? detector_class_name(c->get<int>())
                                      : std::string("?");
  }
  out.score = number_or(d, {"score", "confidence", "conf"}, 0.0);
  if (const json* b = find_any(d, {"box", "bbox", "box_px"})) {
    if (b->is_array() && b->size() == 4) {
      out.x0 = (*b)[0].get<double>();
      out.y0 = (*b)[1].get<double>();
      out.x1 = (*b)[2].get<double>();
      out.y1 = (*b)[3].get<double>();
    } else if (b->is_object()) {
      out.x0 = number_or(*b, {"x0"}, 0.0);
      out.y0 = number_or(*b, {"y0"}, 0.0);
      out.x1 = number_or(*b, {"x1"}, 0.0);
      out.y1 = number_or(*b, {"y1"}, 0.0);
    }
  } else {
    out.x0 = number_or(d, {"x0"}, 0.0);
    out.y0 = number_or(d, {"y0"}, 0.0);
    out.x1 = number_or(d, {"x1"}, 0.0);
    out.y1 = number_or(d, {"y1"}, 0.0);
  }
  out.distance_m = number_or(d, {"distance", "distance_m", "depth_m", "z_m"}, -1.0);
  return out;
}

}  // namespace

std::string detector_class_name(int id) {
  return id >= 0 && id < perception::kDetectorClassCount ? perception::detector_class_name(id)
                                                         : std::to_string(id);
}

TelemetryRecord parse_telemetry(const json& line) {
  TelemetryRecord r;
  if (!line.is_object()) return r;
  if (const json* k = find_any(line, {"kind", "type"}); k && k->is_string())
    r.kind = k->get<std::string>();
  if (auto t = seconds_of(line, "t")) r.t_s = *t;
  if (const json* f = find_any(line, {"frame", "frame_counter", "frame_id"}); f && f->is_number())
    r.frame = f->get<std::uint64_t>();
  r.frame_time_s = seconds_of(line, "frame_t");
  if (!r.frame_time_s) r.frame_time_s = seconds_of(line, "capture_t");
  if (!r.frame_time_s) r.frame_time_s = seconds_of(line, "t_capture");
  if (const json* p = find_any(line, {"pose", "odom", "odometry"})) {
    if (p->is_array() && p->size() >= 2) {
      r.has_pose = true;
      r.x_m = (*p)[0].get<double>();
      r.y_m = (*p)[1].get<double>();
      r.yaw_rad = p->size() >= 3 ? (*p)[2].get<double>() : 0.0;
    } else if (p->is_object()) {
      r.has_pose = find_any(*p, {"x", "x_m"}) != nullptr;
      r.x_m = number_or(*p, {"x", "x_m"}, 0.0);
      r.y_m = number_or(*p, {"y", "y_m"}, 0.0);
      r.yaw_rad = number_or(*p, {"yaw", "yaw_rad", "theta"}, 0.0);
    }
  }
  if (const json* s = find_any(line, {"supervisor", "safety", "supervisor_state", "state"})) {
    if (s->is_string()) {
      r.supervisor = s->get<std::string>();
    } else if (s->is_object()) {
      if (const json* st = find_any(*s, {"state"}); st && st->is_string())
        r.supervisor = st->get<std::string>();
    }
  }
  r.action = static_cast<int>(number_or(line, {"action"}, -1.0));
  r.v_m_s = number_or(line, {"v", "v_m_s"}, 0.0);
  r.w_rad_s = number_or(line, {"w", "w_rad_s", "omega"}, 0.0);
  if (const json* e = find_any(line, {"e2e_us", "e2e_latency_us", "latency_us"});
      e && e->is_number())
    r.e2e_us = e->get<double>();
  if (const json* t = find_any(line, {"target", "target_m"});
      t && t->is_array() && t->size() == 2 && (*t)[0].is_number() && (*t)[1].is_number()) {
    r.has_target = true;
    r.target_x_m = (*t)[0].get<double>();
    r.target_y_m = (*t)[1].get<double>();
  }
  if (const json* sg = find_any(line, {"subgoal", "subgoal_active"}); sg && sg->is_boolean())
    r.subgoal_active = sg->get<bool>();
  if (const json* p = find_any(line, {"plan", "plan_status"}); p && p->is_string())
    r.plan = p->get<std::string>();
  if (const json* sh = find_any(line, {"shield", "shield_reason"}); sh && sh->is_string())
    r.shield = sh->get<std::string>();
  if (const json* ps = find_any(line, {"people", "tracks"}); ps && ps->is_array()) {
    r.has_people = true;
    for (const auto& p : *ps) {
      if (!p.is_object() || find_any(p, {"x", "x_m"}) == nullptr) continue;
      TelemetryPerson t;
      t.id = static_cast<std::uint32_t>(number_or(p, {"id"}, 0.0));
      t.x_m = number_or(p, {"x", "x_m"}, 0.0);
      t.y_m = number_or(p, {"y", "y_m"}, 0.0);
      t.vx_m_s = number_or(p, {"vx", "vx_m_s", "vx_mps"}, 0.0);
      t.vy_m_s = number_or(p, {"vy", "vy_m_s", "vy_mps"}, 0.0);
      t.sigma_m = number_or(p, {"sigma", "sigma_m"}, 0.0);
      if (const json* c = find_any(p, {"confirmed"}); c && c->is_boolean())
        t.confirmed = c->get<bool>();
      r.people.push_back(t);
    }
  }
  if (const json* ds = find_any(line, {"detections", "dets"}); ds && ds->is_array()) {
    for (const auto& d : *ds) {
      if (d.is_object()) r.detections.push_back(parse_detection(d));
    }
  }
  return r;
}

std::vector<TelemetryRecord> load_telemetry(const std::string& path) {
  std::vector<TelemetryRecord> out;
  for (const auto& j : read_json_lines(path))
    out.push_back(parse_telemetry(j));
  return out;
}

const TelemetryRecord* record_for_frame(const std::vector<TelemetryRecord>& records,
                                        std::uint64_t counter, double capture_t_s,
                                        double period_s) {
  for (const auto& r : records) {
    if (r.frame && *r.frame == counter) return &r;
  }
  // Decisions are in time order; the first at or after the capture used that frame if it
  // came before the next capture.
  for (const auto& r : records) {
    if (r.frame || r.kind != "decision") continue;
    if (r.t_s >= capture_t_s - 1e-9 && r.t_s < capture_t_s + period_s - 1e-9) return &r;
  }
  return nullptr;
}

}  // namespace parallax::hil
