#include "firmware/telemetry/dds/dds_writer.hpp"

#include "firmware/telemetry/dds/ros_qos.hpp"

namespace parallax::telemetry::dds {

DdsWriter::DdsWriter(dds_entity_t participant, const dds_topic_descriptor_t* type,
                     const char* topic) {
  if (participant <= 0) return;
  topic_ = dds_create_topic(participant, type, topic, nullptr, nullptr);
  if (topic_ < 0) return;
  dds_qos_t* q = make_ros_default_qos();
  writer_ = dds_create_writer(participant, topic_, q, nullptr);
  dds_delete_qos(q);
}

DdsWriter::~DdsWriter() {
  if (writer_ > 0) dds_delete(writer_);
  if (topic_ > 0) dds_delete(topic_);
}

bool DdsWriter::write(const void* sample) {
  if (writer_ <= 0 || dds_write(writer_, sample) < 0) {
    ++failed_;
    return false;
  }
  ++written_;
  return true;
}

std::uint32_t DdsWriter::matched() const {
  dds_publication_matched_status_t st{};
  if (writer_ <= 0 || dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

}  // namespace parallax::telemetry::dds
