// A subgoal planner on the rolling occupancy grid: a weighted A* search (8-connected,
// octile heuristic × heuristic_weight) from the robot toward the mission goal over the
// grid's cells inflated by the robot's footprint, with a fixed node-expansion budget per
// call, and the subgoal read from the path found: the first path point beyond a lookahead
// distance, or the last one the robot still sees along a free straight line.
// docs/subgoal-planner.md describes it.
//
// Per call (at every decision, see the docs' "Replanning"):
//   1. set_map(grid): a snapshot of the grid's window, classified per cell as blocked
//      (within the footprint radius of an occupied cell), near (within a further
//      near_margin_m, dearer), unknown (dearer) or free; the previous call's path is marked
//      cheaper (path_stickiness). Cells off the window, and its outer ring, are blocked.
//   2. plan(robot, goal): the goal is projected onto the window's border along the line
//      from the robot when it lies off the window; a start or goal in a blocked cell moves to
//      the nearest unblocked cell within a bound. If the straight line from the start to the
//      goal crosses no blocked cell, the goal is the subgoal and no search runs. Otherwise
//      A* runs for at most max_expansions; when the budget runs out the path leads to the
//      open list's top, the cell with the lowest f = g + h (a partial path; the next call
//      starts afresh on the next frame's map, no search state is carried between calls).
//
// Fixed capacity: every array is a member sized by kGridCells (about 850 KB: construct the
// planner once at init, statically or on the heap). No allocation, no exceptions; every
// loop is bounded by the grid's cell count, the expansion budget or the fixed offset lists.
// Single-threaded: one task owns a planner.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "firmware/config/robot_params.hpp"
#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping {

// Largest inflation (footprint + near margin) and relocation radius, in cells: the fixed
// sizes of the disc and offset tables. Larger radii are clamped (at 5 cm: 0.8 m and 1.5 m).
inline constexpr int kMaxInflateCells = 16;
inline constexpr int kMaxRelocateCells = 30;
inline constexpr int kRelocateOffsets = (2 * kMaxRelocateCells + 1) * (2 * kMaxRelocateCells + 1);

struct PlannerConfig {
  // Cells whose centre lies within this of an occupied cell's centre are blocked: the
  // robot's footprint circle (the robot description), plus planning margin.
  double footprint_radius_m = config::kDefaultRobot.chassis.footprint_radius_m;
  double inflation_margin_m = 0.0;  // added to the footprint, [0, 0.5]
  // Cells within a further near_margin_m of the blocked zone cost (1 + near_penalty) per
  // step: paths keep off obstacles where there is room, and still pass a narrow gap.
  double near_margin_m = 0.15;
  double near_penalty = 1.0;
  // Unknown cells (never seen, or faded back) are traversable at (1 + unknown_penalty) per
  // step: the camera sees 70°, so most of the window is unknown and must be plannable.
  double unknown_penalty = 1.0;
  // Node expansions per plan() call, [1, kGridCells].
  int max_expansions = 12000;
  // The heuristic (octile distance, cost 1 per cell) times this, [1, 5]: 1 is A* proper
  // (cheapest path, but with most of the window unknown at cost 2 it floods every cell of
  // f below twice the distance); w > 1 is weighted A*, a path at most w times the cheapest
  // found with far fewer expansions.
  double heuristic_weight = 1.5;
  // The previous call's path, carried into the next map: its cells cost (1 − stickiness) ×
  // their class's cost, [0, 0.9], so that of two nearly equal ways (around either side of an
  // obstacle) the one already taken stays chosen instead of flipping with every frame.
  double path_stickiness = 0.3;
  // An occupied cell whose log-odds (nats) is below this is weak evidence (seen once, or
  // faded): it blocks only itself and makes its footprint's reach dearer (near) instead of
  // blocking it, so that a gap narrowed by the stereo depth's scatter is still planned
  // through; the grid shield, which reads every occupied cell, still keeps the robot off
  // it. At or below the grid's occupied threshold every occupied cell blocks. [0, 10]
  double block_min_logodds = 1.5;
  // The subgoal: the first path point at least this far from the robot (m)...
  double lookahead_m = 1.2;
  // ...unless the straight line to it crosses a blocked cell earlier.
  // A start in a blocked cell searches from the nearest unblocked cell within this (m).
  double start_search_radius_m = 0.5;
  // A goal in a blocked cell is replaced by the nearest unblocked cell within this (m).
  double goal_search_radius_m = 1.0;
};

