#include "sim_hal/runner/sim_runner.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "firmware/can/candump_writer.hpp"
#include "firmware/can/key_holder.hpp"
#include "hal/key_file.hpp"
#include "hal/linux/open_can_bus.hpp"
#include "sim_hal/camera/camera_writer.hpp"
#include "sim_hal/camera/v4l2_output_writer.hpp"
#include "sim_hal/clock/realtime_clock.hpp"
#include "sim_hal/faults/camera_faults.hpp"
#include "sim_hal/faults/can_fault_bus.hpp"
#include "sim_hal/faults/clock_jitter.hpp"
#include "sim_hal/faults/motor_faults.hpp"
#include "sim_hal/faults/operator_node.hpp"
#include "sim_hal/lockstep/lockstep_channel.hpp"
#include "sim_hal/motor/motor_controller.hpp"
#include "sim_hal/motor/secoc_state.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "sim_hal/runner/key_nodes.hpp"
#include "sim_hal/runner/sim_robot.hpp"
#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/map_image.hpp"
#include "sim_hal/world/walkers.hpp"

namespace parallax::sim {

namespace {

constexpr hal::TimeNs kTickNs = hal::kNsPerMs;  // plant and motor-controller rate: 1 kHz
constexpr hal::TimeNs kTrajectoryPeriodNs = 10 * hal::kNsPerMs;

hal::linux_backend::OpenedCanBus open_bus(const std::string& spec) {
  return hal::linux_backend::open_can_bus(spec);
}

std::uint64_t fnv1a(std::uint64_t h, const std::vector<std::uint8_t>& bytes) {
  for (const std::uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ULL;
  }
  return h;
}

// DIR/left_000123.png: the counter is the camera frame counter (the firmware's
// StereoFrameInfo::frame_counter), so telemetry can be matched to the picture.
void save_left_frame(const std::string& dir, std::uint64_t counter, const RenderTarget& frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "/left_%06llu.png", static_cast<unsigned long long>(counter));
  const cv::Mat img(frame.height_px, frame.width_px, CV_8UC1,
                    const_cast<std::uint8_t*>(frame.left.data()));
  if (!cv::imwrite(dir + name, img))
    std::fprintf(stderr, "parallax-sim: cannot write %s%s\n", dir.c_str(), name);
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f);
}

}  // namespace

struct SimRunner::Impl {
  SimConfig cfg;
  World world;
  PlanResult plan;
  std::unique_ptr<SimRobot> robot;  // the plant, the collision disc and the camera rig
  DiffDrivePlant* plant = nullptr;  // robot->plant()
  std::unique_ptr<hal::CanBus> mc_bus[2];
  std::unique_ptr<hal::CanBus> log_bus;
  std::unique_ptr<MotorController> mc[2];
  SecOcState secoc_kept{0, 0};  // as in cfg.secoc_state_path
  hal::KeyFileStatus key_status = hal::KeyFileStatus::kMissing;
  // Fault injection (only with --faults): the nodes' buses are wrapped, the rest is
  // applied in the tick. See sim_hal/faults/FAULTS.md.
  FaultScenario faults;
  FaultTally tally;
  std::unique_ptr<CanFaultBus> fault_bus[2];
  std::unique_ptr<hal::CanBus> operator_bus;  // the operator node's (operator actions only)
  std::unique_ptr<OperatorNode> operator_node;
  std::unique_ptr<CameraFaults> camera_faults;
  std::unique_ptr<ClockJitter> clock_jitter;
  std::unique_ptr<CameraWriter> camera;
  std::unique_ptr<V4l2OutputWriter> v4l2_out;  // --v4l2-out
  std::unique_ptr<StereoRenderer> renderer;
  RenderTarget frame;
  std::unique_ptr<LockstepServer> lockstep;
  std::unique_ptr<RealtimeClock> realtime;
  std::FILE* log_file = nullptr;
  std::FILE* progress_file = nullptr;
  std::unique_ptr<can::CandumpWriter> log;
  std::string iface;
  std::uint64_t v4l2_errors = 0;  // frames the V4L2 output refused or did not retire
  bool v4l2_unplugged = false;    // --v4l2-disconnect-at-s has passed
  double v4l2_disconnect_s = -1.0;
  std::atomic<bool> stop{false};
  bool tty = isatty(STDOUT_FILENO) != 0;
  // run_on_firmware_lost: the firmware is not answering; the world goes on, paced from
  // (absent_sim_ns, absent_mono_ns) in real time, until it sleeps again after absent_steps.
  bool fw_absent = false;
  hal::TimeNs pace_start_ns = -1;  // lockstep_max_speed: the wall clock at tick 0
  hal::TimeNs absent_sim_ns = 0;
  hal::TimeNs absent_mono_ns = 0;
  std::uint64_t absent_steps = 0;

