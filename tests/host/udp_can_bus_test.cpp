// The user-space bus on the host: the shared transport suite, plus what only it has (raw
// datagram hygiene, seeded fault injection, several processes).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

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

// The documented datagram (udp_can_bus.hpp), written out here rather than by the bus, so
// the test pins the format: "PXC" 01, the tag little-endian, the raw can_frame.
using Datagram = std::array<std::uint8_t, 24>;
Datagram datagram(const hal::CanFrame& f, std::uint32_t tag) {
  Datagram d{0x50,
             0x58,
             0x43,
             0x01,
             static_cast<std::uint8_t>(tag),
             static_cast<std::uint8_t>(tag >> 8U),
             static_cast<std::uint8_t>(tag >> 16U),
             static_cast<std::uint8_t>(tag >> 24U)};
  static_assert(sizeof(f) == 16);
  std::memcpy(d.data() + 8, &f, sizeof(f));
  return d;
}
Datagram datagram(const hal::CanFrame& f) {
  return datagram(f, UdpCanBus::bus_tag(unique_bus()));
}

TEST(UdpCanBus, TheBusTagIsTheFoldedFnv1a64OfTheName) {
  static_assert(UdpCanBus::kDatagramSize == sizeof(Datagram));
  // Values computed outside the code (FNV-1a 64, the halves xor-ed), for other tools.
  EXPECT_EQ(UdpCanBus::bus_tag(""), 0x4FD0BFC1U);
  EXPECT_EQ(UdpCanBus::bus_tag("sim"), 0xDEA4218DU);
  EXPECT_EQ(UdpCanBus::base_port("sim"), 14544U);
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
  const Datagram too_long = datagram(bad_len);
  send_raw(fd, too_long.data(), too_long.size(), port_of(bus.slot()));
  const std::uint8_t d[] = {1};
  const hal::CanFrame good = hal::make_frame(0x100, d, 1);
  // The format before the tag (the bare 16-byte can_frame) and a wrong magic or version.
  send_raw(fd, &good, sizeof(good), port_of(bus.slot()));
  Datagram wrong_version = datagram(good);
  wrong_version[3] = 0x02;
  send_raw(fd, wrong_version.data(), wrong_version.size(), port_of(bus.slot()));
  // The right header with a byte more or less.
  const Datagram ok = datagram(good);
  send_raw(fd, ok.data(), ok.size() - 1, port_of(bus.slot()));
  std::array<std::uint8_t, 25> longer{};
  std::memcpy(longer.data(), ok.data(), ok.size());
  send_raw(fd, longer.data(), longer.size(), port_of(bus.slot()));
  send_raw(fd, ok.data(), ok.size(), port_of(bus.slot()));  // and one good datagram
  close(fd);
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kOk);
  EXPECT_EQ(f.id(), 0x100U);
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.counters().rx_malformed, 6U);
  EXPECT_EQ(bus.counters().rx_frames, 1U);
  EXPECT_EQ(bus.fault_counters().rx_other_bus, 0U);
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
  const Datagram data_dg = datagram(data);
  const Datagram bus_off_dg = datagram(bus_off);
  send_raw(ephemeral, data_dg.data(), data_dg.size(), port_of(bus.slot()));
  send_raw(ephemeral, bus_off_dg.data(), bus_off_dg.size(), port_of(bus.slot()));
  close(ephemeral);
  // The right port number, but from another loopback address.
  const int other_host = raw_sender(loopback(port_of(bus.slot() + 1), INADDR_LOOPBACK + 1));
  ASSERT_GE(other_host, 0);
  send_raw(other_host, bus_off_dg.data(), bus_off_dg.size(), port_of(bus.slot()));
  close(other_host);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(bus.fault_counters().rx_foreign, 3U);
  EXPECT_EQ(bus.state(), hal::CanBusState::kErrorActive);
  EXPECT_EQ(bus.counters().rx_error_frames, 0U);
  EXPECT_EQ(bus.counters().rx_frames, 0U);
}

