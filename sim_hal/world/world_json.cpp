#include "sim_hal/world/world_json.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sim_hal/world/json_fields.hpp"
#include "sim_hal/world/world_check.hpp"

namespace parallax::sim {
namespace {

using json_fields::Need;
using json_fields::ObjectReader;
using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::array<std::pair<ObstacleKind, const char*>, 3> kKinds{
    {{ObstacleKind::kPerson, "person"},
     {ObstacleKind::kBox, "box"},
     {ObstacleKind::kPillar, "pillar"}}};
constexpr std::array<std::pair<Texture, const char*>, 5> kTextures{{{Texture::kPlain, "plain"},
                                                                    {Texture::kStripes, "stripes"},
                                                                    {Texture::kChecker, "checker"},
                                                                    {Texture::kNoise, "noise"},
                                                                    {Texture::kCloth, "cloth"}}};
constexpr std::array<std::pair<WalkerBehaviour, const char*>, 2> kWalkers{
    {{WalkerBehaviour::kBlind, "blind"}, {WalkerBehaviour::kReactive, "reactive"}}};

template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& table, E e) {
  for (const auto& [value, name] : table) {
    if (value == e) return name;
  }
  return "?";
}

// Reads a string field and maps it through `table`, listing the choices on error.
template <typename E, std::size_t N>
void read_enum(ObjectReader& r, const char* key,
               const std::array<std::pair<E, const char*>, N>& table, E& out, Need need) {
  std::string s;
  const bool present = r.has(key);
  r.text(key, s, need);
  if (!r.ok() || !present) return;
  std::string choices;
  for (const auto& [value, name] : table) {
    if (s == name) {
      out = value;
      return;
    }
    choices += choices.empty() ? "" : ", ";
    choices += name;
  }
  r.fail(r.field(key), "unknown value \"" + s + "\" (expected one of: " + choices + ")");
}

void read_colour(ObjectReader& r, const char* key, Rgb& out) {
  const json* c = r.member(key, json::value_t::array, Need::kOptional);
  if (c == nullptr) return;
  if (c->size() != 3) {
    return r.fail(r.field(key),
                  "expected [r, g, b], got an array of " + std::to_string(c->size()) + " values");
  }
  std::array<std::uint8_t, 3> v{};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& e = (*c)[i];
    if (!e.is_number_integer() || e.get<std::int64_t>() < 0 || e.get<std::int64_t>() > 255) {
      return r.fail(r.field(key) + "[" + std::to_string(i) + "]",
                    "expected an integer 0..255, got " + json_fields::describe(e));
    }
    v[i] = static_cast<std::uint8_t>(e.get<std::int64_t>());
  }
  out = {v[0], v[1], v[2]};
}

void read_part(const json& j, const std::string& path, Part& p, std::string& err) {
  // Which fields are allowed depends on the shape, so look at it first; without a valid
  // shape allow everything, so that the shape's own error is the one reported.
  std::string shape;
  if (j.is_object() && j.contains("shape") && j["shape"].is_string()) {
    shape = j["shape"].get<std::string>();
  }
  ObjectReader r = shape == "box"
                       ? ObjectReader(j, path,
                                      {"shape", "name", "centre_m", "half_extent_m", "yaw_rad",
                                       "z_min_m", "z_max_m", "colour", "texture"},
                                      err, "a box part")
                   : shape == "cylinder"
                       ? ObjectReader(j, path,
                                      {"shape", "name", "centre_m", "radius_m", "z_min_m",
                                       "z_max_m", "colour", "texture"},
                                      err, "a cylinder part")
                       : ObjectReader(j, path,
                                      {"shape", "name", "centre_m", "radius_m", "half_extent_m",
                                       "yaw_rad", "z_min_m", "z_max_m", "colour", "texture"},
                                      err);
  constexpr std::array<std::pair<Part::Shape, const char*>, 2> kShapes{
      {{Part::Shape::kCylinder, "cylinder"}, {Part::Shape::kBox, "box"}}};
  read_enum(r, "shape", kShapes, p.shape, Need::kRequired);
  r.text("name", p.name, Need::kOptional);
  r.vec2("centre_m", p.centre_m, Need::kOptional);
  if (p.shape == Part::Shape::kCylinder) {
    r.number("radius_m", p.radius_m, Need::kRequired);
  } else {
    r.vec2("half_extent_m", p.half_extent_m, Need::kRequired);
    r.number("yaw_rad", p.yaw_rad, Need::kOptional);
  }
  r.number("z_min_m", p.z_min_m, Need::kOptional);
  r.number("z_max_m", p.z_max_m, Need::kRequired);
  read_colour(r, "colour", p.colour);
  read_enum(r, "texture", kTextures, p.texture, Need::kOptional);
}

