#include "firmware/app/perception_task.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace parallax::app {

namespace {

template <class... Args>
PerceptionTask::InitError init_error(const char* format, Args... args) {
  PerceptionTask::InitError e;
  std::snprintf(e.message.data(), e.message.size(), format, args...);
  if (e.message[0] == '\0') e.message[0] = '?';
  return e;
}

static_assert(channels::kDecisionPeople >= mapping::kMaxTracks,
              "a decision carries every track the person tracker can hold");

// The tracker's live tracks into the decision (people_tracked false when it does not run).
void publish_people(const mapping::LocalMap* map, channels::Decision& d) {
  d.people_tracked = map != nullptr && map->config().track_people;
  d.people_kept = 0;
  if (!d.people_tracked) return;
  const mapping::TrackerCounters& c = map->tracker().counters();
  d.people_refused = {c.nonfinite_depth, c.depth_out_of_range + c.bad_column,
                      c.detections_dropped + c.births_dropped, c.jumps_refused};
  for (const mapping::Track& t : map->tracker().tracks()) {
    if (d.people_kept >= d.people.size()) break;
    d.people[d.people_kept++] = {t.id,
                                 static_cast<float>(t.x_m()),
                                 static_cast<float>(t.y_m()),
                                 static_cast<float>(t.vx_mps()),
                                 static_cast<float>(t.vy_mps()),
                                 static_cast<float>(t.position_sigma_m()),
                                 t.confirmed()};
  }
}

}  // namespace

PerceptionTask::PerceptionTask(const PerceptionConfig& config, hal::Clock& clock,
                               hal::Clock& profiling_clock, hal::StereoCamera& camera,
                               exec::DoubleBuffer<Decision>& decisions,
                               exec::DoubleBuffer<CameraHealth>& health,
                               const exec::DoubleBuffer<PoseSample>& pose)
    : cfg_(config),
      clock_(clock),
      prof_(profiling_clock),
      camera_(camera),
      decisions_out_(decisions),
      health_out_(health),
      pose_in_(pose) {}

