// A topic and its writer with ROS 2's default QoS (ros_qos.hpp). write() never waits longer
// than kWriterMaxBlocking; a failed write is counted, not retried.
#pragma once

#include <dds/dds.h>

#include <cstdint>

namespace parallax::telemetry::dds {

class DdsWriter {
 public:
  DdsWriter(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* topic);
  ~DdsWriter();
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;

  [[nodiscard]] bool ok() const { return writer_ > 0; }
  // sample: the idlc-generated C struct of this writer's type.
  bool write(const void* sample);
  // Readers currently matched (a ROS 2 subscriber, parallax-monitor, a test peer).
  [[nodiscard]] std::uint32_t matched() const;
  [[nodiscard]] std::uint64_t written() const { return written_; }
  [[nodiscard]] std::uint64_t failed() const { return failed_; }
  [[nodiscard]] dds_entity_t handle() const { return writer_; }

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t writer_ = 0;
  std::uint64_t written_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace parallax::telemetry::dds
