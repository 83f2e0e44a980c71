// parallax_dds_flood: another DDS participant that floods the robot's command topic, for the
// timing comparisons (tests/dds/realtime_flood.sh). Its own idlc types, plain Cyclone C API.
//
//   parallax_dds_flood <domain> <config> <seconds> [frame_id_bytes]
//     writes rt/goal_pose as fast as dds_write returns: every other sample a NaN goal, the
//     others a goal in a wrong frame whose frame_id is frame_id_bytes long (default 32768);
//     all must be rejected. Prints "written=N" at the end. Runs at nice 19, so it takes only
//     what the machine would otherwise leave idle.
#include <dds/dds.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "geometry_msgs/msg/PoseStamped.h"

namespace {
double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s <domain> <config> <seconds> [frame_id_bytes]\n", argv[0]);
    return 1;
  }
  (void)setpriority(PRIO_PROCESS, 0, 19);
  const auto domain = static_cast<dds_domainid_t>(std::strtoul(argv[1], nullptr, 10));
  const double seconds = std::strtod(argv[3], nullptr);
  const std::size_t big_bytes = argc > 4 ? std::strtoul(argv[4], nullptr, 10) : 32768;
  const dds_entity_t d = dds_create_domain(domain, argv[2]);
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  if (d < 0 || pp < 0) return 1;
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_entity_t t = dds_create_topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc,
                                          "rt/goal_pose", nullptr, nullptr);
  const dds_entity_t w = dds_create_writer(pp, t, q, nullptr);
  dds_delete_qos(q);
  if (w < 0) return 1;
  const std::string big(big_bytes, 'x');
  geometry_msgs_msg_dds__PoseStamped_ g{};
  g.pose.orientation.w = 1.0;
  g.pose.position.y = 3.0;
  unsigned long long written = 0;
  const double end = now_s() + seconds;
  for (unsigned long long i = 0; now_s() < end; ++i) {
    const bool nan = i % 2 == 0;
    g.header.frame_id = const_cast<char*>(nan ? "odom" : big.c_str());
    g.pose.position.x = nan ? std::nan("") : 3.0;
    if (dds_write(w, &g) == DDS_RETCODE_OK) ++written;
  }
  std::printf("written=%llu\n", written);
  dds_delete(pp);
  dds_delete(d);
  return 0;
}
