#include "firmware/mapping/subgoal_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"
#include "tests/unit/mapping/ideal_world.hpp"

namespace parallax::mapping {
namespace {

// Maps drawn directly: a 200 × 200 window of 5 cm whose lower-left cell is world cell
// (-100, -100), so the window spans [-5, 5) m on both axes.
constexpr double kRes = 0.05;
constexpr int kOrigin = -100;

struct Map {
  std::vector<CellState> cells;
  explicit Map(CellState fill = CellState::kFree)
      : cells(static_cast<std::size_t>(kGridCells), fill) {}
  void set(double x, double y, CellState s) {
    const int lx = static_cast<int>(std::floor(x / kRes)) - kOrigin;
    const int ly = static_cast<int>(std::floor(y / kRes)) - kOrigin;
    if (lx < 0 || ly < 0 || lx >= kGridSideCells || ly >= kGridSideCells) return;
    cells[static_cast<std::size_t>(ly * kGridSideCells + lx)] = s;
  }
  // Occupied cells along the segment, one every half cell.
  void wall(double x0, double y0, double x1, double y1) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int n = static_cast<int>(len / (0.5 * kRes)) + 1;
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      set(x0 + t * (x1 - x0), y0 + t * (y1 - y0), CellState::kOccupied);
    }
  }
  void block(double x0, double y0, double x1, double y1) {
    for (double y = y0; y <= y1; y += 0.5 * kRes)
      for (double x = x0; x <= x1; x += 0.5 * kRes)
        set(x, y, CellState::kOccupied);
  }
  void ring(double cx, double cy, double r) {
    for (int k = 0; k < 2000; ++k) {
      const double a = 2.0 * 3.14159265358979 * k / 2000.0;
      set(cx + r * std::cos(a), cy + r * std::sin(a), CellState::kOccupied);
    }
  }
};

std::unique_ptr<SubgoalPlanner> planner_on(const Map& m, const PlannerConfig& c = {}) {
  auto p = std::make_unique<SubgoalPlanner>(c);
  EXPECT_TRUE(p->set_map_cells(m.cells, kOrigin, kOrigin, kRes));
  return p;
}

// The path is 8-connected, unblocked, and starts at the start cell.
void expect_sane_path(const SubgoalPlanner& p) {
  ASSERT_GT(p.path_size(), 0);
  double px = 0.0;
  double py = 0.0;
  p.path_point(0, px, py);
  for (int i = 0; i < p.path_size(); ++i) {
    double x = 0.0;
    double y = 0.0;
    p.path_point(i, x, y);
    EXPECT_FALSE(p.blocked_at(x, y)) << "path cell " << i << " at " << x << ", " << y;
    if (i > 0) {
      EXPECT_LE(std::fabs(x - px), kRes * 1.01) << i;
      EXPECT_LE(std::fabs(y - py), kRes * 1.01) << i;
      EXPECT_GT(std::hypot(x - px, y - py), 0.5 * kRes) << i;
    }
    px = x;
    py = y;
  }
}

// Off the cell boundaries, so that "which cell" is never a rounding question.
constexpr GridPose kStart{0.012, 0.013, 0.0};

TEST(SubgoalPlanner, InflationBlocksTheFootprintAroundAnOccupiedCell) {
  Map m;
  m.set(1.025, 0.025, CellState::kOccupied);  // cell centre (1.025, 0.025)
  auto p = planner_on(m);
  EXPECT_TRUE(p->blocked_at(1.025, 0.025));
  EXPECT_TRUE(p->blocked_at(1.025 + 0.15, 0.025));   // within the 0.20 m footprint
  EXPECT_TRUE(p->blocked_at(1.025 - 0.10, 0.125));   // 0.14 m diagonally
  EXPECT_FALSE(p->blocked_at(1.025 + 0.25, 0.025));  // 0.25 m: clear of it
  EXPECT_FALSE(p->blocked_at(1.025, 0.025 - 0.30));
}