PerceptionTask::InitError PerceptionTask::init(const perception::Model& model,
                                               const perception::StereoCalibration& calibration,
                                               const control::Policy& policy) {
  geometry_ = camera_.geometry();
  if (geometry_.width_px == 0 || geometry_.height_px == 0 ||
      geometry_.width_px > kMaxFrameWidthPx || geometry_.height_px > kMaxFrameHeightPx) {
    return init_error("camera geometry %ux%u is outside the supported 1..%ux1..%u",
                      geometry_.width_px, geometry_.height_px, kMaxFrameWidthPx, kMaxFrameHeightPx);
  }
  if (calibration.width_px != geometry_.width_px || calibration.height_px != geometry_.height_px) {
    return init_error("calibration is for %dx%d images, the camera delivers %ux%u",
                      calibration.width_px, calibration.height_px, geometry_.width_px,
                      geometry_.height_px);
  }
  if (const perception::FramePipeline::InitError e =
          pipeline_.init(model, calibration, cfg_.depth_mode);
      !e.ok()) {
    return init_error("%s", e.message.data());
  }
  if (cfg_.detect_parallel != nullptr) {
    if (const perception::FramePipeline::InitError e =
            pipeline_.set_parallel(cfg_.detect_parallel, cfg_.detect_min_split_macs);
        !e.ok()) {
      return init_error("%s", e.message.data());
    }
  }
  if (!policy.loaded()) return init_error("policy not loaded");
  const std::uint32_t flags =
      control::policy_flags(cfg_.use_memory, cfg_.use_shield, cfg_.use_grid, cfg_.use_subgoal,
                            cfg_.map.track_people, cfg_.use_motion);
  if (!control::policy_flags_consistent(flags)) {
    return init_error(
        "state source: memory %s, grid %s, subgoal %s, people %s, motion %s contradict each "
        "other (one sector source; subgoal, people need the grid; motion needs people)",
        cfg_.use_memory ? "on" : "off", cfg_.use_grid ? "on" : "off",
        cfg_.use_subgoal ? "on" : "off", cfg_.map.track_people ? "on" : "off",
        cfg_.use_motion ? "on" : "off");
  }
  if (const control::PolicyStatus s = policy.check_compatible(cfg_.state, cfg_.actions, flags);
      s != control::PolicyStatus::kOk) {
    return init_error(
        "policy does not match the firmware (memory %s, grid %s, subgoal %s, motion state %s, "
        "shield %s): %s",
        cfg_.use_memory ? "on" : "off", cfg_.use_grid ? "on" : "off",
        cfg_.use_subgoal ? "on" : "off", cfg_.use_motion ? "on" : "off",
        cfg_.use_shield ? "on" : "off", control::to_string(s));
  }
  if (cfg_.use_grid) {
    cfg_.map.use_subgoal = cfg_.use_subgoal;
    cfg_.map.grid.image_width_px = geometry_.width_px;
    cfg_.map.grid.stereo_baseline_m = calibration.baseline_m;
    map_ = std::make_unique<mapping::LocalMap>(cfg_.map);
    if (cfg_.grid_snapshot_every_s > 0.0) {
      snapshots_ = std::make_unique<mapping::GridSnapshots>(cfg_.grid_snapshot_every_s);
    }
  }
  policy_ = &policy;
  control::SectorMemoryConfig mc = cfg_.memory;
  mc.image_width_px = geometry_.width_px;
  mc.max_range_m = cfg_.state.max_range_m;
  // A frame clears only what both eyes see (sector_memory.hpp): the rig's own baseline.
  mc.stereo_baseline_m = calibration.baseline_m;
  memory_ = control::SectorMemory(mc);
  // The shield's memory and views, as the DQN tool's environment keeps them
  // (NavEnv::shield_memory_config): the same geometry, the shield's horizon and keep range.
  control::SectorMemoryConfig sc = mc;
  sc.horizon_s = cfg_.shield.memory_horizon_s;
  sc.keep_within_m = cfg_.shield.memory_keep_within_m;
  sc.body_depth_m = cfg_.shield.memory_body_depth_m;
  shield_memory_ = control::SectorMemory(sc);
  views_ = control::ViewMemory(sc);
  people_ =
      control::PersonSightings(sc, cfg_.shield.person_hold_s, cfg_.shield.person_moving_min_m_s);
  cfg_.state.image_width_px = geometry_.width_px;
  pose_.pose = cfg_.start;
  return {};
}

std::uint64_t PerceptionTask::image_hash(const std::uint8_t* a, const std::uint8_t* b,
                                         std::size_t n) {
  // FNV-1a over 8-byte words: cheap (about 0.1 ms for a 320x240 pair) and any change of a
  // pixel changes it.
  std::uint64_t h = 14695981039346656037ULL;
  for (const std::uint8_t* p : {a, b}) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w = 0;
      std::memcpy(&w, p + i, 8);
      h = (h ^ w) * 1099511628211ULL;
    }
    for (; i < n; ++i)
      h = (h ^ p[i]) * 1099511628211ULL;
  }
  return h;
}

bool PerceptionTask::wait_input(hal::TimeNs timeout_ns) {
  return camera_.wait_frame(timeout_ns) == hal::CameraStatus::kOk;
}

