#include "firmware/telemetry/dds/dds_reader.hpp"

#include "firmware/telemetry/dds/ros_qos.hpp"

namespace parallax::telemetry::dds {

DdsReader::DdsReader(dds_entity_t participant, const dds_topic_descriptor_t* type,
                     const char* topic) {
  if (participant <= 0) return;
  topic_ = dds_create_topic(participant, type, topic, nullptr, nullptr);
  if (topic_ < 0) return;
  dds_qos_t* q = make_ros_default_qos();
  reader_ = dds_create_reader(participant, topic_, q, nullptr);
  dds_delete_qos(q);
}

DdsReader::~DdsReader() {
  if (reader_ > 0) dds_delete(reader_);
  if (topic_ > 0) dds_delete(topic_);
}

std::uint32_t DdsReader::matched() const {
  dds_subscription_matched_status_t st{};
  if (reader_ <= 0 || dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return st.current_count;
}

}  // namespace parallax::telemetry::dds