// The inflation margin is a setting of the next set_map(): a gap that the margin closes is
// open on the footprint alone (LocalMap's plan once more when the robot is enclosed).
TEST(SubgoalPlanner, ASmallerInflationMarginOpensAGapAtTheNextMap) {
  Map m;
  m.set(1.025, 0.025, CellState::kOccupied);
  PlannerConfig c;
  c.inflation_margin_m = 0.1;
  auto p = planner_on(m, c);
  const double probe_x = 1.025 + 0.25;  // 0.25 m off: inside 0.20 + 0.10, outside 0.20
  EXPECT_TRUE(p->blocked_at(probe_x, 0.025));
  p->set_inflation_margin_m(0.0);
  EXPECT_TRUE(p->blocked_at(probe_x, 0.025));  // not before the next map
  ASSERT_TRUE(p->set_map_cells(m.cells, kOrigin, kOrigin, kRes));
  EXPECT_FALSE(p->blocked_at(probe_x, 0.025));
  p->set_inflation_margin_m(NAN);  // refused as 0
  EXPECT_EQ(p->config().inflation_margin_m, 0.0);
  p->set_inflation_margin_m(3.0);  // clamped
  EXPECT_EQ(p->config().inflation_margin_m, 0.5);
}

TEST(SubgoalPlanner, AStraightCorridorGivesTheGoalOnTheStraightLine) {
  Map m;
  m.wall(-1.0, 0.6, 4.0, 0.6);
  m.wall(-1.0, -0.6, 4.0, -0.6);
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(r.status, PlanStatus::kStraight);
  EXPECT_DOUBLE_EQ(r.subgoal_x_m, 3.0);
  EXPECT_DOUBLE_EQ(r.subgoal_y_m, 0.013);
  EXPECT_EQ(r.expansions, 0);
  EXPECT_FALSE(r.goal_projected);
}

TEST(SubgoalPlanner, AGoalOffTheWindowIsProjectedOntoItsBorderAlongTheLineToIt) {
  Map m;
  m.wall(-1.0, 0.6, 4.9, 0.6);
  m.wall(-1.0, -0.6, 4.9, -0.6);
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 20.0, 0.013);
  EXPECT_TRUE(r.goal_projected);
  EXPECT_EQ(r.status, PlanStatus::kStraight);
  EXPECT_NEAR(r.goal_x_m, 4.925, 1e-9);  // the centre of the cells inside the outer ring
  EXPECT_NEAR(r.goal_y_m, 0.013, 1e-9);
  // Diagonally off the window: along the line from the robot, not clamped per axis.
  Map open;
  auto q = planner_on(open);
  const PlanResult d = q->plan({0.0, 0.0, 0.0}, 20.0, 10.0);
  EXPECT_TRUE(d.goal_projected);
  EXPECT_NEAR(d.goal_x_m, 4.925, 1e-9);
  EXPECT_NEAR(d.goal_y_m, 4.925 / 2.0, 1e-9);
  EXPECT_EQ(q->counters().goal_projected, 1U);
}

TEST(SubgoalPlanner, AWallAcrossTheCorridorIsPassedByAGapAndTheSubgoalLeadsIntoIt) {
  Map m;
  m.wall(1.5, -3.0, 1.5, 3.0);  // a wall across the way with a 0.6 m gap at y = 1.0–1.6
  for (double y = 1.0; y < 1.6; y += 0.5 * kRes)
    m.set(1.5, y, CellState::kFree);
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  ASSERT_EQ(r.status, PlanStatus::kReached);
  expect_sane_path(*p);
  // The path passes through the gap.
  bool through_gap = false;
  for (int i = 0; i < p->path_size(); ++i) {
    double x = 0.0;
    double y = 0.0;
    p->path_point(i, x, y);
    if (std::fabs(x - 1.525) < 0.03) through_gap = y > 1.0 && y < 1.6;
  }
  EXPECT_TRUE(through_gap);
  // The subgoal is seen from the robot along a free line and heads for the gap (left).
  EXPECT_TRUE(p->line_free(kStart.x_m, kStart.y_m, r.subgoal_x_m, r.subgoal_y_m));
  EXPECT_GT(r.subgoal_y_m, 0.3);
  EXPECT_LE(std::hypot(r.subgoal_x_m - kStart.x_m, r.subgoal_y_m - kStart.y_m),
            p->config().lookahead_m + 2.0 * kRes);
}