void PerceptionTask::run(hal::TimeNs /*release_ns*/) {
  ++counters_.jobs;
  if (policy_ == nullptr) return;  // init() failed: the supervisor holds FAULT
  if (cfg_.test_stall_ns > 0) {
    const hal::TimeNs now = clock_.now_ns();
    if (first_job_ns_ < 0) first_job_ns_ = now;
    const hal::TimeNs begin = first_job_ns_ + cfg_.test_stall_at_ns;
    const hal::TimeNs end = begin + cfg_.test_stall_ns;
    if (now >= begin && now < end) {
      ++counters_.test_stalled;
      if (cfg_.test_stall_blocks) (void)clock_.sleep_until_ns(end);
      return;
    }
  }
  const hal::TimeNs t0 = prof_.now_ns();
  const std::size_t n = geometry_.bytes();
  hal::StereoFrameInfo info;
  const hal::CameraStatus st =
      camera_.capture({std::span(left_.data(), n), std::span(right_.data(), n)}, info, 0);
  health_.disconnected = st == hal::CameraStatus::kDisconnected;
  if (st != hal::CameraStatus::kOk) {
    if (st == hal::CameraStatus::kNoFrame) {
      ++counters_.no_frame;
    } else if (st == hal::CameraStatus::kDisconnected) {
      ++counters_.disconnected;
    } else {
      ++counters_.camera_errors;
    }
    health_out_.write(health_);
    return;
  }
  if (info.frame_counter <= last_counter_) {
    ++counters_.not_newer;
    return;
  }
  if (last_counter_ != 0 && info.frame_counter > last_counter_ + 1) {
    counters_.skipped_frames += info.frame_counter - last_counter_ - 1;
  }
  last_counter_ = info.frame_counter;
  stages_.capture.record(prof_.now_ns() - t0);
  const hal::TimeNs now = clock_.now_ns();
  if (now - info.capture_time_ns > cfg_.camera_period_ns) {
    ++counters_.dropped_late;
    health_.dropped_late = counters_.dropped_late;
    health_out_.write(health_);
    return;
  }
  const std::uint64_t h = image_hash(left_.data(), right_.data(), n);
  const bool frozen = have_hash_ && h == last_hash_ && info.capture_time_ns > last_capture_ns_;
  last_hash_ = h;
  have_hash_ = true;
  last_capture_ns_ = info.capture_time_ns;
  health_.last_frame_time_ns = info.capture_time_ns;
  if (frozen) {
    ++counters_.frozen;
    ++health_.frozen_frames;
    health_out_.write(health_);
    return;  // no new information: no new decision
  }
  health_.frozen_frames = 0;
  if (process(info, t0)) ++health_.frames;
  health_out_.write(health_);
}

void PerceptionTask::BandJob::run_on_helper() {
  const hal::TimeNs t0 = task_.prof_.now_ns();
  ok = task_.pipeline_.depth_bands();
  task_.stages_.bands.record(task_.prof_.now_ns() - t0);
}

void PerceptionTask::BoxJob::run_on_helper() {
  while (task_.pipeline_.match_next_box(1))
    ++matched;
}

// Rectify, detect, and measure the boxes' depth and the bands (the bands on the helper
// while the detector runs, then the helper shares the boxes' matching once it is free);
// false, counted, when a stage fails. `t` is the stage clock.
bool PerceptionTask::perceive(hal::TimeNs& t) {
  using perception::GreyView;
  const int w = geometry_.width_px;
  const int hgt = geometry_.height_px;
  const GreyView raw_l{left_.data(), w, hgt, static_cast<std::size_t>(w)};
  const GreyView raw_r{right_.data(), w, hgt, static_cast<std::size_t>(w)};
  t = prof_.now_ns();
  if (!pipeline_.rectify(raw_l, raw_r)) {
    ++counters_.rectify_errors;
    return false;
  }
  hal::TimeNs t_next = prof_.now_ns();
  stages_.rectify.record(t_next - t);
  t = t_next;
  // The bands need only the rectified pair: on the helper they run while the detector does.
  const bool on_helper = cfg_.band_helper != nullptr && cfg_.band_helper->post(band_job_);

  const bool detected = pipeline_.detect(cfg_.decode);
  t_next = prof_.now_ns();
  stages_.detect.record(t_next - t);
  t = t_next;
  const bool boxes_ok = detected && pipeline_.begin_boxes();
  if (boxes_ok) {
    bool boxes_posted = false;
    box_job_.matched = 0;
    for (;;) {  // bounded: each pass claims one of at most kMaxDetections boxes
      if (on_helper && !boxes_posted && cfg_.band_helper->idle())
        boxes_posted = cfg_.band_helper->post(box_job_);
      if (!pipeline_.match_next_box(0)) break;
    }
  }
  if (on_helper) {
    cfg_.band_helper->wait();  // before any return: the jobs read this frame's pair
  } else {
    band_job_.run_on_helper();
  }
  if (boxes_ok) {
    pipeline_.finish_boxes();
    counters_.boxes_matched_on_helper += box_job_.matched;
  }
  if (!detected) {
    ++counters_.detector_errors;
    return false;
  }
  if (!boxes_ok || !band_job_.ok) {
    ++counters_.depth_errors;
    return false;
  }
  counters_.detections += pipeline_.detections().count;
  t_next = prof_.now_ns();
  stages_.depth.record(t_next - t);
  t = t_next;
  return true;
}

