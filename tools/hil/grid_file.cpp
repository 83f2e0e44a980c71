#include "tools/hil/grid_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "tools/hil/json_lookup.hpp"

namespace parallax::hil {

namespace fs = std::filesystem;

GridCell FirmwareGrid::cell(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= width || iy >= height) return GridCell::kUnknown;
  const int u = units[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width) +
                      static_cast<std::size_t>(ix)];
  if (u >= occupied_units) return GridCell::kOccupied;
  return u < 0 ? GridCell::kFree : GridCell::kUnknown;
}

namespace {

// The next whitespace-separated token of a PGM header (comments skipped).
bool pgm_token(const std::string& s, std::size_t& at, long& value) {
  while (at < s.size()) {
    if (s[at] == '#') {
      while (at < s.size() && s[at] != '\n')
        ++at;
    } else if (std::isspace(static_cast<unsigned char>(s[at])) != 0) {
      ++at;
    } else {
      break;
    }
  }
  const std::size_t start = at;
  while (at < s.size() && std::isdigit(static_cast<unsigned char>(s[at])) != 0)
    ++at;
  if (at == start) return false;
  value = std::stol(s.substr(start, at - start));
  return true;
}

}  // namespace

std::optional<FirmwareGrid> read_grid_file(const std::string& json_path, std::string& error) {
  std::ifstream jf(json_path);
  const nlohmann::json j = nlohmann::json::parse(jf, nullptr, false);
  if (!j.is_object() || j.value("format", "") != "parallax-grid 1") {
    error = json_path + ": not a parallax-grid 1 sidecar";
    return std::nullopt;
  }
  FirmwareGrid g;
  g.stem = fs::path(json_path).stem().string();
  g.kind = j.value("kind", "");
  g.frame = j.value("frame", "");
  g.t_s = number_or(j, {"t_s"}, 0.0);
  g.mission_t_s = number_or(j, {"mission_t_s"}, g.t_s);
  g.resolution_m = number_or(j, {"resolution_m"}, 0.0);
  g.width = static_cast<int>(number_or(j, {"width_cells"}, 0.0));
  g.height = static_cast<int>(number_or(j, {"height_cells"}, 0.0));
  g.occupied_units = static_cast<int>(number_or(j, {"occupied_units"}, 0.0));
  g.logodds_unit_nats = number_or(j, {"logodds_unit_nats"}, 0.05);
  const int offset = static_cast<int>(number_or(j, {"pixel_offset"}, 128.0));
  if (const nlohmann::json* o = find_any(j, {"origin_m"}); o && o->is_array() && o->size() == 2) {
    g.origin_x_m = (*o)[0].get<double>();
    g.origin_y_m = (*o)[1].get<double>();
  }
  if (const nlohmann::json* p = find_any(j, {"pose"}); p && p->is_array() && p->size() == 3) {
    for (std::size_t i = 0; i < 3; ++i)
      g.pose[i] = (*p)[i].get<double>();
  }
  if (!(g.resolution_m > 0.0) || g.width <= 0 || g.height <= 0) {
    error = json_path + ": no resolution or size";
    return std::nullopt;
  }
  const fs::path pgm_path = fs::path(json_path).parent_path() / j.value("pgm", g.stem + ".pgm");
  std::ifstream pf(pgm_path, std::ios::binary);
  const std::string pgm{std::istreambuf_iterator<char>(pf), std::istreambuf_iterator<char>()};
  std::size_t at = 2;
  long w = 0, h = 0, maxval = 0;
  if (pgm.size() < 2 || pgm.compare(0, 2, "P5") != 0 || !pgm_token(pgm, at, w) ||
      !pgm_token(pgm, at, h) || !pgm_token(pgm, at, maxval) || maxval != 255 || at >= pgm.size()) {
    error = pgm_path.string() + ": not a binary 8-bit PGM";
    return std::nullopt;
  }
  ++at;  // the one whitespace byte after maxval
  if (w != g.width || h != g.height ||
      pgm.size() - at != static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    error = pgm_path.string() + ": size disagrees with the sidecar";
    return std::nullopt;
  }
  g.units.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (long r = 0; r < h; ++r) {
    const long iy = h - 1 - r;  // the top row is the highest y
    for (long c = 0; c < w; ++c) {
      const auto px = static_cast<unsigned char>(pgm[at + static_cast<std::size_t>(r * w + c)]);
      g.units[static_cast<std::size_t>(iy * w + c)] = static_cast<std::int8_t>(px - offset);
    }
  }
  return g;
}

std::vector<FirmwareGrid> read_grid_dir(const std::string& dir) {
  std::vector<FirmwareGrid> out;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    std::string err;
    if (auto g = read_grid_file(e.path().string(), err)) out.push_back(std::move(*g));
  }
  std::sort(out.begin(), out.end(), [](const FirmwareGrid& a, const FirmwareGrid& b) {
    const bool a_end = a.kind == "end", b_end = b.kind == "end";
    if (a_end != b_end) return b_end;
    return a.t_s < b.t_s;
  });
  return out;
}

}  // namespace parallax::hil