// A U-shaped pocket open behind the robot, its closed end between the robot and the goal.
Map pocket() {
  Map m;
  m.wall(1.0, -1.0, 1.0, 1.0);    // the closed end, ahead
  m.wall(-0.8, 1.0, 1.0, 1.0);    // left side
  m.wall(-0.8, -1.0, 1.0, -1.0);  // right side
  return m;
}

TEST(SubgoalPlanner, ADeadEndGivesASubgoalThatLeavesThePocket) {
  const Map m = pocket();
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  ASSERT_EQ(r.status, PlanStatus::kReached);
  expect_sane_path(*p);
  // The straight way is blocked; the subgoal lies behind the robot, toward the opening.
  EXPECT_FALSE(p->line_free(kStart.x_m, kStart.y_m, 3.0, 0.013));
  EXPECT_LT(r.subgoal_x_m, kStart.x_m - 0.3);
  EXPECT_FALSE(p->blocked_at(r.subgoal_x_m, r.subgoal_y_m));
  // The path leaves the pocket: it passes behind the side walls' open end.
  double min_x = 10.0;
  for (int i = 0; i < p->path_size(); ++i) {
    double x = 0.0;
    double y = 0.0;
    p->path_point(i, x, y);
    min_x = std::min(min_x, x);
  }
  EXPECT_LT(min_x, -0.8);
  EXPECT_GT(r.path_length_m, 5.0);
}

TEST(SubgoalPlanner, FollowingTheSubgoalsOutOfTheDeadEndReachesTheGoal) {
  const Map m = pocket();
  auto p = planner_on(m);
  double x = kStart.x_m;
  double y = kStart.y_m;
  int steps = 0;
  for (; steps < 200 && std::hypot(3.0 - x, 0.013 - y) > 0.1; ++steps) {
    const PlanResult r = p->plan({x, y, 0.0}, 3.0, 0.013);
    ASSERT_TRUE(has_subgoal(r.status)) << to_string(r.status) << " at " << x << ", " << y;
    const double dx = r.subgoal_x_m - x;
    const double dy = r.subgoal_y_m - y;
    const double d = std::hypot(dx, dy);
    const double stepm = std::min(0.1, d);
    x += stepm * dx / d;
    y += stepm * dy / d;
    ASSERT_FALSE(p->blocked_at(x, y)) << "step " << steps << " at " << x << ", " << y;
  }
  EXPECT_LT(steps, 120);  // the path is about 7 m: 70 steps of 0.1 m plus the approach
  EXPECT_LE(std::hypot(3.0 - x, 0.013 - y), 0.1);
}

TEST(SubgoalPlanner, ThePreviousPathIsKeptWhenTheOtherWayBecomesSlightlyShorter) {
  // A wall across the way, its two ends equally far: the first plan picks a side. Then the
  // wall's end on the other side is cut back by 0.15 m, making that way a little shorter.
  Map first;
  first.wall(1.5, -1.0, 1.5, 1.0);
  auto side_of = [](const PlanResult& r) { return r.subgoal_y_m > 0.0 ? 1 : -1; };
  PlannerConfig loose;
  loose.path_stickiness = 0.0;
  auto sticky = planner_on(first);
  auto fickle = planner_on(first, loose);
  const PlanResult a = sticky->plan(kStart, 3.0, 0.013);
  const PlanResult b = fickle->plan(kStart, 3.0, 0.013);
  ASSERT_EQ(a.status, PlanStatus::kReached);
  ASSERT_EQ(b.status, PlanStatus::kReached);
  const int side = side_of(a);
  ASSERT_EQ(side_of(b), side);
  Map second;
  second.wall(1.5, side > 0 ? -0.85 : -1.0, 1.5, side > 0 ? 1.0 : 0.85);
  ASSERT_TRUE(sticky->set_map_cells(second.cells, kOrigin, kOrigin, kRes));
  ASSERT_TRUE(fickle->set_map_cells(second.cells, kOrigin, kOrigin, kRes));
  const PlanResult a2 = sticky->plan(kStart, 3.0, 0.013);
  const PlanResult b2 = fickle->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(side_of(a2), side) << "the previous way is kept";
  EXPECT_EQ(side_of(b2), -side) << "without stickiness the shorter way wins";
  // A way that becomes blocked is left whatever the previous path said.
  Map third;
  third.wall(1.5, side > 0 ? -1.0 : -4.9, 1.5, side > 0 ? 4.9 : 1.0);
  ASSERT_TRUE(sticky->set_map_cells(third.cells, kOrigin, kOrigin, kRes));
  const PlanResult a3 = sticky->plan(kStart, 3.0, 0.013);
  ASSERT_TRUE(has_subgoal(a3.status)) << to_string(a3.status);
  EXPECT_EQ(side_of(a3), -side);
}

