// The user-space bus on the host: the shared transport suite, plus what only it has (raw
// datagram hygiene, seeded fault injection, several processes).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

#include "hal/linux/can_error_state.hpp"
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

sockaddr_in loopback(std::uint16_t port, std::uint32_t host = INADDR_LOOPBACK) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(host);
  a.sin_port = htons(port);
  return a;
}

// A raw UDP socket bound to `from` (port 0: an ephemeral one), or -1.
int raw_sender(const sockaddr_in& from) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd >= 0 && bind(fd, reinterpret_cast<const sockaddr*>(&from), sizeof(from)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// The port of `slot` (mod the block) of the test's bus.
std::uint16_t port_of(int slot) {
  return static_cast<std::uint16_t>(UdpCanBus::base_port(unique_bus()) + slot % UdpCanBus::kSlots);
}

void send_raw(int fd, const void* bytes, std::size_t n, std::uint16_t to_port) {
  const sockaddr_in to = loopback(to_port);
  ASSERT_EQ(sendto(fd, bytes, n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)),
            static_cast<ssize_t>(n));
}

TEST(UdpCanBus, MalformedDatagramsAreCountedNotDelivered) {
  UdpCanBus bus(unique_bus());
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const int fd = raw_sender(loopback(port_of(bus.slot() + 1)));  // a node of the bus
  ASSERT_GE(fd, 0);
  const char junk[5] = {1, 2, 3, 4, 5};
  send_raw(fd, junk, sizeof(junk), port_of(bus.slot()));
  hal::CanFrame bad_len;
  bad_len.can_id = 0x100;
  bad_len.len = 12;
  send_raw(fd, &bad_len, sizeof(bad_len), port_of(bus.slot()));
  close(fd);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.counters().rx_malformed, 2U);
  EXPECT_EQ(bus.counters().rx_frames, 0U);
}

// The documented boundary (udp_can_bus.hpp, "Single-user"), first half: a sender that holds
// no port of the bus's block is not heard — neither its data frames nor its error frames.
TEST(UdpCanBus, DatagramsFromOutsideTheBlockAreDroppedAndCounted) {
  UdpCanBus bus(unique_bus());
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const std::uint8_t d[] = {1};
  const hal::CanFrame data = hal::make_frame(0x100, d, 1);
  const hal::CanFrame bus_off = hal::linux_backend::make_bus_off_error_frame();
  const int ephemeral = raw_sender(loopback(0));
  ASSERT_GE(ephemeral, 0);
  send_raw(ephemeral, &data, sizeof(data), port_of(bus.slot()));
  send_raw(ephemeral, &bus_off, sizeof(bus_off), port_of(bus.slot()));
  close(ephemeral);
  // The right port number, but from another loopback address.
  const int other_host = raw_sender(loopback(port_of(bus.slot() + 1), INADDR_LOOPBACK + 1));
  ASSERT_GE(other_host, 0);
  send_raw(other_host, &bus_off, sizeof(bus_off), port_of(bus.slot()));
  close(other_host);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.fault_counters().rx_foreign, 3U);
  EXPECT_EQ(bus.state(), hal::CanBusState::kErrorActive);
  EXPECT_EQ(bus.counters().rx_error_frames, 0U);
  EXPECT_EQ(bus.counters().rx_frames, 0U);
}

// Second half: UDP carries no sender identity, so a process of any local user that binds a
// free slot is a node — here one that puts the bus's nodes bus-off. This is why the bus is
// single-user; a change that closes the gap must change this test and the header together.
TEST(UdpCanBus, AnyLocalUserHoldingAFreeSlotIsANode) {
  UdpCanBus bus(unique_bus());
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const std::uint16_t free_port = port_of(bus.slot() + 1);
  const std::uint16_t target = port_of(bus.slot());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (geteuid() == 0 && setuid(65534) != 0) _exit(2);  // another user, when we can
    const int fd = raw_sender(loopback(free_port));
    if (fd < 0) _exit(3);
    const hal::CanFrame bus_off = hal::linux_backend::make_bus_off_error_frame();
    const sockaddr_in to = loopback(target);
    const bool sent = sendto(fd, &bus_off, sizeof(bus_off), 0,
                             reinterpret_cast<const sockaddr*>(&to), sizeof(to)) > 0;
    _exit(sent ? 0 : 4);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.state(), hal::CanBusState::kBusOff);
  EXPECT_EQ(bus.fault_counters().rx_foreign, 0U);
  EXPECT_TRUE(bus.recover());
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
