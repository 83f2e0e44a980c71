// An independent ROS 2-style DDS participant for the loopback tests: its own idlc-generated
// types (built from the same rosidl-translated IDL, in a separate library), the plain
// Cyclone C API, QoS written out here as ROS 2's default profile -- nothing from
// firmware/telemetry/dds. Runs as a separate process so that samples cross the loopback
// network, not Cyclone's in-process shortcut.
//
//   ros2_peer recv-telemetry <domain> <config> <timeout_s>
//     prints "ready", then the first rt/cmd_vel and rt/odom samples as key=value lines
//     (odom also as its serialised bytes, "odom_cdr=<hex>"), then "done"; exit 0.
//   ros2_peer send-commands <domain> <config> <timeout_s>
//     prints "matched" when its rt/goal_pose and rt/parallax/estop writers see a reader,
//     waits for "go" on stdin, writes the scripted goals and estops (stamped with
//     CLOCK_REALTIME), prints "sent", and exits when stdin says "done" or closes.
// Exit 2 on a timeout, 1 on a DDS error.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "std_msgs/msg/Bool.h"
#include "tests/dds/ros2_qos.hpp"

namespace {

using parallax::test::ros_default_qos;
const auto now_s = parallax::test::mono_s;

void say(const char* line) {
  std::printf("%s\n", line);
  std::fflush(stdout);
}

// A line from stdin, waiting at most timeout_s; empty on timeout or EOF.
std::string read_line(double timeout_s) {
  std::string line;
  const double end = now_s() + timeout_s;
  while (now_s() < end) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    char c = 0;
    if (read(STDIN_FILENO, &c, 1) != 1) return line;
    if (c == '\n') return line;
    line.push_back(c);
  }
  return line;
}

int recv_telemetry(dds_entity_t pp, double timeout_s) {
  dds_qos_t* q = ros_default_qos();
  const dds_entity_t t_twist =
      dds_create_topic(pp, &geometry_msgs_msg_dds__Twist__desc, "rt/cmd_vel", nullptr, nullptr);
  const dds_entity_t t_odom =
      dds_create_topic(pp, &nav_msgs_msg_dds__Odometry__desc, "rt/odom", nullptr, nullptr);
  const dds_entity_t r_twist = dds_create_reader(pp, t_twist, q, nullptr);
  const dds_entity_t r_odom = dds_create_reader(pp, t_odom, q, nullptr);
  dds_delete_qos(q);
  if (r_twist < 0 || r_odom < 0) return 1;
  char type_name[128];
  dds_get_type_name(t_odom, type_name, sizeof type_name);
  std::printf("odom_type=%s\n", type_name);
  dds_get_type_name(t_twist, type_name, sizeof type_name);
  std::printf("twist_type=%s\n", type_name);
  say("ready");

  bool got_twist = false;
  bool got_odom = false;
  const double end = now_s() + timeout_s;
  while ((!got_twist || !got_odom) && now_s() < end) {
    if (!got_twist) {
      void* s[1] = {nullptr};
      dds_sample_info_t si;
      if (dds_take(r_twist, s, &si, 1, 1) > 0) {
        if (si.valid_data) {
          const auto* t = static_cast<const geometry_msgs_msg_dds__Twist_*>(s[0]);
          std::printf("twist_linear_x=%.17g\ntwist_linear_y=%.17g\ntwist_angular_z=%.17g\n",
                      t->linear.x, t->linear.y, t->angular.z);
          got_twist = true;
        }
        dds_return_loan(r_twist, s, 1);
      }
    }
    if (!got_odom) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si;
      if (dds_takecdr(r_odom, &sd, 1, &si, DDS_ANY_STATE) > 0) {
        if (si.valid_data) {
          const uint32_t n = ddsi_serdata_size(sd);
          std::string bytes(n, '\0');
          ddsi_serdata_to_ser(sd, 0, n, bytes.data());
          std::printf("odom_cdr=");
          for (unsigned char b : bytes)
            std::printf("%02x", b);
          std::printf("\n");
          nav_msgs_msg_dds__Odometry_ o{};
          if (ddsi_serdata_to_sample(sd, &o, nullptr, nullptr)) {
            std::printf("odom_frame_id=%s\nodom_child_frame_id=%s\n", o.header.frame_id,
                        o.child_frame_id);
            std::printf("odom_sec=%d\nodom_nanosec=%u\n", o.header.stamp.sec,
                        o.header.stamp.nanosec);
            std::printf("odom_x=%.17g\nodom_y=%.17g\nodom_qz=%.17g\nodom_qw=%.17g\n",
                        o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.orientation.z,
                        o.pose.pose.orientation.w);
            std::printf("odom_v=%.17g\nodom_w=%.17g\nodom_var_x=%.17g\n", o.twist.twist.linear.x,
                        o.twist.twist.angular.z, o.pose.covariance[0]);
            dds_sample_free(&o, &nav_msgs_msg_dds__Odometry__desc, DDS_FREE_CONTENTS);
            got_odom = true;
          }
        }
        ddsi_serdata_unref(sd);
      }
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  if (!got_twist || !got_odom) {
    say("timeout");
    return 2;
  }
  say("done");
  return 0;
}

geometry_msgs_msg_dds__PoseStamped_ goal(const char* frame, double x, double y, double age_s) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const auto t_ns =
      static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec - static_cast<int64_t>(age_s * 1e9);
  geometry_msgs_msg_dds__PoseStamped_ g{};
  g.header.stamp.sec = static_cast<int32_t>(t_ns / 1000000000);
  g.header.stamp.nanosec = static_cast<uint32_t>(t_ns % 1000000000);
  g.header.frame_id = const_cast<char*>(frame);
  g.pose.position.x = x;
  g.pose.position.y = y;
  g.pose.orientation.w = 1.0;
  return g;
}

