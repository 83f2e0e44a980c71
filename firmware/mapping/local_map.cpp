#include "firmware/mapping/local_map.hpp"

#include "firmware/mapping/people_sectors.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace parallax::mapping {

LocalMapConfig local_map_config_for(const config::RobotParams& robot, bool use_subgoal,
                                    double clearance_margin_m) {
  LocalMapConfig c;
  c.grid = grid_config_for(robot);
  c.planner = planner_config_for(robot);
  c.planner.inflation_margin_m = clearance_margin_m;
  c.use_subgoal = use_subgoal;
  c.tracker = person_tracker_config_for(c.grid);
  return c;
}

namespace {

// The tracker sees through the grid's camera, whatever camera fields its own config holds
// (the perception task sets the grid's image width after local_map_config_for()).
PersonTrackerConfig tracker_on_grid_camera(const LocalMapConfig& c) {
  PersonTrackerConfig t = c.tracker;
  const PersonTrackerConfig cam = person_tracker_config_for(c.grid);
  t.image_width_px = cam.image_width_px;
  t.hfov_rad = cam.hfov_rad;
  t.mount_forward_m = cam.mount_forward_m;
  return t;
}

// The forecast takes the people the local map keeps out of the grid.
PeopleForecastConfig forecast_config(const LocalMapConfig& c) {
  PeopleForecastConfig f = c.people;
  f.min_speed_mps = c.walking_min_speed_mps;
  return f;
}

}  // namespace

LocalMap::LocalMap(const LocalMapConfig& c)
    : cfg_(c),
      grid_(c.grid),
      planner_(c.planner),
      tracker_(tracker_on_grid_camera(c)),
      walks_(c.walks),
      forecast_(forecast_config(c)) {}

const PeopleForecast* LocalMap::forecast_people(const GridPose& robot,
                                                const control::ShieldConfig& c) {
  if (!cfg_.track_people) return nullptr;
  forecast_.update(tracker_, robot, c, cfg_.remember_walks ? &walks_ : nullptr, frame_t_s_);
  return &forecast_;
}

void LocalMap::reset() {
  grid_.reset();
  tracker_.reset();
  walks_.reset();
  forecast_.clear();
  frame_t_s_ = 0.0;
  view_ = {};
}

bool LocalMap::walking(const PersonSpan& p) const {
  return p.speed_mps >= cfg_.walking_min_speed_mps;  // spans are of confirmed tracks
}

void LocalMap::add_readings_without_people(const CameraReadings& readings) {
  const std::span<const PersonSpan> people = tracker_.person_spans();
  const double tol = cfg_.person_depth_tolerance_m;
  const std::size_t nb = std::min(readings.band_count, readings.band.size());
  for (std::size_t i = 0; i < nb; ++i) {
    const ColumnReading& b = readings.band[i];
    if (b.free_to) {  // free floor, no obstacle: nobody stands there
      (void)grid_.add_free_column(b.u_left_px, b.u_right_px, b.depth_m);
      continue;
    }
    bool person = false;
    if (b.depth_m > 0.0F) {
      const float lo = std::min(b.u_left_px, b.u_right_px);
      const float hi = std::max(b.u_left_px, b.u_right_px);
      for (const PersonSpan& p : people) {
        if (!walking(p)) continue;
        if (lo <= p.u_right_px && p.u_left_px <= hi && std::fabs(b.depth_m - p.depth_m) <= tol) {
          person = true;
          break;
        }
      }
    }
    if (person) {
      ++counters_.person_columns_cleared;
      (void)grid_.add_clear_column(b.u_left_px, b.u_right_px, b.depth_m);
    } else {
      (void)grid_.add_band_column(b.u_left_px, b.u_right_px, b.depth_m);
    }
  }
  const std::size_t nx = std::min(readings.box_count, readings.boxes.size());
  for (std::size_t i = 0; i < nx; ++i) {
    if (readings.box_kind[i] == BoxKind::kPerson) {
      const ColumnReading& b = readings.boxes[i];
      const float lo = std::min(b.u_left_px, b.u_right_px);
      const float hi = std::max(b.u_left_px, b.u_right_px);
      bool of_walker = false;
      for (const PersonSpan& p : people)
        of_walker = of_walker || (walking(p) && lo <= p.u_right_px && p.u_left_px <= hi);
      if (of_walker) {
        ++counters_.person_boxes_excluded;
        continue;
      }
    }
    (void)grid_.add_box(readings.boxes[i].u_left_px, readings.boxes[i].u_right_px,
                        readings.boxes[i].depth_m);
  }
}

const LocalMapView& LocalMap::update(const CameraReadings& readings, const GridPose& robot,
                                     double t_s, double goal_x_m, double goal_y_m) {
  ++counters_.frames;
  frame_t_s_ = t_s;
  grid_.begin_frame();
  if (cfg_.track_people) {
    tracker_.update(readings, robot, t_s);
    add_readings_without_people(readings);
    const std::uint32_t jumps = grid_.counters().odometry_jumps;
    grid_.integrate(robot, t_s);
    // The grid forgot everything at an odometry jump; the tracks and walks, in the same
    // frame, too.
    if (grid_.counters().odometry_jumps != jumps) {
      tracker_.reset();
      walks_.reset();
    }
    if (cfg_.remember_walks) walks_.update(tracker_, t_s);
  } else {
    grid_.add_readings(readings);
    grid_.integrate(robot, t_s);
  }
  view_.sectors = grid_.sectors(robot);
  if (cfg_.track_people) {
    add_people_to_sectors(view_.sectors, tracker_, robot, grid_.config(),
                          cfg_.walking_min_speed_mps);
    people_closing_speeds(view_.closing_mps, tracker_, robot, grid_.config(),
                          cfg_.walking_min_speed_mps);
  }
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