// Second half: UDP carries no sender identity, so a process of any local user that binds a
// free slot is a node — here one that puts the bus's nodes bus-off (the bus tag is the
// name's hash, no secret). This is why the bus is single-user; a change that closes the gap
// must change this test and the header together.
TEST(UdpCanBus, AnyLocalUserHoldingAFreeSlotIsANode) {
  UdpCanBus bus(unique_bus());
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const std::uint16_t free_port = port_of(bus.slot() + 1);
  const std::uint16_t target = port_of(bus.slot());
  const Datagram bus_off = datagram(hal::linux_backend::make_bus_off_error_frame());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (geteuid() == 0 && setuid(65534) != 0) _exit(2);  // another user, when we can
    const int fd = raw_sender(loopback(free_port));
    if (fd < 0) _exit(3);
    const sockaddr_in to = loopback(target);
    const bool sent = sendto(fd, bus_off.data(), bus_off.size(), 0,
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

// The CI incident: missions m25469 and m25472 ran at once, their buses had the same port
// block, and each firmware heard the other's frames (refused them: bad MAC, bad counter;
// 36419 CAN errors, the robot stopped). With the bus tag two buses that share a block are
// independent, apart from sharing its kSlots ports.
TEST(UdpCanBus, BusesSharingAPortBlockDoNotHearEachOther) {
  EXPECT_EQ(UdpCanBus::base_port("m25469"), UdpCanBus::base_port("m25472"));
  EXPECT_NE(UdpCanBus::bus_tag("m25469"), UdpCanBus::bus_tag("m25472"));
  // Two names of this process with the same block (about 45 tries for 1400 blocks).
  std::map<std::uint16_t, std::string> seen;
  std::string a;
  std::string b;
  for (int i = 0; i < 100000 && a.empty(); ++i) {
    const std::string name = unique_bus() + "-share-" + std::to_string(i);
    const auto [it, fresh] = seen.emplace(UdpCanBus::base_port(name), name);
    if (!fresh) {
      a = it->second;
      b = name;
    }
  }
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(UdpCanBus::base_port(a), UdpCanBus::base_port(b));
  ASSERT_NE(UdpCanBus::bus_tag(a), UdpCanBus::bus_tag(b));
  UdpCanBus a1(a);
  UdpCanBus a2(a);
  UdpCanBus b1(b);
  UdpCanBus b2(b);
  for (const UdpCanBus* n : {&a1, &a2, &b1, &b2})
    ASSERT_TRUE(n->is_open()) << n->error();

  const std::uint8_t da[] = {0xA};
  const std::uint8_t db[] = {0xB};
  ASSERT_EQ(a1.send(hal::make_frame(0x123, da, 1)), hal::CanStatus::kOk);
  ASSERT_EQ(b1.send(hal::make_frame(0x456, db, 1)), hal::CanStatus::kOk);
  hal::CanFrame f;
  ASSERT_EQ(a2.receive(f, 200 * hal::kNsPerMs), hal::CanStatus::kOk);  // each its own bus's
  EXPECT_EQ(f.id(), 0x123U);
  EXPECT_EQ(f.data[0], 0xA);
  ASSERT_EQ(b2.receive(f, 200 * hal::kNsPerMs), hal::CanStatus::kOk);
  EXPECT_EQ(f.id(), 0x456U);
  EXPECT_EQ(f.data[0], 0xB);
  ASSERT_EQ(a1.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);  // not b1's
  ASSERT_EQ(b1.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);  // not a1's
  EXPECT_EQ(a2.receive(f, 50 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(b2.receive(f, 50 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  for (const UdpCanBus* n : {&a1, &a2, &b1, &b2}) {
    EXPECT_TRUE(n->kernel_filter()) << n->name();
    EXPECT_EQ(n->fault_counters().rx_other_bus, 0U) << n->name();  // dropped in the kernel
    EXPECT_EQ(n->fault_counters().rx_foreign, 0U) << n->name();
    EXPECT_EQ(n->counters().rx_malformed, 0U) << n->name();  // not a CAN error either
  }
  EXPECT_EQ(a2.counters().rx_frames, 1U);
  EXPECT_EQ(b2.counters().rx_frames, 1U);
  EXPECT_EQ(a1.counters().rx_frames + b1.counters().rx_frames, 0U);

  // An error frame of one bus (bus-off) leaves the other alone.
  ASSERT_EQ(a1.send(hal::linux_backend::make_bus_off_error_frame()), hal::CanStatus::kOk);
  EXPECT_EQ(a2.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(a2.state(), hal::CanBusState::kBusOff);
  EXPECT_EQ(b1.receive(f, 100 * hal::kNsPerMs), hal::CanStatus::kTimeout);
  EXPECT_EQ(b1.state(), hal::CanBusState::kErrorActive);
  EXPECT_EQ(b1.counters().rx_error_frames, 0U);
  EXPECT_EQ(b1.fault_counters().rx_other_bus, 0U);

  // The limit that stays: the two buses share the block's kSlots ports.
  std::vector<std::unique_ptr<UdpCanBus>> more;
  for (int i = 4; i < UdpCanBus::kSlots; ++i) {
    more.push_back(std::make_unique<UdpCanBus>(i % 2 == 0 ? a : b));
    ASSERT_TRUE(more.back()->is_open()) << more.back()->error();
  }
  UdpCanBus extra(b);
  EXPECT_FALSE(extra.is_open());
  EXPECT_NE(extra.error().find("another bus"), std::string::npos) << extra.error();
}

// Two buses sharing a block, one of them busy (another HIL mission): its datagrams reach every
// port of the block, so before the kernel filter they were queued ahead of this bus's frames,
// receive() gave up after 64 of them (its bound) and a frame of this bus sent before the
// reader woke was read calls later. A lockstep mission then ran differently with another
// mission on a bus sharing its block (paper6x6: goal at 41.8 s instead of 35.4 s under such
// a flood). Now the other bus's datagrams never reach the queue.
TEST(UdpCanBus, ABusyBusSharingTheBlockDelaysNoFrameOfThisBus) {
  std::map<std::uint16_t, std::string> seen;
  std::string a;
  std::string b;
  for (int i = 0; i < 100000 && a.empty(); ++i) {
    const std::string name = unique_bus() + "-busy-" + std::to_string(i);
    const auto [it, fresh] = seen.emplace(UdpCanBus::base_port(name), name);
    if (!fresh) {
      a = it->second;
      b = name;
    }
  }
  ASSERT_FALSE(a.empty());
  UdpCanBus reader(a);
  UdpCanBus writer(a);
  UdpCanBus busy(b);
  for (const UdpCanBus* n : {&reader, &writer, &busy})
    ASSERT_TRUE(n->is_open()) << n->error();
  const std::uint8_t d[] = {0xB};
  for (int i = 0; i < 500; ++i)
    ASSERT_EQ(busy.send(hal::make_frame(0x181, d, 1)), hal::CanStatus::kOk);
  const std::uint8_t mine[] = {0xA};
  ASSERT_EQ(writer.send(hal::make_frame(0x100, mine, 1)), hal::CanStatus::kOk);
  hal::CanFrame f;
  ASSERT_EQ(reader.receive(f, 200 * hal::kNsPerMs), hal::CanStatus::kOk)
      << "this bus's frame is stuck behind " << reader.fault_counters().rx_other_bus
      << " datagrams of the other bus";
  EXPECT_EQ(f.id(), 0x100U);
  EXPECT_EQ(f.data[0], 0xA);
  EXPECT_EQ(reader.fault_counters().rx_other_bus, 0U);
  EXPECT_EQ(reader.counters().rx_frames, 1U);
  EXPECT_EQ(reader.receive(f, 0), hal::CanStatus::kTimeout);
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