bool wait_matched(dds_entity_t w, double end) {
  while (now_s() < end) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(w, &st) == 0 && st.current_count > 0) return true;
    dds_sleepfor(DDS_MSECS(10));
  }
  return false;
}

int send_commands(dds_entity_t pp, double timeout_s) {
  dds_qos_t* q = ros_default_qos();
  const dds_entity_t t_goal = dds_create_topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc,
                                               "rt/goal_pose", nullptr, nullptr);
  const dds_entity_t t_estop =
      dds_create_topic(pp, &std_msgs_msg_dds__Bool__desc, "rt/parallax/estop", nullptr, nullptr);
  const dds_entity_t w_goal = dds_create_writer(pp, t_goal, q, nullptr);
  const dds_entity_t w_estop = dds_create_writer(pp, t_estop, q, nullptr);
  dds_delete_qos(q);
  if (w_goal < 0 || w_estop < 0) return 1;
  const double end = now_s() + timeout_s;
  if (!wait_matched(w_goal, end) || !wait_matched(w_estop, end)) {
    say("timeout");
    return 2;
  }
  say("matched");
  if (read_line(end - now_s()) != "go") return 2;

  // The script; the test knows it by heart (dds_loopback_test.cpp).
  auto g = goal("odom", 3.0, 4.0, 0.0);  // accepted
  dds_write(w_goal, &g);
  g = goal("odom", std::nan(""), 4.0, 0.0);  // non_finite
  dds_write(w_goal, &g);
  g = goal("odom", 10.0, 4.0, 0.0);  // outside_arena
  dds_write(w_goal, &g);
  g = goal("map", 3.0, 4.0, 0.0);  // wrong_frame
  dds_write(w_goal, &g);
  g = goal("odom", 3.0, 4.0, 30.0);  // stale
  dds_write(w_goal, &g);
  g = goal("odom", 3.0, 4.0, -30.0);  // future
  dds_write(w_goal, &g);
  g = goal("odom", 3.0, 4.0, 0.0);
  g.header.stamp.nanosec = 1500000000U;  // bad_stamp
  dds_write(w_goal, &g);
  g = goal("odom", 2.0, 2.5, 0.0);  // accepted, the newest
  dds_write(w_goal, &g);
  std_msgs_msg_dds__Bool_ b{};
  b.data = true;
  dds_write(w_estop, &b);
  b.data = false;
  dds_write(w_estop, &b);
  say("sent");
  read_line(end - now_s());  // "done" or EOF: keep the writers until the test has read all
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s recv-telemetry|send-commands <domain> <config> <timeout_s>\n",
                 argv[0]);
    return 1;
  }
  const auto domain = static_cast<dds_domainid_t>(std::strtoul(argv[2], nullptr, 10));
  const dds_entity_t d = dds_create_domain(domain, argv[3]);
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  if (d < 0 || pp < 0) {
    std::fprintf(stderr, "DDS: %s\n", dds_strretcode(d < 0 ? d : pp));
    return 1;
  }
  const double timeout_s = std::strtod(argv[4], nullptr);
  const std::string mode = argv[1];
  const int rc = mode == "recv-telemetry"  ? recv_telemetry(pp, timeout_s)
                 : mode == "send-commands" ? send_commands(pp, timeout_s)
                                           : 1;
  dds_delete(pp);
  dds_delete(d);
  return rc;
}
