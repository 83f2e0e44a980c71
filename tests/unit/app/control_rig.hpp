// A control task on fake HAL objects, stepped one 10 ms cycle at a time: wheel feedback from
// both motor controllers (unless feedback_ is off), a healthy camera, and a new decision
// every 10 cycles (unless decisions_on_ is off), then the job. Used by control_task_test and
// by the DDS tests of what reaches the control task. Everything is public: tests reach in.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/app/control_task.hpp"
#include "firmware/can/messages.hpp"
#include "tests/unit/app/fakes.hpp"

namespace parallax::test {

struct ControlRig {
  static constexpr hal::TimeNs kPeriod = 10 * hal::kNsPerMs;

  explicit ControlRig(const app::ControlConfig& c, telemetry::TelemetryQueue* queue = nullptr)
      : task_(c, clock_, bus_, sup_, decisions_, camera_, pose_, host_, queue) {}

  // Start (0.5, 0.5, 0), goal (5.0, 0.5).
  static app::ControlConfig config() {
    app::ControlConfig c;
    c.start = {0.5, 0.5, 0.0};
    c.goal_x_m = 5.0;
    c.goal_y_m = 0.5;
    return c;
  }

  void cycle() {
    clock_.advance(kPeriod);
    const hal::TimeNs now = clock_.now_ns();
    if (feedback_) {
      for (const can::Wheel w : {can::Wheel::kLeft, can::Wheel::kRight}) {
        const auto i = static_cast<std::size_t>(w);
        ticks_[i] += ticks_per_cycle_;
        can::WheelFeedback fb;
        fb.encoder_ticks = ticks_[i];
        fb.omega_rad_s = omega_rad_s_;
        fb.faults.e2e_error = fault_e2e_;
        hal::CanFrame f = can::encode(fb, w);
        fb_e2e_[i].protect(f);
        bus_.inject(f);
      }
    }
    camera_.write(app::CameraHealth{now, 0, ++frames_, 0, false});
    if (decisions_on_ && cycles_ % 10 == 0) {
      app::Decision d;
      d.sequence = ++seq_;
      d.t_capture_ns = now;
      d.v_m_s = 0.3;
      d.w_rad_s = 0.2;
      decisions_.write(d);
    }
    ++cycles_;
    task_.run(now);
  }

  // The last WHEEL_CMD sent (enable false when it does not decode).
  [[nodiscard]] can::WheelCommand last_command() const {
    can::WheelCommand c;
    if (can::decode(bus_.last_sent(), c) != can::DecodeStatus::kOk) c.enable = false;
    return c;
  }

  app::testing::FakeClock clock_;
  app::testing::FakeCanBus bus_;
  app::testing::FakeHost host_;
  exec::SafetySupervisor sup_;
  exec::DoubleBuffer<app::Decision> decisions_;
  exec::DoubleBuffer<app::CameraHealth> camera_;
  exec::DoubleBuffer<app::PoseSample> pose_;
  app::ControlTask task_;
  bool feedback_ = true;
  bool decisions_on_ = true;
  std::int32_t ticks_per_cycle_ = 20;
  double omega_rad_s_ = 3.0;  // the measured wheel speed the feedback reports
  bool fault_e2e_ = false;    // the feedback's FaultE2E (a controller refused a command)
  std::array<can::E2eSender, 2> fb_e2e_{can::E2eSender(can::e2e_data_id(can::ids::kWheelFbLeft)),
                                        can::E2eSender(can::e2e_data_id(can::ids::kWheelFbRight))};
  std::array<std::int32_t, 2> ticks_{0, 0};
  std::uint64_t frames_ = 0;
  std::uint64_t seq_ = 0;
  int cycles_ = 0;
};

}  // namespace parallax::test