TEST(SubgoalPlanner, TheBudgetIsHonouredAndThePartialPathIsTheSearchsBestGuess) {
  const Map m = pocket();
  PlannerConfig c;
  c.max_expansions = 300;
  auto p = planner_on(m, c);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(r.status, PlanStatus::kPartial);
  EXPECT_EQ(r.expansions, 300);
  ASSERT_TRUE(has_subgoal(r.status));
  expect_sane_path(*p);
  EXPECT_FALSE(p->blocked_at(r.subgoal_x_m, r.subgoal_y_m));
  EXPECT_TRUE(p->line_free(kStart.x_m, kStart.y_m, r.subgoal_x_m, r.subgoal_y_m));
  // Once the pocket's cells toward the goal are expanded, the partial path (to the open
  // cell of lowest f) already leads out of the pocket, before the goal is found (about
  // 2000 expansions here). A path to the cell of lowest h would end at the far wall.
  c.max_expansions = 1000;
  auto w = planner_on(m, c);
  const PlanResult out = w->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(out.status, PlanStatus::kPartial);
  EXPECT_LT(out.subgoal_x_m, kStart.x_m - 0.3);
  double ex = 0.0;
  double ey = 0.0;
  w->path_point(w->path_size() - 1, ex, ey);
  EXPECT_LT(ex, -0.5);  // the path ends at the pocket's opening, not at its closed end
  EXPECT_EQ(p->counters().by_status[static_cast<std::size_t>(PlanStatus::kPartial)], 1U);
  // A larger budget finds the whole path, within the budget.
  c.max_expansions = 20000;
  auto q = planner_on(m, c);
  const PlanResult full = q->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(full.status, PlanStatus::kReached);
  EXPECT_LE(full.expansions, 20000);
  EXPECT_GT(full.expansions, 300);
  EXPECT_EQ(q->counters().expansions, static_cast<std::uint64_t>(full.expansions));
}

TEST(SubgoalPlanner, TheDefaultBudgetLeavesAClutteredDeadEnd) {
  Map m = pocket();
  for (int k = 0; k < 40; ++k)  // scattered posts of one cell outside the pocket
    m.set(-4.0 + 0.2 * k, (k % 2 == 0 ? 2.0 : -2.0) + 0.3 * std::sin(k), CellState::kOccupied);
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  EXPECT_TRUE(r.status == PlanStatus::kReached || r.status == PlanStatus::kPartial)
      << to_string(r.status);
  EXPECT_LE(r.expansions, p->config().max_expansions);
  EXPECT_LT(r.subgoal_x_m, kStart.x_m);  // out of the pocket first, whatever the budget
}

