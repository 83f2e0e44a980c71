// Configuration of one parallax-sim run (command-line options map onto it 1:1).
#pragma once

#include <cstdint>
#include <string>

#include "firmware/config/robot_params.hpp"

namespace parallax::sim {

enum class SimClockMode : std::uint8_t {
  kLockstep,  // the simulator owns time and waits for the firmware each step
  kRealtime,  // time follows CLOCK_MONOTONIC (optionally scaled)
};

struct SimConfig {
  std::string world_spec = "paper6x6";  // see make_world.hpp
  // The robot simulated (plant, collision disc, camera rig): the description parallax-fw
  // controls, so the plant that is simulated is the plant that is controlled.
  config::RobotParams robot = config::kDefaultRobot;
  std::string can_spec = "udp:sim";  // udp:NAME or socketcan:IFACE
  SimClockMode clock = SimClockMode::kLockstep;
  std::string channel = "sim";  // names the camera and lockstep shared memory
  double duration_s = 120.0;    // simulated time limit
  bool stop_at_goal = true;
  double realtime_speed = 1.0;
  double attach_timeout_s = 30.0;    // lockstep: how long to wait for a firmware
  double firmware_timeout_s = 10.0;  // lockstep: real time a firmware step may take
  // Lockstep: at most this many times real time (0: as fast as the firmware answers). The
  // run is the same, tick for tick; only the wall clock stretches. For watching a run, and
  // for what lives outside the lockstep on the wall clock: an operator over DDS, whose
  // secure handshake alone takes about a second.
  double lockstep_max_speed = 0.0;
  // Lockstep: a firmware that stays busy past firmware_timeout_s (stopped, hung, killed) ends
  // the run (outcome firmware_hung) unless run_on_firmware_lost: then the world goes on
  // without it, paced in real time as a robot's physics would, the motor controllers on
  // their own (their command timeout brakes); a firmware that goes back to sleep rejoins the
  // lockstep. The report's "firmware_lost" says when, how fast the robot was and how far
  // and how long it took to stop (the fault matrix's firmware rows, FAULT_MATRIX.md).
  bool run_on_firmware_lost = false;
  double encoder_noise_ticks = 0.0;
  double render_noise_sigma = 2.0;
  std::string can_log_path;     // candump log of every frame on the bus
  std::string report_path;      // JSON summary
  std::string map_path;         // top-down PNG with the driven path
  std::string trajectory_path;  // JSON samples (t, x, y, yaw) at 100 Hz
  // Left camera frames as PNG, every frames_every-th camera frame, named by the frame
  // counter the firmware sees (DIR/left_<counter>.png), for pictures of what it saw.
  std::string frames_dir;
  int frames_every = 10;
  // Progress as JSON lines (t_s, x_m, y_m, goal_m, frames), one per progress_period_s of
  // sim time, flushed per line, so a supervising process (parallax-hil) can follow the run.
  std::string progress_path;
  double progress_period_s = 0.1;
  // Fault scenario (sim_hal/faults/FAULTS.md); empty: no faults, nothing wrapped.
  std::string faults_path;
  // The camera frames also into this kernel V4L2 video-output device (sim_hal/camera/
  // v4l2_output_writer.hpp), for a firmware that captures them from a V4L2 capture node.
  // Empty: shared memory only.
  std::string v4l2_output;
  // With v4l2_output: the vivid capture node to loop the output into (configure_vivid_loop).
  std::string v4l2_loop_capture;
  // Test hook (the camera unplugged): at this simulated time press vivid's "Disconnect"
  // control on v4l2_loop_capture (every node of the instance goes away) and write no more
  // frames. < 0: never.
  double v4l2_disconnect_at_s = -1.0;
  // WHEEL_CMD authentication key file (firmware/can/SECOC.md; default $PARALLAX_CAN_KEY).
  // Missing or refused: reported, and the motor controllers refuse every wheel command.
  std::string can_key_path;
  // The motor controllers' non-volatile SecOC state (sim_hal/motor/secoc_state.hpp): read
  // at start as their sync floors, written whenever a controller accepts a sync. Empty:
  // nothing kept (a restarted simulator's controllers take the first authentic sync).
  std::string secoc_state_path;
  bool quiet = false;
};

}  // namespace parallax::sim