  ~Impl() {
    log.reset();
    if (log_file != nullptr) std::fclose(log_file);
    if (progress_file != nullptr) std::fclose(progress_file);
  }

  // The world, the fault scenario, the robot in it and its reference plan.
  bool load_world(std::string& error) {
    LoadResult loaded = make_world(cfg.world_spec, robot_disc(cfg.robot));
    for (const std::string& w : loaded.warnings)
      std::fprintf(stderr, "parallax-sim: warning: %s\n", w.c_str());
    if (!loaded.ok()) {
      error = loaded.error;
      return false;
    }
    world = std::move(*loaded.world);
    if (!cfg.faults_path.empty()) {
      FaultScenarioResult fr = load_fault_scenario(cfg.faults_path);
      if (!fr.ok()) {
        error = fr.error;
        return false;
      }
      faults = std::move(fr.scenario);
      tally = FaultTally(faults.faults.size());
    }
    PlantOptions po;
    po.encoder_noise_ticks = cfg.encoder_noise_ticks;
    po.seed = world.seed + 1;
    robot = std::make_unique<SimRobot>(cfg.robot, po);
    plant = &robot->plant();
    PlannerOptions plan_options;
    plan_options.robot = robot->disc();
    plan = plan_start_to_goal(world, plan_options);
    plant->set_pose(world.start);
    return true;
  }

  // The two motor-controller nodes, each on a bus of its own (wrapped under a fault scenario).
  bool open_motor_controllers(std::string& error) {
    if (!cfg.secoc_state_path.empty() && !load_secoc_state(cfg.secoc_state_path, secoc_kept, error))
      return false;
    for (int w = 0; w < 2; ++w) {
      auto opened = open_bus(cfg.can_spec);
      if (!opened.bus) {
        error = opened.error;
        return false;
      }
      mc_bus[w] = std::move(opened.bus);
      hal::CanBus* node_bus = mc_bus[w].get();
      if (!faults.empty()) {
        fault_bus[w] = std::make_unique<CanFaultBus>(*mc_bus[w], faults, tally, w);
        node_bus = fault_bus[w].get();
      }
      MotorControllerConfig mc_cfg =
          motor_controller_config(plant->params(), plant->straight_line_inertia_kg_m2());
      if (secoc_kept[w] > 0) mc_cfg.secoc_sync_floor = secoc_kept[w] + 1;
      mc[w] = std::make_unique<MotorController>(w == 0 ? can::Wheel::kLeft : can::Wheel::kRight,
                                                *node_bus, *plant, mc_cfg);
    }
    return true;
  }