void read_obstacle(const json& j, const std::string& path, Obstacle& o, std::string& err) {
  ObjectReader r(
      j, path,
      {"id", "kind", "position_m", "yaw_rad", "parts", "waypoints_m", "speed_m_s", "walker"}, err);
  r.integer("id", o.id, Need::kRequired);
  read_enum(r, "kind", kKinds, o.kind, Need::kRequired);
  r.vec2("position_m", o.position_m, Need::kRequired);
  r.number("yaw_rad", o.yaw_rad, Need::kOptional);
  if (const json* parts = r.member("parts", json::value_t::array, Need::kRequired)) {
    for (std::size_t k = 0; k < parts->size() && r.ok(); ++k) {
      Part p;
      read_part((*parts)[k], r.field("parts") + "[" + std::to_string(k) + "]", p, err);
      o.parts.push_back(p);
    }
  }
  if (const json* wps = r.member("waypoints_m", json::value_t::array, Need::kOptional)) {
    for (std::size_t k = 0; k < wps->size() && r.ok(); ++k) {
      Eigen::Vector2d p;
      json_fields::read_vec2((*wps)[k], r.field("waypoints_m") + "[" + std::to_string(k) + "]", p,
                             err);
      o.waypoints_m.push_back(p);
    }
  }
  r.number("speed_m_s", o.speed_m_s, Need::kOptional);
  read_enum(r, "walker", kWalkers, o.walker, Need::kOptional);
}

World read_world(const json& j, std::string& err) {
  World w;
  ObjectReader r(j, "",
                 {"format", "name", "size_x_m", "size_y_m", "wall_height_m", "start", "goal_m",
                  "goal_radius_m", "seed", "light_level", "obstacles"},
                 err);
  std::string format = kWorldFormat;
  r.text("format", format, Need::kOptional);
  if (r.ok() && format != kWorldFormat) {
    r.fail("format", "unsupported \"" + format + "\" (this build reads \"" + kWorldFormat + "\")");
  }
  r.text("name", w.name, Need::kOptional);
  r.number("size_x_m", w.size_x_m, Need::kRequired);
  r.number("size_y_m", w.size_y_m, Need::kRequired);
  r.number("wall_height_m", w.wall_height_m, Need::kOptional);
  if (const json* s = r.member("start", json::value_t::object, Need::kRequired)) {
    ObjectReader sr(*s, "start", {"x_m", "y_m", "yaw_rad"}, err);
    sr.number("x_m", w.start.x_m, Need::kRequired);
    sr.number("y_m", w.start.y_m, Need::kRequired);
    sr.number("yaw_rad", w.start.yaw_rad, Need::kOptional);
  }
  r.vec2("goal_m", w.goal_m, Need::kRequired);
  r.number("goal_radius_m", w.goal_radius_m, Need::kOptional);
  r.uint64("seed", w.seed, Need::kOptional);
  r.number("light_level", w.light_level, Need::kOptional);
  if (const json* obs = r.member("obstacles", json::value_t::array, Need::kRequired)) {
    for (std::size_t i = 0; i < obs->size() && r.ok(); ++i) {
      Obstacle o;
      read_obstacle((*obs)[i], "obstacles[" + std::to_string(i) + "]", o, err);
      w.obstacles.push_back(std::move(o));
    }
  }
  return w;
}