// `c` with every field finite and in range (non-finite values take the default).
PlannerConfig sanitized(const PlannerConfig& c);
// The footprint of `robot`, the other fields at their defaults.
PlannerConfig planner_config_for(const config::RobotParams& robot);

// Outcome of one plan() call. The first three give a subgoal; the others do not, and the
// caller keeps steering toward the mission goal.
enum class PlanStatus : std::uint8_t {
  kStraight,      // the straight line to the goal is free: the subgoal is the goal
  kReached,       // a path to the goal was found
  kPartial,       // the budget ran out: path to the open cell of lowest f
  kNoMap,         // no set_map() yet
  kBadInput,      // robot pose or goal not finite (or beyond kMaxAbsCoordinate_m)
  kStartOutside,  // the robot is off the map's window
  kStartBlocked,  // no unblocked cell within start_search_radius_m of the robot
  kGoalBlocked,   // no unblocked cell within goal_search_radius_m of the goal
  kNoPath,        // the search ran out of cells: the goal is enclosed (or the robot is)
};
inline constexpr int kPlanStatusCount = 9;
[[nodiscard]] const char* to_string(PlanStatus s);
[[nodiscard]] constexpr bool has_subgoal(PlanStatus s) {
  return s == PlanStatus::kStraight || s == PlanStatus::kReached || s == PlanStatus::kPartial;
}

struct PlanResult {
  PlanStatus status = PlanStatus::kNoMap;
  // The subgoal in the odometry frame (valid when has_subgoal(status)); otherwise the
  // mission goal as given.
  double subgoal_x_m = 0.0;
  double subgoal_y_m = 0.0;
  // The goal the search aimed at: projected onto the window, moved off a blocked cell.
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
  bool goal_projected = false;   // the goal was off the window
  bool goal_relocated = false;   // the goal was in a blocked cell
  bool start_relocated = false;  // the robot was in a blocked cell
  int expansions = 0;            // nodes expanded by this call, ≤ max_expansions
  int path_cells = 0;            // cells of the path found (0 without a search)
  double path_length_m = 0.0;
};

// Totals since construction, per outcome and event, for the telemetry.
struct PlannerCounters {
  std::uint32_t calls = 0;
  std::array<std::uint32_t, kPlanStatusCount> by_status{};  // indexed by PlanStatus
  std::uint32_t goal_projected = 0;
  std::uint32_t goal_relocated = 0;
  std::uint32_t start_relocated = 0;
  std::uint64_t expansions = 0;
};

class SubgoalPlanner {
 public:
  explicit SubgoalPlanner(const PlannerConfig& c = {});

  // Snapshot and inflate the grid's current window (bounded by the window's cells and the
  // occupied cells' discs).
  void set_map(const OccupancyGrid& grid);
  // The same from per-cell states of a side × side window in row-major order (index
  // ly·side + lx, lx along x), whose lower-left cell is world cell (origin_ix, origin_iy)
  // of res_m: for other map sources and tests. Returns false (map unchanged) when the span
  // does not hold kGridCells states or res_m is not positive and finite.
  bool set_map_cells(std::span<const CellState> cells, int origin_ix, int origin_iy, double res_m);

  // The inflation margin the next set_map() uses (clamped to [0, 0.5] m; non-finite: 0).
  void set_inflation_margin_m(double margin_m);

  // Plan from the robot's axle centre toward (goal_x_m, goal_y_m), both in the odometry frame.
  PlanResult plan(const GridPose& robot, double goal_x_m, double goal_y_m);