  // The WHEEL_CMD key (firmware/can/SECOC.md). A refused key file is reported and the
  // nodes stay unkeyed: they refuse (and count) every command, so the robot stays stopped.
  // A key the cipher refuses stops the start: the mission would run with dead wheels.
  bool key_the_nodes(std::string& error) {
    can::KeyHolder key;  // wiped on every return
    std::string key_error;
    key_status = hal::load_key_file(cfg.can_key_path, key.key(), key_error);
    if (OperatorNode::needed(faults)) {
      auto op = open_bus(cfg.can_spec);
      if (!op.bus) {
        error = op.error;
        return false;
      }
      operator_bus = std::move(op.bus);
      operator_node = std::make_unique<OperatorNode>(*operator_bus, faults, tally);
    }
    if (key_status == hal::KeyFileStatus::kOk) {
      MotorController* const nodes[2] = {mc[0].get(), mc[1].get()};
      if (!key_nodes(std::span<MotorController* const>(nodes), key.key(), error)) return false;
      if (operator_node && !operator_node->set_key(key.key())) {
        error = "the operator node refused the CAN key: not starting";
        return false;
      }
    }
    key.reset();
    if (key_status != hal::KeyFileStatus::kOk)
      std::fprintf(stderr, "parallax-sim: %s: the motor controllers refuse every wheel command\n",
                   key_error.c_str());
    return true;
  }

  // The bus the CAN log listens on, and the log, progress and frame files asked for.
  bool open_log_and_outputs(std::string& error) {
    auto opened = open_bus(cfg.can_spec);
    if (!opened.bus) {
      error = opened.error;
      return false;
    }
    log_bus = std::move(opened.bus);
    const auto colon = cfg.can_spec.find(':');
    iface = colon == std::string::npos ? cfg.can_spec : cfg.can_spec.substr(colon + 1);
    if (!cfg.can_log_path.empty()) {
      log_file = std::fopen(cfg.can_log_path.c_str(), "w");
      if (log_file == nullptr) {
        error = "cannot write CAN log '" + cfg.can_log_path + "'";
        return false;
      }
      log = std::make_unique<can::CandumpWriter>(log_file, iface);
    }
    if (!cfg.progress_path.empty()) {
      progress_file = std::fopen(cfg.progress_path.c_str(), "w");
      if (progress_file == nullptr) {
        error = "cannot write progress file '" + cfg.progress_path + "'";
        return false;
      }
    }
    if (!cfg.frames_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(cfg.frames_dir, ec);
      if (ec || cfg.frames_every < 1) {
        error = "cannot save frames in '" + cfg.frames_dir + "' every " +
                std::to_string(cfg.frames_every) + " frames";
        return false;
      }
    }
    return true;
  }

  bool open_v4l2_output(std::string& error) {
    const auto w = static_cast<std::uint16_t>(frame.width_px);
    const auto h = static_cast<std::uint16_t>(frame.height_px);
    if (!cfg.v4l2_loop_capture.empty() &&
        !configure_vivid_loop(cfg.v4l2_loop_capture, cfg.v4l2_output, 2U * w, h, error)) {
      error = "--v4l2-loop " + cfg.v4l2_loop_capture + ": " + error;
      return false;
    }
    if (cfg.v4l2_disconnect_at_s >= 0.0 && cfg.v4l2_loop_capture.empty()) {
      error = "--v4l2-disconnect-at-s needs --v4l2-loop (the vivid capture node)";
      return false;
    }
    v4l2_out = std::make_unique<V4l2OutputWriter>(cfg.v4l2_output, w, h);
    if (!v4l2_out->valid()) {
      error = v4l2_out->error();
      return false;
    }
    return true;
  }

  // The camera unplugged (test hook): vivid's nodes go away, no more frames are written.
  void unplug_v4l2(double t_s) {
    std::string error;
    if (!press_vivid_disconnect(cfg.v4l2_loop_capture, error)) {
      std::fprintf(stderr, "parallax-sim: --v4l2-disconnect-at-s: %s\n", error.c_str());
      ++v4l2_errors;
    }
    v4l2_unplugged = true;
    v4l2_disconnect_s = t_s;
  }