// Control's latest pose and goal (an operator may have moved it; the configured one until
// control has one).
void PerceptionTask::read_pose() {
  PoseSample p;
  if (pose_in_.read(p)) {
    if (p.valid) pose_ = p;
    if (p.has_goal) {
      cfg_.goal_x_m = p.goal_x_m;
      cfg_.goal_y_m = p.goal_y_m;
    }
  }
}

// The policy's state: this frame's sectors, through the memories, and the goal relative
// to `pose`.
control::PolicyState PerceptionTask::policy_state(const hal::StereoFrameInfo& info,
                                                  const control::Pose2& pose,
                                                  control::GoalRelative& goal) {
  const double t_capture_s = static_cast<double>(info.capture_time_ns) * 1e-9;
  target_x_m_ = cfg_.goal_x_m;
  target_y_m_ = cfg_.goal_y_m;
  if (cfg_.use_grid) {
    const hal::TimeNs t0 = prof_.now_ns();
    pipeline_.readings(readings_);
    const mapping::LocalMapView& v = map_->update(readings_, {pose.x_m, pose.y_m, pose.yaw_rad},
                                                  t_capture_s, cfg_.goal_x_m, cfg_.goal_y_m);
    map_update_ns_ = prof_.now_ns() - t0;
    if (snapshots_)
      snapshots_->after_frame(map_->grid(), t_capture_s, {pose.x_m, pose.y_m, pose.yaw_rad});
    target_x_m_ = v.target_x_m;
    target_y_m_ = v.target_y_m;
    goal = control::goal_relative(pose, target_x_m_, target_y_m_);
    control::PolicyState s = control::build_state(mapping::sector_distances(v), goal, cfg_.state);
    if (cfg_.use_motion) control::set_closing_speeds(s, mapping::sector_closing(v));
    return s;
  }
  control::SectorDistances sectors = pipeline_.sectors(cfg_.state);
  if (cfg_.use_memory) memory_.update(sectors, pose, t_capture_s);
  if (cfg_.use_shield) {
    shield_memory_.update(sectors, pose, t_capture_s);
    if (cfg_.shield.avoid_unseen) views_.update(sectors, pose, t_capture_s);
    if (cfg_.shield.person_stop_distance_m > 0.0) {
      pipeline_.readings(readings_);
      people_.begin_frame(pose, t_capture_s);
      mapping::add_person_boxes(readings_, people_);
    }
  }
  if (cfg_.use_memory) sectors = memory_.sectors(pose);
  goal = control::goal_relative(pose, cfg_.goal_x_m, cfg_.goal_y_m);
  return control::build_state(sectors, goal, cfg_.state);
}

// The policy's Q values and, with the shield, the allowed actions; the chosen action and
// its velocity.
PerceptionTask::Choice PerceptionTask::choose(const control::PolicyState& state,
                                              const control::Pose2& pose,
                                              const control::GoalRelative& goal) {
  Choice c;
  c.q = policy_->q_values(state);
  control::ShieldResult shield;
  if (cfg_.use_shield && cfg_.use_grid) {
    const hal::TimeNs t0 = prof_.now_ns();
    shield = mapping::shield_actions(
        map_->grid(), pose, goal.heading_error_rad, pose_.v_m_s, cfg_.actions, cfg_.shield, c.q,
        nullptr, pose_.omega_rad_s,
        map_->forecast_people({pose.x_m, pose.y_m, pose.yaw_rad}, cfg_.shield));
    grid_shield_ns_ = prof_.now_ns() - t0;
  } else if (cfg_.use_shield) {
    shield = control::shield_actions(
        shield_memory_, pose, goal.heading_error_rad, pose_.v_m_s, cfg_.actions, cfg_.shield, c.q,
        cfg_.shield.avoid_unseen ? &views_ : nullptr, pose_.omega_rad_s, &people_);
  }
  if (cfg_.use_shield) {
    c.allowed_mask = 0;
    for (std::size_t a = 0; a < control::kActions; ++a) {
      if (shield.allowed[a]) c.allowed_mask = static_cast<std::uint8_t>(c.allowed_mask | (1U << a));
    }
    c.fallback = !shield.any_safe;
    c.reason = shield.reason;
    const auto r = static_cast<std::size_t>(shield.reason);
    if (r < counters_.shield_reasons.size()) ++counters_.shield_reasons[r];
  }
  control::ActionChoice choice = control::choose_action(c.q, cfg_.use_shield ? &shield : nullptr,
                                                        goal.heading_error_rad, cfg_.actions);
  if (cfg_.use_shield && !cfg_.shield_governor && !shield.stopped) {
    choice.velocity = control::action_velocity(choice.action, goal.heading_error_rad, cfg_.actions);
  }
  c.action = choice.action;
  c.vel = choice.velocity;
  return c;
}