  // The path of the last plan() that searched, from the start cell to its end: cell centres
  // in the odometry frame (for drawing and tests). Empty after kStraight and failures.
  [[nodiscard]] int path_size() const { return path_count_; }
  void path_point(int i, double& x_m, double& y_m) const;
  // True when (x_m, y_m) lies in a blocked cell of the current map (or off its window).
  [[nodiscard]] bool blocked_at(double x_m, double y_m) const;
  // True when the segment crosses no blocked cell of the current map (both ends on it).
  [[nodiscard]] bool line_free(double x0_m, double y0_m, double x1_m, double y1_m) const;
  [[nodiscard]] const PlannerCounters& counters() const { return counters_; }
  [[nodiscard]] const PlannerConfig& config() const { return cfg_; }

 private:
  static constexpr std::uint8_t kBlocked = 1, kNear = 2, kUnknownCell = 4, kOccupiedCell = 8,
                                kPreviousPath = 16, kWeakCell = 32;
  struct HeapEntry {  // the open list holds its key beside the cell: no lookup per compare
    float f = 0.0F;
    std::uint16_t cell = 0;
  };
  struct Offset {
    std::int8_t dx = 0;
    std::int8_t dy = 0;
  };
  void classify_from_occupied();
  void stamp(int lx, int ly, const std::array<int, 2 * kMaxInflateCells + 1>& half_width,
             int radius, std::uint8_t flag);
  [[nodiscard]] bool local_cell(double x_m, double y_m, int& lx, int& ly) const;
  [[nodiscard]] bool nearest_unblocked(int lx, int ly, int radius_cells, int toward,
                                       int& out) const;
  [[nodiscard]] bool cells_line_free(int a, int b) const;
  void project_to_window(double sx, double sy, double& gx, double& gy) const;
  PlanStatus search(int start, int goal, int& end_cell, int& expansions);
  void store_path(int end_cell, PlanResult& r);
  void pick_subgoal(int start, const GridPose& robot, double gx, double gy, PlanResult& r) const;
  void heap_push(int cell, float f);
  int heap_pop();
  void heap_up(int pos, HeapEntry e);
  void heap_down(int pos, HeapEntry e);
  void cell_centre(int cell, double& x_m, double& y_m) const;
  PlanResult finish(PlanResult r);

  PlannerConfig cfg_;
  bool has_map_ = false;
  double res_ = 0.05;
  int ox_ = 0, oy_ = 0;
  int block_r_ = 0, near_r_ = 0;
  std::array<int, 2 * kMaxInflateCells + 1> block_half_{};
  std::array<int, 2 * kMaxInflateCells + 1> near_half_{};
  std::array<float, 32> step_mult_{};  // per class flags: cost multiplier of a step
  int relocate_count_ = 0;
  std::array<Offset, kRelocateOffsets> relocate_{};  // sorted by distance
  PlannerCounters counters_{};

  std::array<std::int8_t, kGridCells> units_{};  // set_map()'s copy of the grid's window
  std::array<std::uint8_t, kGridCells> cls_{};
  // Search state, valid for a cell only when its mark is this search's (no clearing per
  // call): mark_ == 2·gen_ open, 2·gen_ + 1 closed.
  std::uint16_t gen_ = 0;
  std::array<std::uint16_t, kGridCells> mark_{};
  std::array<float, kGridCells> g_{};
  std::array<std::uint8_t, kGridCells> parent_dir_{};  // 0..7, kNoParent at the start
  std::array<std::uint16_t, kGridCells> heap_pos_{};
  std::array<HeapEntry, kGridCells> heap_{};
  int heap_size_ = 0;
  int goal_lx_ = 0, goal_ly_ = 0;
  std::array<std::uint16_t, kGridCells> path_{};
  int path_count_ = 0;
  // The window origin and resolution the path's cell indices refer to.
  int path_ox_ = 0, path_oy_ = 0;
  double path_res_ = 0.0;
};

}  // namespace parallax::mapping
