// A control task on fake HAL objects, stepped one 10 ms cycle at a time with wheel feedback,
// a healthy camera and a decision every 10 cycles (as tests/unit/app/control_task_test.cpp
// does), for the tests of what reaches the control task from the DDS side.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/app/control_task.hpp"
#include "firmware/can/messages.hpp"
#include "tests/unit/app/fakes.hpp"

namespace parallax::test {

class ControlRig {
 public:
  static constexpr hal::TimeNs kPeriod = 10 * hal::kNsPerMs;

  explicit ControlRig(const app::ControlConfig& c, telemetry::TelemetryQueue* queue = nullptr)
      : task_(c, clock_, bus_, sup_, decisions_, camera_, pose_, host_, queue) {}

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
    for (const can::Wheel w : {can::Wheel::kLeft, can::Wheel::kRight}) {
      const auto i = static_cast<std::size_t>(w);
      ticks_[i] += ticks_per_cycle;
      can::WheelFeedback fb;
      fb.encoder_ticks = ticks_[i];
      hal::CanFrame f = can::encode(fb, w);
      fb_e2e_[i].protect(f);
      bus_.inject(f);
    }
    camera_.write(app::CameraHealth{now, 0, ++frames_, 0, false});
    if (cycles_ % 10 == 0) {
      app::Decision d;
      d.sequence = ++seq_;
      d.t_capture_ns = now;
      d.v_m_s = 0.3;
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
  std::int32_t ticks_per_cycle = 20;

 private:
  std::array<can::E2eSender, 2> fb_e2e_{can::E2eSender(can::e2e_data_id(can::ids::kWheelFbLeft)),
                                        can::E2eSender(can::e2e_data_id(can::ids::kWheelFbRight))};
  std::array<std::int32_t, 2> ticks_{0, 0};
  std::uint64_t frames_ = 0;
  std::uint64_t seq_ = 0;
  int cycles_ = 0;
};

}  // namespace parallax::test