TEST(SubgoalPlanner, AnEnclosedGoalIsCountedAsNoPathWithoutCrashing) {
  Map m;
  m.ring(3.0, 0.0, 1.0);  // a closed ring, the goal at its centre
  PlannerConfig c;
  c.max_expansions = kGridCells;
  auto p = planner_on(m, c);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_FALSE(has_subgoal(r.status));
  EXPECT_EQ(p->path_size(), 0);
  EXPECT_DOUBLE_EQ(r.subgoal_x_m, 3.0);  // the caller keeps the mission goal
  EXPECT_LE(r.expansions, kGridCells);
  EXPECT_EQ(p->counters().by_status[static_cast<std::size_t>(PlanStatus::kNoPath)], 1U);
  // At the default budget the robot's side is too large to exhaust: a partial path toward
  // the ring, never into it.
  auto q = planner_on(m);
  const PlanResult d = q->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(d.status, PlanStatus::kPartial);
  EXPECT_GT(std::hypot(d.subgoal_x_m - 3.0, d.subgoal_y_m), 1.0);
  // An enclosed robot exhausts its small region quickly.
  Map boxed;
  boxed.ring(0.0, 0.0, 0.8);
  auto b = planner_on(boxed);
  const PlanResult e = b->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(e.status, PlanStatus::kNoPath);
  EXPECT_LT(e.expansions, 2000);
}

TEST(SubgoalPlanner, AGoalInsideAnObstacleMovesToTheNearestFreeCellWithinTheBound) {
  Map m;
  m.block(2.7, -0.3, 3.3, 0.3);  // a 0.6 m block, the goal at its centre
  auto p = planner_on(m);
  const PlanResult r = p->plan(kStart, 3.0, 0.013);
  EXPECT_TRUE(r.goal_relocated);
  ASSERT_TRUE(has_subgoal(r.status)) << to_string(r.status);
  EXPECT_FALSE(p->blocked_at(r.goal_x_m, r.goal_y_m));
  const double moved = std::hypot(r.goal_x_m - 3.0, r.goal_y_m - 0.013);
  EXPECT_LE(moved, p->config().goal_search_radius_m);
  EXPECT_GT(moved, 0.45);               // out of the block and its 0.2 m inflation: ≥ 0.5 m
  EXPECT_LE(r.goal_x_m, 3.025 + 1e-9);  // beside it (nearest), not beyond it
  EXPECT_EQ(p->counters().goal_relocated, 1U);
  // A goal deep inside a 4 m block has no free cell within the bound.
  Map big;
  big.block(1.0, -2.0, 5.0, 2.0);
  auto q = planner_on(big);
  const PlanResult g = q->plan(kStart, 3.0, 0.013);
  EXPECT_EQ(g.status, PlanStatus::kGoalBlocked);
  EXPECT_EQ(q->counters().by_status[static_cast<std::size_t>(PlanStatus::kGoalBlocked)], 1U);
}

TEST(SubgoalPlanner, AStartInsideTheInflationSearchesFromTheNearestFreeCell) {
  Map m;
  m.wall(-2.0, 0.15, 2.0, 0.15);  // a wall 0.14 m to the robot's left
  m.wall(1.0, -2.0, 1.0, 0.15);   // and one ahead, down to it
  auto p = planner_on(m);
  ASSERT_TRUE(p->blocked_at(kStart.x_m, kStart.y_m));
  const PlanResult r = p->plan(kStart, 3.0, -1.0);
  EXPECT_TRUE(r.start_relocated);
  ASSERT_TRUE(has_subgoal(r.status)) << to_string(r.status);
  expect_sane_path(*p);
  double sx = 0.0;
  double sy = 0.0;
  p->path_point(0, sx, sy);
  EXPECT_LE(std::hypot(sx - kStart.x_m, sy - kStart.y_m), p->config().start_search_radius_m);
  // Inside a large block: no free cell near.
  Map big;
  big.block(-2.0, -2.0, 2.0, 2.0);
  auto q = planner_on(big);
  EXPECT_EQ(q->plan(kStart, 3.0, 0.0).status, PlanStatus::kStartBlocked);
}

