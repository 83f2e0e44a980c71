// The user-space bus on the host: the shared transport suite, plus what only it has (raw
// datagram hygiene, seeded fault injection, several processes).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

#include "hal/linux/open_can_bus.hpp"
#include "hal/linux/socketcan_bus.hpp"
#include "hal/linux/udp_can_bus.hpp"
#include "tests/support/bus_conformance.hpp"

namespace parallax::testing {
namespace {

using hal::linux_backend::UdpCanBus;

std::string unique_bus() {
  return "test-" + std::to_string(getpid());
}
std::string udp_spec() {
  return "udp:" + unique_bus();
}

INSTANTIATE_TEST_SUITE_P(UserSpace, BusConformance,
                         ::testing::Values(BusParam{"udp", &udp_spec, true}), param_name);

TEST(UdpCanBus, MalformedDatagramsAreCountedNotDelivered) {
  UdpCanBus bus(unique_bus());
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(UdpCanBus::base_port(unique_bus()) + bus.slot()));
  const char junk[5] = {1, 2, 3, 4, 5};
  sendto(fd, junk, sizeof(junk), 0, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  hal::CanFrame bad_len;
  bad_len.can_id = 0x100;
  bad_len.len = 12;
  sendto(fd, &bad_len, sizeof(bad_len), 0, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  close(fd);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.counters().rx_malformed, 2U);
  EXPECT_EQ(bus.counters().rx_frames, 0U);
}

TEST(UdpCanBus, InjectedLossAndCorruptionAreSeededAndCounted) {
  auto run = [](std::uint64_t seed) {
    UdpCanBus tx(unique_bus(), {0.3, 0.2, seed});
    UdpCanBus rx(unique_bus());
    std::string seen;
    for (std::uint8_t i = 0; i < 100; ++i) {
      const std::uint8_t d[] = {i, 0, 0, 0};
      tx.send(hal::make_frame(0x100, d, 4));
    }
    hal::CanFrame f;
    while (rx.receive(f, 50 * hal::kNsPerMs) == hal::CanStatus::kOk) {
      seen +=
          std::to_string(f.data[0]) + ":" + std::to_string(f.data[1] | f.data[2] | f.data[3]) + ",";
    }
    EXPECT_GT(tx.fault_counters().injected_losses, 15U);
    EXPECT_LT(tx.fault_counters().injected_losses, 45U);
    EXPECT_GT(tx.fault_counters().injected_corruptions, 5U);
    EXPECT_EQ(rx.counters().rx_frames, 100U - tx.fault_counters().injected_losses);
    return seen;
  };
  const std::string first = run(42);
  EXPECT_EQ(first, run(42));  // same seed, same faults
  EXPECT_NE(first, run(43));
}

TEST(UdpCanBus, NodesInSeparateProcessesTalk) {
  const std::string name = unique_bus();  // before fork: the child has another pid
  UdpCanBus parent(name);
  ASSERT_TRUE(parent.is_open());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    UdpCanBus node(name);
    hal::CanFrame f;
    // echo: wait for the parent's frame, answer with id+1
    if (node.receive(f, 2 * hal::kNsPerS) != hal::CanStatus::kOk) _exit(3);
    f.can_id += 1;
    node.send(f);
    _exit(0);
  }
  usleep(100000);  // let the child bind its slot
  const std::uint8_t d[] = {7};
  parent.send(hal::make_frame(0x010, d, 1));
  hal::CanFrame f;
  ASSERT_EQ(parent.receive(f, 2 * hal::kNsPerS), hal::CanStatus::kOk);
  EXPECT_EQ(f.id(), 0x011U);
  int status = 0;
  waitpid(child, &status, 0);
  // a crash (signal) must fail too: WEXITSTATUS is meaningless unless WIFEXITED
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
}

TEST(UdpCanBus, SlotsRunOutWithAClearError) {
  std::vector<std::unique_ptr<UdpCanBus>> nodes;
  for (int i = 0; i < UdpCanBus::kSlots; ++i) {
    nodes.push_back(std::make_unique<UdpCanBus>(unique_bus()));
    ASSERT_TRUE(nodes.back()->is_open()) << nodes.back()->error();
  }
  UdpCanBus extra(unique_bus());
  EXPECT_FALSE(extra.is_open());
  EXPECT_NE(extra.error().find("slots"), std::string::npos) << extra.error();
  EXPECT_EQ(extra.send(hal::CanFrame{}), hal::CanStatus::kClosed);
}

TEST(OpenCanBus, UnknownSpecsAreRefusedClearly) {
  auto r = hal::linux_backend::open_can_bus("serial:ttyS0");
  EXPECT_FALSE(r.bus);
  EXPECT_NE(r.error.find("udp:NAME or socketcan:IFACE"), std::string::npos) << r.error;
  r = hal::linux_backend::open_can_bus("udp:");
  EXPECT_FALSE(r.bus);
  EXPECT_FALSE(r.error.empty());
}

TEST(SocketCanBus, MissingKernelSupportOrInterfaceIsAClearErrorNotACrash) {
  // On this host the kernel has no AF_CAN; inside the VM the interface does not exist.
  hal::linux_backend::SocketCanBus bus("pxnone0");
  ASSERT_FALSE(bus.is_open());
  EXPECT_TRUE(bus.error().find("AF_CAN") != std::string::npos ||
              bus.error().find("not found") != std::string::npos)
      << bus.error();
  EXPECT_EQ(bus.state(), hal::CanBusState::kClosed);
  hal::CanFrame f;
  EXPECT_EQ(bus.send(f), hal::CanStatus::kClosed);
  EXPECT_EQ(bus.receive(f, 0), hal::CanStatus::kClosed);
}

}  // namespace
}  // namespace parallax::testing