// Line and column of a byte offset, for parse errors a person can find in an editor.
std::string where(const std::string& text, std::size_t byte) {
  std::size_t line = 1;
  std::size_t col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

ordered_json vec(const Eigen::Vector2d& v) {
  return ordered_json::array({v.x(), v.y()});
}

ordered_json part_json(const Part& p) {
  ordered_json j;
  j["shape"] = p.shape == Part::Shape::kBox ? "box" : "cylinder";
  j["name"] = p.name;
  j["centre_m"] = vec(p.centre_m);
  if (p.shape == Part::Shape::kBox) {
    j["half_extent_m"] = vec(p.half_extent_m);
    j["yaw_rad"] = p.yaw_rad;
  } else {
    j["radius_m"] = p.radius_m;
  }
  j["z_min_m"] = p.z_min_m;
  j["z_max_m"] = p.z_max_m;
  j["colour"] = ordered_json::array({p.colour.r, p.colour.g, p.colour.b});
  j["texture"] = name_of(kTextures, p.texture);
  return j;
}

ordered_json obstacle_json(const Obstacle& o) {
  ordered_json j;
  j["id"] = o.id;
  j["kind"] = name_of(kKinds, o.kind);
  j["position_m"] = vec(o.position_m);
  j["yaw_rad"] = o.yaw_rad;
  if (!o.waypoints_m.empty()) {
    ordered_json wps = ordered_json::array();
    for (const auto& p : o.waypoints_m)
      wps.push_back(vec(p));
    j["waypoints_m"] = wps;
  }
  if (o.speed_m_s != 0.0) j["speed_m_s"] = o.speed_m_s;
  if (o.walker != WalkerBehaviour::kBlind) j["walker"] = name_of(kWalkers, o.walker);
  ordered_json parts = ordered_json::array();
  for (const Part& p : o.parts)
    parts.push_back(part_json(p));
  j["parts"] = parts;
  return j;
}

bool is_flat(const ordered_json& j) {
  if (!j.is_array()) return false;
  for (const auto& e : j) {
    if (e.is_structured()) return false;
  }
  return true;
}

// nlohmann's pretty printer puts every number on its own line; keep [x, y], colours and
// waypoint lists on one line instead.
void dump(const ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const std::string pad2(static_cast<std::size_t>(indent + 2), ' ');
  if (j.is_object()) {
    out += "{\n";
    std::size_t n = 0;
    for (const auto& item : j.items()) {
      out += pad2 + ordered_json(item.key()).dump() + ": ";
      dump(item.value(), indent + 2, out);
      out += ++n < j.size() ? ",\n" : "\n";
    }
    out += pad + "}";
    return;
  }
  if (j.is_array()) {
    const bool inline_list =
        is_flat(j) ||
        std::all_of(j.begin(), j.end(), [](const ordered_json& e) { return is_flat(e); });
    if (j.empty() || inline_list) {
      out += "[";
      for (std::size_t i = 0; i < j.size(); ++i) {
        if (i > 0) out += ", ";
        dump(j[i], indent, out);
      }
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad2;
      dump(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "]";
    return;
  }
  out += j.dump();
}

}  // namespace

LoadResult world_from_json(const std::string& text) {
  LoadResult result;
  try {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      // e.what() repeats the byte offset in nlohmann's wording; a line/column is friendlier.
      const std::string what = e.what();
      const auto colon = what.rfind(": ");
      const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
      const bool truncated = e.byte >= text.size();
      const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
      result.error = std::string("JSON syntax error at ") + where(text, at) + ": " +
                     (truncated ? "unexpected end of text (file truncated?)" : detail);
      return result;
    } catch (const json::exception& e) {
      // Thrown while parsing for values JSON allows but a double cannot hold (1e400).
      const std::string what = e.what();
      const auto bracket = what.find("] ");
      result.error = "JSON value out of range: " +
                     (bracket == std::string::npos ? what : what.substr(bracket + 2));
      return result;
    }
    std::string err;
    World w = read_world(j, err);
    if (err.empty()) err = check_world(w);
    if (!err.empty()) {
      result.error = err;
      return result;
    }
    result.world = std::move(w);
  } catch (const std::exception& e) {
    // Not expected (every access is type-checked first), but the API promises no throw.
    result.error = std::string("internal error while reading the world: ") + e.what();
  }
  return result;
}

LoadResult load_world_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    LoadResult r;
    r.error = "cannot open world file \"" + path + "\": " + std::strerror(errno);
    return r;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  LoadResult r = world_from_json(ss.str());
  if (!r.ok()) r.error = path + ": " + r.error;
  return r;
}

std::string world_to_json(const World& w) {
  ordered_json j;
  j["format"] = kWorldFormat;
  j["name"] = w.name;
  j["size_x_m"] = w.size_x_m;
  j["size_y_m"] = w.size_y_m;
  j["wall_height_m"] = w.wall_height_m;
  j["start"] = {{"x_m", w.start.x_m}, {"y_m", w.start.y_m}, {"yaw_rad", w.start.yaw_rad}};
  j["goal_m"] = vec(w.goal_m);
  j["goal_radius_m"] = w.goal_radius_m;
  j["seed"] = w.seed;
  j["light_level"] = w.light_level;
  ordered_json obs = ordered_json::array();
  for (const Obstacle& o : w.obstacles)
    obs.push_back(obstacle_json(o));
  j["obstacles"] = obs;
  std::string out;
  dump(j, 0, out);
  out += "\n";
  return out;
}

std::string save_world_file(const World& w, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return "cannot write world file \"" + path + "\": " + std::strerror(errno);
  out << world_to_json(w);
  out.close();
  if (!out) return "error writing world file \"" + path + "\"";
  return {};
}

}  // namespace parallax::sim