TEST(SubgoalPlanner, UnknownCellsAreTraversableAtTheirCost) {
  // Everything unknown but a free strip: the straight way across unknown cells is taken (no
  // obstacle), and a search prefers free cells to unknown ones when both reach the goal.
  Map m(CellState::kUnknown);
  auto p = planner_on(m);
  EXPECT_EQ(p->plan(kStart, 3.0, 0.013).status, PlanStatus::kStraight);
  Map w(CellState::kUnknown);
  w.wall(1.5, -0.8, 1.5, 0.8);  // a short wall ahead in unknown
  for (double x = -1.0; x < 4.0; x += 0.5 * kRes)
    for (double y = -1.6; y < -1.0; y += 0.5 * kRes)
      w.set(x, y, CellState::kFree);  // a free lane on the right
  auto q = planner_on(w);
  const PlanResult r = q->plan(kStart, 3.0, 0.013);
  ASSERT_EQ(r.status, PlanStatus::kReached);
  int free_lane = 0;
  for (int i = 0; i < q->path_size(); ++i) {
    double x = 0.0;
    double y = 0.0;
    q->path_point(i, x, y);
    free_lane += y < -1.0 ? 1 : 0;
    if (std::fabs(x - 1.525) < 0.03) {
      EXPECT_LT(y, -1.0) << "passes the wall on the free side";
    }
  }
  EXPECT_GT(free_lane, 10);
}

TEST(SubgoalPlanner, BadInputIsCountedAndNeverCrashes) {
  SubgoalPlanner* none = nullptr;
  auto p = std::make_unique<SubgoalPlanner>();
  none = p.get();
  EXPECT_EQ(none->plan(kStart, 1.0, 0.0).status, PlanStatus::kNoMap);
  Map m;
  EXPECT_FALSE(p->set_map_cells(std::span<const CellState>(m.cells).first(10), 0, 0, kRes));
  EXPECT_FALSE(p->set_map_cells(m.cells, 0, 0, std::nan("")));
  ASSERT_TRUE(p->set_map_cells(m.cells, kOrigin, kOrigin, kRes));
  EXPECT_EQ(p->plan({std::nan(""), 0.0, 0.0}, 1.0, 0.0).status, PlanStatus::kBadInput);
  EXPECT_EQ(p->plan(kStart, INFINITY, 0.0).status, PlanStatus::kBadInput);
  EXPECT_EQ(p->plan({7.0, 0.0, 0.0}, 1.0, 0.0).status, PlanStatus::kStartOutside);
  EXPECT_EQ(p->plan(kStart, 1.0e9, 0.0).status, PlanStatus::kBadInput);
  const PlannerCounters& k = p->counters();
  EXPECT_EQ(k.calls, 5U);
  EXPECT_EQ(k.by_status[static_cast<std::size_t>(PlanStatus::kBadInput)], 3U);
  EXPECT_EQ(k.by_status[static_cast<std::size_t>(PlanStatus::kStartOutside)], 1U);
  PlannerConfig bad;
  bad.lookahead_m = std::nan("");
  bad.max_expansions = -5;
  const PlannerConfig s = sanitized(bad);
  EXPECT_DOUBLE_EQ(s.lookahead_m, PlannerConfig{}.lookahead_m);
  EXPECT_EQ(s.max_expansions, 1);
}

TEST(SubgoalPlanner, ReadsTheOccupancyGridsWallAndPlansAroundIt) {
  auto g = test::make_grid();
  // A wall 1.5 m ahead, seen over 5 frames.
  for (int k = 0; k < 5; ++k)
    test::frame(*g, kStart, 0.1 * k, 1.5);
  auto p = std::make_unique<SubgoalPlanner>();
  p->set_map(*g);
  ASSERT_TRUE(g->occupied_at(1.625, 0.0));
  EXPECT_TRUE(p->blocked_at(1.625, 0.0));
  EXPECT_TRUE(p->blocked_at(1.45, 0.0));   // inflated toward the robot
  EXPECT_FALSE(p->blocked_at(1.0, 0.0));   // free, seen
  EXPECT_FALSE(p->blocked_at(-1.0, 0.0));  // unknown behind: traversable
  const PlanResult r = p->plan(kStart, 4.0, 0.013);
  ASSERT_TRUE(r.status == PlanStatus::kReached || r.status == PlanStatus::kPartial)
      << to_string(r.status);
  expect_sane_path(*p);
  EXPECT_GT(std::fabs(r.subgoal_y_m), 0.3);  // around one end of the wall
}

