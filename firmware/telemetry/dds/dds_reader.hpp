// A topic and its reader with ROS 2's default QoS (ros_qos.hpp), read by polling: take()
// hands each waiting sample (loaned, valid only during the call) to a visitor, at most
// max_samples per call, and never blocks.
#pragma once

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>

namespace parallax::telemetry::dds {

class DdsReader {
 public:
  DdsReader(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* topic);
  ~DdsReader();
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  [[nodiscard]] bool ok() const { return reader_ > 0; }
  // Calls visit(const void* sample) for every valid sample taken; returns how many.
  template <class Visit>
  std::size_t take(Visit&& visit, std::size_t max_samples = kBatch);
  // Writers currently matched.
  [[nodiscard]] std::uint32_t matched() const;
  [[nodiscard]] dds_entity_t handle() const { return reader_; }

  static constexpr std::size_t kBatch = 16;

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
};

template <class Visit>
std::size_t DdsReader::take(Visit&& visit, std::size_t max_samples) {
  if (reader_ <= 0) return 0;
  if (max_samples > kBatch) max_samples = kBatch;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const dds_return_t n =
      dds_take(reader_, samples, infos, max_samples, static_cast<std::uint32_t>(max_samples));
  if (n <= 0) return 0;
  std::size_t valid = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;  // an instance state change, not a sample
    visit(static_cast<const void*>(samples[i]));
    ++valid;
  }
  dds_return_loan(reader_, samples, n);
  return valid;
}

}  // namespace parallax::telemetry::dds
