#include "firmware/mapping/grid_snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace parallax::mapping {

bool take_grid_snapshot(const OccupancyGrid& grid, double t_s, const GridPose& pose,
                        GridSnapshot& out) {
  if (!grid.copy_window_units(out.units)) return false;
  out.t_s = t_s;
  out.pose = pose;
  out.origin_ix = grid.origin_ix();
  out.origin_iy = grid.origin_iy();
  out.resolution_m = grid.config().resolution_m;
  out.occupied_units = grid.occupied_units();
  return true;
}

GridSnapshots::GridSnapshots(double every_s) {
  if (std::isfinite(every_s) && every_s > 0.0) {
    every_s_ = std::clamp(every_s, kMinGridSnapshotEvery_s, kMaxGridSnapshotEvery_s);
  }
}

bool GridSnapshots::after_frame(const OccupancyGrid& grid, double t_s, const GridPose& pose) {
  if (!enabled() || !std::isfinite(t_s)) return false;
  if (!started_) {
    started_ = true;
    next_due_s_ = t_s + every_s_;
    return false;
  }
  if (t_s < next_due_s_) return false;
  // From this frame, not from the due time: two snapshots are always every_s apart.
  next_due_s_ = t_s + every_s_;
  if (count_ >= shots_.size()) {
    ++missed_;
    return false;
  }
  if (!take_grid_snapshot(grid, t_s, pose, shots_[count_])) return false;
  ++count_;
  return true;
}

namespace {

// A path DIR/STEM.EXT in `buf`; false when it does not fit.
bool file_path(char* buf, std::size_t n, const char* dir, const char* stem, const char* ext) {
  const int k = std::snprintf(buf, n, "%s/%s.%s", dir, stem, ext);
  return k > 0 && static_cast<std::size_t>(k) < n;
}

bool write_pgm(const char* path, const GridSnapshot& s) {
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) return false;
  bool ok = std::fprintf(f, "P5\n%d %d\n255\n", kGridSideCells, kGridSideCells) > 0;
  std::array<unsigned char, kGridSideCells> row{};
  for (int r = 0; r < kGridSideCells && ok; ++r) {
    const auto first = static_cast<std::size_t>(kGridSideCells - 1 - r) * row.size();
    for (std::size_t lx = 0; lx < row.size(); ++lx)
      row[lx] = static_cast<unsigned char>(s.units[first + lx] + 128);
    ok = std::fwrite(row.data(), 1, row.size(), f) == row.size();
  }
  return std::fclose(f) == 0 && ok;
}

bool write_sidecar(const char* path, const char* pgm_name, const GridSnapshot& s,
                   double mission_start_s, const char* kind) {
  int occupied = 0;
  int free_cells = 0;
  for (const std::int8_t u : s.units) {
    occupied += u >= s.occupied_units ? 1 : 0;
    free_cells += u < 0 ? 1 : 0;
  }
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) return false;
  const bool ok =
      std::fprintf(
          f,
          "{\n  \"format\": \"parallax-grid 1\",\n  \"kind\": \"%s\",\n  \"pgm\": \"%s\",\n"
          "  \"frame\": \"odometry\",\n  \"t_s\": %.4f,\n  \"mission_t_s\": %.4f,\n"
          "  \"resolution_m\": %.6g,\n  \"width_cells\": %d,\n  \"height_cells\": %d,\n"
          "  \"origin_m\": [%.6f, %.6f],\n  \"origin_cell\": [%d, %d],\n"
          "  \"rows\": \"top row first: the highest y\",\n"
          "  \"pixel_offset\": 128,\n  \"logodds_unit_nats\": %.6g,\n"
          "  \"occupied_units\": %d,\n  \"occupied_logodds\": %.6g,\n"
          "  \"free_below_units\": 0,\n  \"occupied_cells\": %d,\n  \"free_cells\": %d,\n"
          "  \"pose\": [%.4f, %.4f, %.4f]\n}\n",
          kind, pgm_name, s.t_s, s.t_s - mission_start_s, s.resolution_m, kGridSideCells,
          kGridSideCells, s.origin_ix * s.resolution_m, s.origin_iy * s.resolution_m, s.origin_ix,
          s.origin_iy, kLogOddsUnit, s.occupied_units, s.occupied_units * kLogOddsUnit, occupied,
          free_cells, s.pose.x_m, s.pose.y_m, s.pose.yaw_rad) > 0;
  return std::fclose(f) == 0 && ok;
}

}  // namespace

bool write_grid_files(const char* dir, const char* stem, const GridSnapshot& s,
                      double mission_start_s, const char* kind) {
  std::array<char, 512> pgm{};
  std::array<char, 512> json{};
  std::array<char, 160> pgm_name{};
  if (!file_path(pgm.data(), pgm.size(), dir, stem, "pgm") ||
      !file_path(json.data(), json.size(), dir, stem, "json")) {
    return false;
  }
  const int k = std::snprintf(pgm_name.data(), pgm_name.size(), "%s.pgm", stem);
  if (k <= 0 || static_cast<std::size_t>(k) >= pgm_name.size()) return false;
  return write_pgm(pgm.data(), s) &&
         write_sidecar(json.data(), pgm_name.data(), s, mission_start_s, kind);
}

}  // namespace parallax::mapping
