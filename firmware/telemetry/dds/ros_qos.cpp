#include "firmware/telemetry/dds/ros_qos.hpp"

namespace parallax::telemetry::dds {

dds_qos_t* make_ros_default_qos(int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_writer_data_lifecycle(q, false);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, kWriterMaxBlocking);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

}  // namespace parallax::telemetry::dds