  // The stereo renderer, the camera channel and the clock the firmware runs on.
  bool open_camera_and_clock(std::string& error) {
    RenderOptions ro;
    ro.noise_sigma_grey = cfg.render_noise_sigma;
    renderer = std::make_unique<StereoRenderer>(robot->rig(), ro);
    frame.resize(renderer->rig().width_px, renderer->rig().height_px);
    camera = std::make_unique<CameraWriter>(cfg.channel, static_cast<std::uint16_t>(frame.width_px),
                                            static_cast<std::uint16_t>(frame.height_px));
    if (!camera->valid()) {
      error = camera->error();
      return false;
    }
    if (!cfg.v4l2_output.empty() && !open_v4l2_output(error)) return false;
    if (!faults.empty()) {
      camera_faults = std::make_unique<CameraFaults>(faults, tally);
      clock_jitter = std::make_unique<ClockJitter>(faults, tally);
    }
    if (cfg.clock == SimClockMode::kLockstep) {
      lockstep = std::make_unique<LockstepServer>(cfg.channel);
      if (!lockstep->valid()) {
        error = lockstep->error();
        return false;
      }
    } else {
      realtime = std::make_unique<RealtimeClock>(cfg.realtime_speed);
    }
    return true;
  }

  // The motor-controller nodes and the plant's motors under the scenario's faults; at a
  // sim_kill fault the process ends here, as abruptly as SIGKILL from outside.
  void step_faulty_nodes(hal::TimeNs t, double t_s) {
    for (const Fault& f : faults.faults) {
      if (f.kind == FaultKind::kSimKill && f.active(t_s)) {
        if (log) log->flush();
        if (progress_file != nullptr) std::fflush(progress_file);
        std::fprintf(stderr, "parallax-sim: fault sim_kill at %.3f s: SIGKILL\n", t_s);
        std::fflush(stderr);
        kill(getpid(), SIGKILL);
      }
    }
    const MotorFaultState m = motor_faults_at(faults, t_s, tally);
    plant->set_slip(m.slip[0], m.slip[1]);
    const auto& motor = plant->params().motor;
    const double max_torque_nm = motor.torque_constant_nm_a * motor.max_current_a;
    const auto omega = plant->wheel_omega_rad_s();
    const auto drive = plant->motor();
    plant->set_load_torque_nm(
        stall_load_nm(m.stall_factor[0] * max_torque_nm, omega.left, drive.left.torque_nm),
        stall_load_nm(m.stall_factor[1] * max_torque_nm, omega.right, drive.right.torque_nm));
    for (int w = 0; w < 2; ++w) {
      fault_bus[w]->advance(t);
      if (m.silent[w]) {
        // A stopped controller: its receive queue is lost, its motor unpowered.
        hal::CanFrame f;
        for (int i = 0; i < 256 && fault_bus[w]->receive(f, 0) == hal::CanStatus::kOk; ++i) {
        }
        plant->set_motor_voltage_v(w == 0 ? Side::kLeft : Side::kRight, 0.0);
      } else {
        mc[w]->step(t);
      }
    }
  }

  // Writes the controllers' last accepted syncs when one changed (about every 1.27 s).
  void keep_secoc_state() {
    if (cfg.secoc_state_path.empty()) return;
    const SecOcState now{mc[0]->secoc_last_sync(), mc[1]->secoc_last_sync()};
    SecOcState next = secoc_kept;
    for (int w = 0; w < 2; ++w)
      if (now[w] > next[w]) next[w] = now[w];
    if (next == secoc_kept) return;
    std::string error;
    if (!store_secoc_state(cfg.secoc_state_path, next, error)) {
      std::fprintf(stderr, "parallax-sim: %s\n", error.c_str());
      cfg.secoc_state_path.clear();  // said once
      return;
    }
    secoc_kept = next;
  }

  void drain_log(hal::TimeNs t, SimReport& r) {
    hal::CanFrame f;
    for (int i = 0; i < 256 && log_bus->receive(f, 0) == hal::CanStatus::kOk; ++i) {
      if (log) log->write(t, f);
      ++r.can_frames_logged;
    }
  }

  // Lockstep: time 0, then a firmware to attach, waited for in slices so that a stop
  // request (SIGTERM) is honoured while waiting. False when none came.
  bool wait_for_attach() {
    lockstep->publish_time(0);
    if (!cfg.quiet)
      std::printf("parallax-sim: waiting for a firmware on lockstep:%s\n", cfg.channel.c_str());
    bool attached = false;
    for (double waited_s = 0.0; !attached && !stop && waited_s < cfg.attach_timeout_s;
         waited_s += 0.1)
      attached = lockstep->wait_for_attach(100 * hal::kNsPerMs);
    return attached;
  }

