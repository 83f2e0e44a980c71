#include "firmware/mapping/local_map.hpp"

namespace parallax::mapping {

LocalMapConfig local_map_config_for(const config::RobotParams& robot, bool use_subgoal,
                                    double clearance_margin_m) {
  LocalMapConfig c;
  c.grid = grid_config_for(robot);
  c.planner = planner_config_for(robot);
  c.planner.inflation_margin_m = clearance_margin_m;
  c.use_subgoal = use_subgoal;
  return c;
}

LocalMap::LocalMap(const LocalMapConfig& c) : cfg_(c), grid_(c.grid), planner_(c.planner) {}

void LocalMap::reset() {
  grid_.reset();
  view_ = {};
}

const LocalMapView& LocalMap::update(const CameraReadings& readings, const GridPose& robot,
                                     double t_s, double goal_x_m, double goal_y_m) {
  ++counters_.frames;
  grid_.begin_frame();
  grid_.add_readings(readings);
  grid_.integrate(robot, t_s);
  view_.sectors = grid_.sectors(robot);
  view_.target_x_m = goal_x_m;
  view_.target_y_m = goal_y_m;
  view_.subgoal_active = false;
  if (!cfg_.use_subgoal) {
    view_.plan = {};
    return view_;
  }
  planner_.set_map(grid_);
  view_.plan = planner_.plan(robot, goal_x_m, goal_y_m);
  if (view_.plan.status == PlanStatus::kNoPath || view_.plan.status == PlanStatus::kStartBlocked) {
    planner_.set_inflation_margin_m(0.0);
    planner_.set_map(grid_);
    const PlanResult tight = planner_.plan(robot, goal_x_m, goal_y_m);
    planner_.set_inflation_margin_m(cfg_.planner.inflation_margin_m);
    if (has_subgoal(tight.status)) {
      view_.plan = tight;
      ++counters_.tight_plans;
    }
  }
  const PlanStatus s = view_.plan.status;
  if (s == PlanStatus::kReached || s == PlanStatus::kPartial) {
    view_.target_x_m = view_.plan.subgoal_x_m;
    view_.target_y_m = view_.plan.subgoal_y_m;
    view_.subgoal_active = true;
    ++counters_.subgoal_frames;
  } else if (!has_subgoal(s)) {
    ++counters_.plan_failures;
  }
  return view_;
}

}  // namespace parallax::mapping