// The decision record for control and telemetry, with the first detections.
void PerceptionTask::publish(const hal::StereoFrameInfo& info, const control::PolicyState& state,
                             const control::Pose2& pose, const control::GoalRelative& goal,
                             const Choice& c) {
  const perception::Detections& detections = pipeline_.detections();
  Decision& d = decision_;
  d.sequence = ++counters_.decisions;
  d.frame_counter = info.frame_counter;
  d.t_capture_ns = info.capture_time_ns;
  d.t_decided_ns = clock_.now_ns();
  d.v_m_s = c.vel.v_m_s;
  d.w_rad_s = c.vel.omega_rad_s;
  d.state = state;
  d.state_size = static_cast<std::uint8_t>(policy_->meta().inputs());
  d.q = c.q;
  d.action = static_cast<std::uint8_t>(c.action);
  d.allowed_mask = c.allowed_mask;
  d.shield_fallback = c.fallback;
  d.shield_reason = static_cast<std::uint8_t>(c.reason);
  d.pose = pose;
  d.goal_distance_m = goal.distance_m;
  d.heading_error_rad = goal.heading_error_rad;
  d.detection_count = static_cast<std::uint8_t>(std::min<std::size_t>(detections.count, 255));
  d.subgoal_active = map_ != nullptr && map_->view().subgoal_active;
  d.target_x_m = target_x_m_;
  d.target_y_m = target_y_m_;
  d.plan_status = static_cast<std::uint8_t>(map_ != nullptr ? map_->view().plan.status
                                                            : mapping::PlanStatus::kNoMap);
  d.detections_kept =
      static_cast<std::uint8_t>(std::min<std::size_t>(detections.count, kDecisionDetections));
  for (std::size_t i = 0; i < d.detections_kept; ++i) {
    const perception::Detection& det = detections.items[i];
    const perception::BoxDepth& bd = pipeline_.frame_depth().boxes[i];
    d.detections[i] = {
        det.x0, det.y0, det.x1, det.y1, det.score, bd.ok() ? bd.distance_m : -1.0F, det.class_id};
  }
  publish_people(map_.get(), d);
  decisions_out_.write(d);
  if (cfg_.decision_event != nullptr) cfg_.decision_event->signal();
}

bool PerceptionTask::process(const hal::StereoFrameInfo& info, hal::TimeNs t_start) {
  hal::TimeNs t = 0;
  if (!perceive(t)) return false;
  read_pose();
  const control::Pose2 pose = pose_.pose;
  control::GoalRelative goal;
  map_update_ns_ = 0;
  grid_shield_ns_ = 0;
  const control::PolicyState state = policy_state(info, pose, goal);
  hal::TimeNs t_next = prof_.now_ns();
  stages_.state.record(t_next - t - map_update_ns_);
  t = t_next;

  const Choice choice = choose(state, pose, goal);
  t_next = prof_.now_ns();
  stages_.policy.record(t_next - t - grid_shield_ns_);
  // The local map is a stage of its own in the timing budget (timing_budget.hpp).
  if (cfg_.use_grid) stages_.local_map.record(map_update_ns_ + grid_shield_ns_);

  publish(info, state, pose, goal, choice);
  ++counters_.processed;
  stages_.total.record(prof_.now_ns() - t_start);
  return true;
}

}  // namespace parallax::app