  // The tick's time. Lockstep: time first, then wait for the firmware if it is due: it runs
  // on the world as it was at t, and the tick sees everything it sent. Nothing runs
  // concurrently. With clock jitter the firmware sees a slightly different (still
  // monotonic) time; the handshake waits on the time it was given. False (outcome set when
  // the firmware hung or left) when the run ends.
  bool reach_time(hal::TimeNs t, hal::TimeNs fw_timeout, SimReport& r) {
    if (!lockstep) {
      const bool go_on = realtime->sleep_until_ns(t);
      note_lag(t, r.realtime_keeping);
      return go_on;
    }
    pace(t);
    const hal::TimeNs t_fw = clock_jitter ? clock_jitter->published_ns(t) : t;
    lockstep->publish_time(t_fw);
    if (fw_absent) return run_without_firmware(t, t_fw, r);
    if (!lockstep->wait_for_firmware(t_fw, fw_timeout)) {
      if (cfg.run_on_firmware_lost) return lose_firmware(t, r);
      r.outcome = "firmware_hung";
      return false;
    }
    if (!lockstep->firmware_attached()) {
      r.outcome = r.outcome == "running" ? "firmware_exited" : r.outcome;
      return false;
    }
    return true;
  }

  // Lockstep with lockstep_max_speed: tick t is not published before t / speed of wall time
  // has passed since tick 0 (a slow firmware is not made up for: it only never runs ahead).
  void pace(hal::TimeNs t) {
    if (cfg.lockstep_max_speed <= 0.0) return;
    const hal::TimeNs now = RealtimeClock::monotonic_ns();
    if (pace_start_ns < 0) pace_start_ns = now;
    const auto due =
        pace_start_ns + static_cast<hal::TimeNs>(static_cast<double>(t) / cfg.lockstep_max_speed);
    if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
  }

  // Realtime: how late tick t starts on the wall clock (sleep_until_ns returns at once
  // for a tick whose instant has passed, so a slow tick makes the next ones late).
  void note_lag(hal::TimeNs t, RealtimeKeeping& k) const {
    const hal::TimeNs now = RealtimeClock::monotonic_ns();
    const double lag_ms =
        static_cast<double>(std::max<hal::TimeNs>(0, now - realtime->monotonic_at(t))) * 1e-6;
    k.ticks = std::max<std::int64_t>(k.ticks, 0) + 1;
    k.ticks_late_1ms += lag_ms > 1.0 ? 1 : 0;
    k.ticks_late_10ms += lag_ms > 10.0 ? 1 : 0;
    k.ticks_late_100ms += lag_ms > 100.0 ? 1 : 0;
    k.lag_max_ms = std::max(k.lag_max_ms, lag_ms);
    k.lag_last_ms = lag_ms;
    k.loop_wall_s = static_cast<double>(now - realtime->monotonic_at(0)) * 1e-9;
  }

  // The firmware did not answer within the timeout: from this tick on the world goes on
  // without it (SimConfig::run_on_firmware_lost). Its time stood still while we waited.
  bool lose_firmware(hal::TimeNs t, SimReport& r) {
    fw_absent = true;
    absent_sim_ns = t;
    absent_mono_ns = mono_now_ns();
    absent_steps = lockstep->firmware_steps();
    FirmwareLoss& l = r.firmware_lost;
    if (l.losses++ == 0) {
      l.lost_at_s = static_cast<double>(t) * 1e-9;
      l.speed_m_s = plant->linear_m_s();
    }
    if (!cfg.quiet)
      std::printf("parallax-sim: the firmware did not answer at %.3f s: going on without it\n",
                  static_cast<double>(t) * 1e-9);
    return true;
  }

