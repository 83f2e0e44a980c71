#include "firmware/telemetry/dds/dds_telemetry.hpp"

#include <cstring>

#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "firmware/telemetry/dds/dds_reader.hpp"
#include "firmware/telemetry/dds/dds_writer.hpp"
#include "firmware/telemetry/dds/detections_message.hpp"
#include "firmware/telemetry/dds/ros_conventions.hpp"
#include "firmware/telemetry/dds/ros_messages.hpp"
#include "std_msgs/msg/Bool.h"
#include "vision_msgs/msg/Detection2DArray.h"

namespace parallax::telemetry::dds {

struct DdsTelemetry::Impl {
  explicit Impl(const DdsTelemetryConfig& c)
      : config(c),
        participant(c.dds),
        cmd_vel(participant.handle(), &geometry_msgs_msg_dds__Twist__desc, kTopicCmdVel),
        odom(participant.handle(), &nav_msgs_msg_dds__Odometry__desc, kTopicOdom),
        detections(participant.handle(), &vision_msgs_msg_dds__Detection2DArray__desc,
                   kTopicDetections),
        decision(participant.handle(), &parallax_msgs_msg_dds__Decision__desc, kTopicDecision),
        diagnostics(participant.handle(), &diagnostic_msgs_msg_dds__DiagnosticArray__desc,
                    kTopicDiagnostics),
        goal(participant.handle(), &geometry_msgs_msg_dds__PoseStamped__desc, kTopicGoalPose),
        estop(participant.handle(), &std_msgs_msg_dds__Bool__desc, kTopicEstop) {}

  bool write(DdsWriter& w, const void* sample) {
    if (w.write(sample)) return true;
    ++stats.write_failures;
    return false;
  }

  DdsTelemetryConfig config;
  DdsParticipant participant;
  DdsWriter cmd_vel;
  DdsWriter odom;
  DdsWriter detections;
  DdsWriter decision;
  DdsWriter diagnostics;
  DdsReader goal;
  DdsReader estop;
  CommandStats stats{};
  // Message storage, sized once: publishing fills these in place.
  nav_msgs_msg_dds__Odometry_ odom_msg{};
  parallax_msgs_msg_dds__Decision_ decision_msg{};
  DetectionsMessage detections_msg;
  DiagnosticsMessage diagnostics_msg;
};

DdsTelemetry::DdsTelemetry(const DdsTelemetryConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}

DdsTelemetry::~DdsTelemetry() = default;

bool DdsTelemetry::ok() const {
  const Impl& i = *impl_;
  return i.participant.ok() && i.cmd_vel.ok() && i.odom.ok() && i.detections.ok() &&
         i.decision.ok() && i.diagnostics.ok() && i.goal.ok() && i.estop.ok();
}

bool DdsTelemetry::publish_cmd_vel(hal::TimeNs /*stamp_ns*/, double v_m_s, double w_rad_s) {
  const geometry_msgs_msg_dds__Twist_ t = make_twist(v_m_s, w_rad_s);
  return impl_->write(impl_->cmd_vel, &t);
}

bool DdsTelemetry::publish_odom(const OdomSample& s) {
  fill_odometry(s, impl_->odom_msg);
  return impl_->write(impl_->odom, &impl_->odom_msg);
}

bool DdsTelemetry::publish_decision(const DecisionSample& s) {
  fill_decision(s, impl_->decision_msg);
  return impl_->write(impl_->decision, &impl_->decision_msg);
}

bool DdsTelemetry::publish_detections(const DetectionsSample& s) {
  return impl_->write(impl_->detections, &impl_->detections_msg.fill(s));
}

bool DdsTelemetry::publish_diagnostics(const DiagnosticsSample& s) {
  return impl_->write(impl_->diagnostics, &impl_->diagnostics_msg.fill(s, impl_->stats));
}

bool DdsTelemetry::poll_goal(hal::TimeNs now_ns, GoalCommand& out) {
  Impl& i = *impl_;
  bool got = false;
  i.goal.take([&](const void* p) {
    const auto& m = *static_cast<const geometry_msgs_msg_dds__PoseStamped_*>(p);
    const GoalVerdict v = validate_goal(goal_input(m), i.config.goal, now_ns);
    if (!v.accepted()) {
      i.stats.rejected.count(v.reason);
      return;
    }
    ++i.stats.goals_accepted;
    out = v.goal;
    got = true;
  });
  return got;
}

bool DdsTelemetry::poll_estop(EstopCommand& out) {
  Impl& i = *impl_;
  bool got = false;
  EstopCommand cmd;
  i.estop.take([&](const void* p) {
    const auto& m = *static_cast<const std_msgs_msg_dds__Bool_*>(p);
    // The byte as received: Cyclone's C type is bool, but read it as a byte so that a
    // malformed value (neither 0 nor 1) is rejected rather than coerced.
    std::uint8_t raw = 0;
    static_assert(sizeof(m.data) == sizeof(raw));
    std::memcpy(&raw, &m.data, sizeof(raw));
    const EstopVerdict v = validate_estop(raw);
    if (!v.accepted()) {
      i.stats.rejected.count(v.reason);
      return;
    }
    ++i.stats.estops_accepted;
    cmd.engage = cmd.engage || v.engage;
    cmd.release = !v.engage;
    got = true;
  });
  if (got) out = cmd;
  return got;
}

const CommandStats& DdsTelemetry::command_stats() const {
  return impl_->stats;
}
std::uint32_t DdsTelemetry::cmd_vel_subscribers() const {
  return impl_->cmd_vel.matched();
}
std::uint32_t DdsTelemetry::odom_subscribers() const {
  return impl_->odom.matched();
}
std::uint32_t DdsTelemetry::goal_publishers() const {
  return impl_->goal.matched();
}
std::uint32_t DdsTelemetry::estop_publishers() const {
  return impl_->estop.matched();
}

}  // namespace parallax::telemetry::dds