// Weak evidence (an occupied cell below block_min_logodds: one hit of 0.85 nats) blocks only
// its own cell and makes its footprint's reach dearer; a second look (1.7 nats) inflates it
// as before. With block_min_logodds at 0 one hit already inflates.
TEST(SubgoalPlanner, AWallSeenOnceBlocksOnlyItsOwnCellsUntilSeenAgain) {
  auto g = test::make_grid();
  test::frame(*g, kStart, 0.0, 1.5);
  ASSERT_TRUE(g->occupied_at(1.625, 0.0));
  ASSERT_LT(g->logodds_at(1.625, 0.0), PlannerConfig{}.block_min_logodds);
  auto p = std::make_unique<SubgoalPlanner>();
  p->set_map(*g);
  EXPECT_TRUE(p->blocked_at(1.625, 0.0));  // the cell itself
  EXPECT_FALSE(p->blocked_at(1.45, 0.0));  // its reach: dearer, not blocked
  PlannerConfig every_hit;
  every_hit.block_min_logodds = 0.0;
  auto q = std::make_unique<SubgoalPlanner>(every_hit);
  q->set_map(*g);
  EXPECT_TRUE(q->blocked_at(1.45, 0.0));
  test::frame(*g, kStart, 0.1, 1.5);
  ASSERT_GE(g->logodds_at(1.625, 0.0), PlannerConfig{}.block_min_logodds);
  p->set_map(*g);
  EXPECT_TRUE(p->blocked_at(1.45, 0.0));  // seen twice: inflated
}

// Closed loop on the real grid: the grid fed an ideal band (exact ray–circle depths, as
// GridIdealWorld does) in a U-shaped pocket of posts, the robot inside facing the closed end
// and the goal beyond it. Each frame: grid, set_map, plan, and a unicycle that turns toward
// the subgoal (the mission goal without one) and drives only when facing it.
TEST(SubgoalPlanner, OnTheGridARobotInADeadEndLeavesItAndReachesTheGoal) {
  std::vector<test::Post> world;
  const auto wall = [&world](double x0, double y0, double x1, double y1) {
    const int n = static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 0.1);
    for (int k = 0; k <= n; ++k)
      world.push_back({x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, 0.07});
  };
  wall(1.2, -1.1, 1.2, 1.1);    // the closed end, ahead
  wall(-1.0, 1.1, 1.2, 1.1);    // left side
  wall(-1.0, -1.1, 1.2, -1.1);  // right side
  const double goal_x = 3.5;
  const double goal_y = 0.1;
  auto g = test::make_grid();
  auto p = std::make_unique<SubgoalPlanner>();
  const GridConfig& gc = g->config();
  GridPose pose{0.012, 0.013, 0.0};
  std::vector<float> band(static_cast<std::size_t>(gc.image_width_px));
  double min_clearance = 10.0;
  double min_x = 10.0;
  int frames = 0;
  int with_subgoal = 0;
  bool reached = false;
  for (; frames < 900 && !reached; ++frames) {
    test::ideal_band(world, gc, pose, [&](int u, double depth_m) {
      band[static_cast<std::size_t>(u)] = static_cast<float>(depth_m);
    });
    g->begin_frame();
    g->add_band(band, 1);
    g->integrate(pose, 0.1 * frames);
    p->set_map(*g);
    const PlanResult r = p->plan(pose, goal_x, goal_y);
    with_subgoal += has_subgoal(r.status) && r.status != PlanStatus::kStraight ? 1 : 0;
    const double tx = has_subgoal(r.status) ? r.subgoal_x_m : goal_x;
    const double ty = has_subgoal(r.status) ? r.subgoal_y_m : goal_y;
    const double err =
        std::remainder(std::atan2(ty - pose.y_m, tx - pose.x_m) - pose.yaw_rad, 2.0 * M_PI);
    const double w = std::clamp(2.0 * err, -2.0, 2.0);
    const double v = std::fabs(err) < 0.15 ? 0.3 : 0.0;
    pose.yaw_rad += w * 0.1;
    pose.x_m += v * 0.1 * std::cos(pose.yaw_rad);
    pose.y_m += v * 0.1 * std::sin(pose.yaw_rad);
    for (const test::Post& c : world) {
      const double cl = std::hypot(pose.x_m - c.x_m, pose.y_m - c.y_m) - c.r_m;
      min_clearance = std::min(min_clearance, cl);
    }
    min_x = std::min(min_x, pose.x_m);
    reached = std::hypot(goal_x - pose.x_m, goal_y - pose.y_m) < 0.3;
  }
  EXPECT_TRUE(reached) << "after " << frames << " frames at " << pose.x_m << ", " << pose.y_m;
  // No shield here, and the camera sees a post from one side only: the blocked zone is
  // inflated from the surface cells seen, so on the side not yet seen it can fall short by
  // up to the post's diameter. Measured: the footprint (0.20 m) came within 0.159 m of the
  // pocket's corner post while rounding it (an inflation margin of 0.05 m gives 0.212 m but
  // closes the 0.4 m gaps of the benchmark's course). Stopping short of contact is the
  // shield's rollout against the grid, not the planner's.
  EXPECT_GT(min_clearance, 0.15) << "the footprint overlapped a post by more than 5 cm";
  // 33 s measured; without the path stickiness the subgoal flipped between the two ways
  // around the pocket every few frames and the same drive took 79 s.
  EXPECT_LT(frames, 450);
  EXPECT_GT(with_subgoal, 10);  // the straight way was blocked for a while
  EXPECT_LT(min_x, -1.0);       // out through the pocket's opening, behind the start
}