  // A tick without the firmware: in real time; back to lockstep once the firmware went to
  // sleep again (it stepped since it was lost and waits for a time after this tick).
  bool run_without_firmware(hal::TimeNs t, hal::TimeNs t_fw, SimReport& r) {
    if (lockstep->firmware_steps() != absent_steps && lockstep->firmware_wake_ns() > t_fw) {
      fw_absent = false;
      if (r.firmware_lost.returned_at_s < 0)
        r.firmware_lost.returned_at_s = static_cast<double>(t_fw) * 1e-9;
      return true;
    }
    const hal::TimeNs due = absent_mono_ns + (t - absent_sim_ns);
    const hal::TimeNs wait = due - mono_now_ns();
    if (wait > 0) {
      timespec ts{static_cast<time_t>(wait / hal::kNsPerS), static_cast<long>(wait % hal::kNsPerS)};
      nanosleep(&ts, nullptr);
    }
    return !stop;
  }

  static hal::TimeNs mono_now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
  }

  // After the firmware was lost: how far and how long the robot went on until it stood.
  void track_stop(double t_s, const Pose2d& before, const Pose2d& p, SimReport& r) const {
    FirmwareLoss& l = r.firmware_lost;
    const double step_m = std::hypot(p.x_m - before.x_m, p.y_m - before.y_m);
    if (l.returned_at_s >= 0.0) l.distance_after_return_m += step_m;
    if (l.losses == 0 || l.stopped_after_s >= 0.0) return;
    l.distance_m += step_m;
    if (std::fabs(plant->linear_m_s()) < 0.01 && std::fabs(plant->angular_rad_s()) < 0.05)
      l.stopped_after_s = t_s + 1e-3 - l.lost_at_s;  // after this tick
  }

  // Plant: advance one tick, then check the swept footprint; at first contact the robot
  // stops. Returns the pose after the tick.
  Pose2d advance_plant(double t_s, bool& collided, SimReport& r) {
    const Pose2d before = plant->pose();
    const double dt_s = 1e-3;
    // Reactive walkers step over the tick seeing the robot as it is at its start.
    const Eigen::Vector2d velocity_m_s =
        plant->linear_m_s() * Eigen::Vector2d(std::cos(before.yaw_rad), std::sin(before.yaw_rad));
    advance_walkers(world, t_s + dt_s,
                    {{before.x_m, before.y_m}, velocity_m_s, robot->disc().radius_m});
    if (const Contact c = robot->advance(world, t_s, dt_s); c.hit) {
      collided = true;
      r.collision_time_s = c.t_s;
      r.collision_obstacle_id = c.obstacle_id;
      r.collision_speed_into_m_s = speed_into_contact_m_s(c, velocity_m_s);
      r.collision_at_fault = robot_at_fault(c, velocity_m_s);
      r.outcome = "collision";
    }
    const Pose2d p = plant->pose();
    r.path_length_m += std::hypot(p.x_m - before.x_m, p.y_m - before.y_m);
    return p;
  }

  // One camera frame at pose p: rendered, faulted, published (and hashed), saved.
  void publish_frame(hal::TimeNs t, double t_s, const Pose2d& p, std::uint64_t& frame_index,
                     std::uint64_t& hash) {
    renderer->render(world, p, t_s, frame_index++, frame);
    if (!camera_faults || camera_faults->apply(t, frame.left, frame.right)) {
      camera->publish(frame.left, frame.right, t,
                      camera_faults ? camera_faults->slot_fault() : SlotFault::kNone,
                      camera_faults ? camera_faults->garble_seed() : 1);
      if (v4l2_out && !v4l2_unplugged && cfg.v4l2_disconnect_at_s >= 0.0 &&
          t_s >= cfg.v4l2_disconnect_at_s)
        unplug_v4l2(t_s);
      if (v4l2_out && !v4l2_unplugged && !v4l2_out->publish(frame.left, frame.right)) ++v4l2_errors;
      hash = fnv1a(fnv1a(hash, frame.left), frame.right);
    }
    const std::uint64_t counter = camera->frames_published();
    if (!cfg.frames_dir.empty() && (counter - 1) % cfg.frames_every == 0)
      save_left_frame(cfg.frames_dir, counter, frame);
  }

  // Progress: one refreshing line on a terminal, a line every 5 s of sim time in a log.
  void print_progress(hal::TimeNs t, double t_s, const Pose2d& p, double goal_d,
                      std::uint64_t frame_index) const {
    if (cfg.quiet || t % (tty ? 500 * hal::kNsPerMs : 5 * hal::kNsPerS) != 0) return;
    std::printf("%s  sim %6.1f s  pose (%5.2f, %5.2f) m  %5.2f m to goal  %4llu frames%s",
                tty ? "\r" : "", t_s, p.x_m, p.y_m, goal_d,
                static_cast<unsigned long long>(frame_index), tty ? "  " : "\n");
    std::fflush(stdout);
  }

  // The report's totals after the last tick t; the clocks are shut down.
  void finish_report(hal::TimeNs t, hal::TimeNs end, std::uint64_t hash, SimReport& r) {
    if (r.outcome == "running") r.outcome = "timeout";
    if (r.time_s == 0.0) r.time_s = static_cast<double>(std::min(t, end)) * 1e-9;
    if (lockstep) {
      r.firmware_steps = lockstep->firmware_steps();
      lockstep->shutdown();
    }
    if (realtime) realtime->shutdown();
    if (log) log->flush();
    const Pose2d p = plant->pose();
    r.final_pose = p;
    r.final_goal_distance_m = std::hypot(p.x_m - world.goal_m.x(), p.y_m - world.goal_m.y());
    r.path_ratio = r.shortest_path_m > 0 ? r.path_length_m / r.shortest_path_m : 0.0;
    r.camera_frames = camera->frames_published();
    if (v4l2_out) {
      r.v4l2_frames = static_cast<std::int64_t>(v4l2_out->frames_published());
      r.v4l2_errors = v4l2_errors;
      r.v4l2_publish_wall_s = static_cast<double>(v4l2_out->publish_wall_ns()) * 1e-9;
      r.v4l2_disconnect_s = v4l2_disconnect_s;
    }
    r.image_hash = hash;
    for (int w = 0; w < 2; ++w) {
      const auto& c = mc[w]->counters();
      r.mc_commands_applied[w] = c.commands_applied;
      r.mc_commands_rejected[w] = c.command_rejected;
      r.mc_command_timeouts[w] = mc[w]->command_timeouts();
      r.mc_commands_spoofed[w] = c.command_spoofed;
      r.mc_commands_replayed[w] = c.command_replayed;
      r.mc_commands_not_synced[w] = c.command_not_synced;
      r.mc_syncs_accepted[w] = c.syncs_accepted;
      r.mc_syncs_rejected[w] = c.syncs_rejected;
      r.mc_commands_unkeyed[w] = c.command_unkeyed;
      r.mc_commands_locked_out[w] = c.command_locked_out;
      r.mc_auth_lockouts[w] = mc[w]->secoc_counters().lockouts;
    }
    r.can_key = hal::to_string(key_status);
    if (!faults.empty()) r.faults_json = fault_report_json(faults, tally);
  }

  // The report, trajectory and map files that were asked for.
  void write_outputs(const SimReport& r) const {
    if (!cfg.report_path.empty()) write_text(cfg.report_path, report_to_json(r));
    if (!cfg.trajectory_path.empty())
      write_text(cfg.trajectory_path, trajectory_to_json(r, &world));
    if (!cfg.map_path.empty()) {
      MapImageOptions mo;
      mo.robot = robot->disc();
      for (const auto& smp : r.trajectory)
        mo.driven_path_m.emplace_back(smp.pose.x_m, smp.pose.y_m);
      mo.title = world.name + ": " + r.outcome;
      const std::string err = write_map_png(world, cfg.map_path, mo);
      if (!err.empty()) std::fprintf(stderr, "parallax-sim: %s\n", err.c_str());
    }
  }
};

SimRunner::SimRunner(SimConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->cfg = std::move(config);
}

SimRunner::~SimRunner() = default;

const World& SimRunner::world() const {
  return impl_->world;
}

void SimRunner::request_stop() {
  impl_->stop = true;
}

bool SimRunner::init() {
  Impl& s = *impl_;
  return s.load_world(error_) && s.open_motor_controllers(error_) && s.key_the_nodes(error_) &&
         s.open_log_and_outputs(error_) && s.open_camera_and_clock(error_);
}

SimReport SimRunner::run() {
  Impl& s = *impl_;
  SimReport r;
  r.world = s.world.name;
  r.shortest_path_m = s.plan.feasible ? s.plan.length_m : 0.0;
  if (s.lockstep && !s.wait_for_attach()) {
    r.outcome = "no_firmware";
    return r;
  }
  const hal::TimeNs camera_period =
      static_cast<hal::TimeNs>(std::llround(1e9 / std::max(s.cfg.robot.camera.rate_hz, 0.1)));
  const hal::TimeNs end = static_cast<hal::TimeNs>(s.cfg.duration_s * 1e9);
  const auto fw_timeout = static_cast<hal::TimeNs>(s.cfg.firmware_timeout_s * 1e9);
  hal::TimeNs next_camera = 0;
  hal::TimeNs next_sample = 0;
  hal::TimeNs next_progress = 0;
  const auto progress_period =
      std::max<hal::TimeNs>(kTickNs, static_cast<hal::TimeNs>(s.cfg.progress_period_s * 1e9));
  std::uint64_t frame_index = 0;
  std::uint64_t hash = 14695981039346656037ULL;
  bool collided = false;
  hal::TimeNs t = 0;
  for (; t <= end && !s.stop; t += kTickNs) {
    const double t_s = static_cast<double>(t) * 1e-9;
    if (!s.reach_time(t, fw_timeout, r)) break;
    s.drain_log(t, r);
    if (s.operator_node) s.operator_node->step(t_s);
    if (s.faults.empty()) {
      s.mc[0]->step(t);
      s.mc[1]->step(t);
    } else {
      s.step_faulty_nodes(t, t_s);
    }
    s.drain_log(t, r);
    s.keep_secoc_state();
    const Pose2d before = s.plant->pose();
    const Pose2d p = s.advance_plant(t_s, collided, r);
    s.track_stop(t_s, before, p, r);
    if (t >= next_sample) {
      next_sample += kTrajectoryPeriodNs;
      r.trajectory.push_back({t_s, p});
      const Clearance cl = s.robot->clearance(s.world, t_s);
      r.min_clearance_m = std::min(r.min_clearance_m, cl.distance_m);
    }
    if (t >= next_camera) {
      next_camera += camera_period;
      s.publish_frame(t, t_s, p, frame_index, hash);
    }
    const double goal_d = std::hypot(p.x_m - s.world.goal_m.x(), p.y_m - s.world.goal_m.y());
    if (s.progress_file != nullptr && t >= next_progress) {
      next_progress += progress_period;
      std::fprintf(s.progress_file,
                   "{\"t_s\":%.3f,\"x_m\":%.4f,\"y_m\":%.4f,\"goal_m\":%.4f,\"frames\":%llu}\n",
                   t_s, p.x_m, p.y_m, goal_d, static_cast<unsigned long long>(frame_index));
      std::fflush(s.progress_file);
    }
    s.print_progress(t, t_s, p, goal_d, frame_index);
    if (!collided && goal_d < s.world.goal_radius_m && r.outcome != "goal") {
      r.outcome = "goal";
      r.time_s = t_s;
      if (s.cfg.stop_at_goal) break;
    }
    if (collided && s.cfg.stop_at_goal) {
      r.time_s = t_s;
      break;
    }
  }
  if (!s.cfg.quiet && s.tty) std::printf("\n");
  s.finish_report(t, end, hash, r);
  s.write_outputs(r);
  return r;
}

}  // namespace parallax::sim