TEST(SubgoalPlanner, TheGridsWindowCopyMatchesItsCellsAfterTheWindowHasWrapped) {
  auto g = test::make_grid();
  GridPose pose = kStart;
  for (int k = 0; k < 60; ++k) {  // 3.4 m diagonally: the storage offsets wrap
    test::frame(*g, pose, 0.1 * k, 1.0 + 0.05 * (k % 20));
    pose.x_m -= 0.04;
    pose.y_m += 0.04;
    pose.yaw_rad += 0.1;
  }
  ASSERT_GT(g->occupied_cells(), 50);
  std::vector<std::int8_t> out(static_cast<std::size_t>(kGridCells), 99);
  ASSERT_TRUE(g->copy_window_units(out));
  int mismatches = 0;
  for (int ly = 0; ly < kGridSideCells; ++ly)
    for (int lx = 0; lx < kGridSideCells; ++lx)
      mismatches +=
          out[static_cast<std::size_t>(ly) * kGridSideCells + static_cast<std::size_t>(lx)] !=
                  g->cell_units(lx, ly)
              ? 1
              : 0;
  EXPECT_EQ(mismatches, 0);
  EXPECT_FALSE(g->copy_window_units(std::span<std::int8_t>(out).first(10)));
}

TEST(SubgoalPlanner, NothingIsAllocatedAfterConstruction) {
  ASSERT_TRUE(core::heap_monitor_active());
  auto g = test::make_grid();
  auto p = std::make_unique<SubgoalPlanner>();
  Map m = pocket();
  const core::HeapRegion region;
  int with_subgoal = 0;
  GridPose pose = kStart;
  for (int k = 0; k < 100; ++k) {
    test::frame(*g, pose, 0.1 * k, 1.0 + 0.02 * (k % 50));
    pose.yaw_rad += 0.05;
    p->set_map(*g);
    with_subgoal += has_subgoal(p->plan(pose, 4.0, 1.0).status) ? 1 : 0;
    (void)p->set_map_cells(m.cells, kOrigin, kOrigin, kRes);
    with_subgoal += has_subgoal(p->plan(pose, 3.0, 0.013).status) ? 1 : 0;
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(with_subgoal, 200);
}

}  // namespace
}  // namespace parallax::mapping
