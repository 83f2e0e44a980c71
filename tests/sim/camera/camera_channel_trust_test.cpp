// The camera channel does not trust the segment: it opens only this user's 0600 segment,
// maps it read-only, validates the geometry once and never reads a size from the segment
// again — on either side — so garbage written into a live segment cannot make the reader or
// the writer copy outside the mapping or divide by zero.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "hal/sim_link/shared_memory.hpp"
#include "hal/sim_link/shm_stereo_camera.hpp"
#include "sim_hal/camera/camera_writer.hpp"
#include "tests/sim/shm_test_util.hpp"

namespace parallax::sim {
namespace {

namespace ipc = hal::sim_link;
using hal::sim_link::camera_shm_name;
using hal::sim_link::CameraChannelHeader;
using hal::sim_link::ShmStereoCamera;

constexpr std::uint16_t kW = 32;
constexpr std::uint16_t kH = 24;

std::string channel(const char* tag) {
  return test::unique_shm_name("trust-", tag);
}

std::string dev_shm(const std::string& ch) {
  return "/dev/shm/" + camera_shm_name(ch);
}

std::vector<std::uint8_t> image(std::uint8_t v) {
  return std::vector<std::uint8_t>(static_cast<std::size_t>(kW) * kH, v);
}

// A second, writable view of the segment: what a garbling or hostile writer holds.
ipc::SharedMemory scribbler(const std::string& ch) {
  std::string err;
  auto m = ipc::SharedMemory::open(camera_shm_name(ch), ipc::ShmAccess::kReadWrite, err);
  EXPECT_TRUE(m.valid()) << err;
  return m;
}

CameraChannelHeader& header_of(const ipc::SharedMemory& m) {
  return *static_cast<CameraChannelHeader*>(m.data());
}

void put_layout(CameraChannelHeader& h, const ipc::CameraLayout& l) {
  h.width_px = l.width_px;
  h.height_px = l.height_px;
  h.slot_count = l.slot_count;
  h.header_bytes = l.header_bytes;
  h.slot_bytes = l.slot_bytes;
}

TEST(CameraChannelTrust, RefusesASegmentOtherUsersCanReach) {
  const std::string ch = channel("m");
  CameraWriter w(ch, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  struct stat st {};
  ASSERT_EQ(stat(dev_shm(ch).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600U) << "the writer creates its segment 0600";
  for (const mode_t mode : {0644, 0640, 0604, 0660, 0666, 0700, 0400}) {
    ASSERT_EQ(chmod(dev_shm(ch).c_str(), mode), 0);
    ShmStereoCamera cam(ch);
    EXPECT_FALSE(cam.valid()) << "mode " << std::oct << mode;
    EXPECT_NE(cam.error().find("mode is not 0600"), std::string::npos) << cam.error();
  }
  ASSERT_EQ(chmod(dev_shm(ch).c_str(), 0600), 0);
  ShmStereoCamera ok(ch);
  EXPECT_TRUE(ok.valid()) << ok.error();
}

TEST(CameraChannelTrust, RefusesASegmentOfAnotherUser) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to give the segment to another user";
  const std::string ch = channel("u");
  CameraWriter w(ch, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  ASSERT_EQ(chown(dev_shm(ch).c_str(), 65534, 65534), 0);  // nobody: a planted segment
  ShmStereoCamera cam(ch);
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("owned by another user"), std::string::npos) << cam.error();
}

// The writer's side of a planted name: a simulator that cannot remove another user's file
// under its channel's name says so and does not start (nor write into that file).
TEST(CameraChannelTrust, WriterRefusesANameHeldByAnotherUser) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to run the writer as another user";
  const std::string ch = channel("w");
  const int planted = open(dev_shm(ch).c_str(), O_CREAT | O_EXCL | O_WRONLY, 0666);
  ASSERT_GE(planted, 0) << "planting " << dev_shm(ch);
  close(planted);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (setuid(65534) != 0) _exit(2);  // the simulator, as another user than the file's
    CameraWriter w(ch, kW, kH);
    const bool refused = !w.valid() && w.error().find("another user") != std::string::npos;
    _exit(refused ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  struct stat st {};
  ASSERT_EQ(stat(dev_shm(ch).c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 0) << "nothing written into the planted file";
  unlink(dev_shm(ch).c_str());
}

TEST(CameraChannelTrust, RefusesASymlinkInPlaceOfTheSegment) {
  const std::string real = channel("s");
  const std::string link = channel("l");
  CameraWriter w(real, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  unlink(dev_shm(link).c_str());
  ASSERT_EQ(symlink(dev_shm(real).c_str(), dev_shm(link).c_str()), 0);
  ShmStereoCamera cam(link);
  EXPECT_FALSE(cam.valid());
  EXPECT_NE(cam.error().find("symbolic link"), std::string::npos) << cam.error();
  unlink(dev_shm(link).c_str());
}

// The permissions of every mapping of `path` in this process, as /proc/self/maps lists them.
std::vector<std::string> mapping_perms(const std::string& path) {
  std::vector<std::string> perms;
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    if (line.size() > path.size() &&
        line.compare(line.size() - path.size(), path.size(), path) == 0)
      perms.push_back(line.substr(line.find(' ') + 1, 4));
  }
  return perms;
}

TEST(CameraChannelTrust, TheReaderMapsTheSegmentReadOnly) {
  const std::string ch = channel("r");
  CameraWriter w(ch, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  EXPECT_EQ(mapping_perms(dev_shm(ch)), std::vector<std::string>{"rw-s"});  // the writer's
  {
    ShmStereoCamera cam(ch);
    ASSERT_TRUE(cam.valid()) << cam.error();
    auto perms = mapping_perms(dev_shm(ch));
    std::sort(perms.begin(), perms.end());
    EXPECT_EQ(perms, (std::vector<std::string>{"r--s", "rw-s"}));
    // ...and still waits on the futex word and captures through it.
    ASSERT_TRUE(w.publish(image(9), image(10), 7));
    hal::StereoFrameStorage<kW, kH> buf{};
    hal::StereoFrameInfo info;
    EXPECT_EQ(cam.wait_frame(0), hal::CameraStatus::kOk);
    ASSERT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
    EXPECT_EQ(buf.right[0], 10);
  }
}

struct Corruption {
  const char* what;
  std::function<void(CameraChannelHeader&)> apply;
};

TEST(CameraChannelTrust, RefusesAGeometryThatIsNotTheLayoutOrDoesNotFit) {
  const std::string ch = channel("g");
  CameraWriter w(ch, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  auto m = scribbler(ch);
  ASSERT_TRUE(m.valid());
  const ipc::CameraLayout good = ipc::layout_in_header(header_of(m));
  const std::int32_t good_pid = header_of(m).writer_pid;
  const std::vector<Corruption> cases = {
      {"width 0", [](CameraChannelHeader& h) { h.width_px = 0; }},
      {"height 0", [](CameraChannelHeader& h) { h.height_px = 0; }},
      {"slot count 0", [](CameraChannelHeader& h) { h.slot_count = 0; }},
      {"slot count 5", [](CameraChannelHeader& h) { h.slot_count = 5; }},
      {"header size 0", [](CameraChannelHeader& h) { h.header_bytes = 0; }},
      {"header size huge", [](CameraChannelHeader& h) { h.header_bytes = std::uint64_t{1} << 62; }},
      {"slot size short", [](CameraChannelHeader& h) { h.slot_bytes -= 64; }},
      {"slot size huge", [](CameraChannelHeader& h) { h.slot_bytes = std::uint64_t{1} << 40; }},
      {"larger images, consistent sizes",
       [](CameraChannelHeader& h) {
         h.width_px = 640;
         h.height_px = 480;
         h.slot_bytes = ipc::camera_slot_bytes(640, 480);
       }},
      {"no writer pid", [](CameraChannelHeader& h) { h.writer_pid = 0; }},
      {"writer pid -1", [](CameraChannelHeader& h) { h.writer_pid = -1; }},
  };
  for (const Corruption& c : cases) {
    CameraChannelHeader& h = header_of(m);
    c.apply(h);
    ShmStereoCamera cam(ch);
    EXPECT_FALSE(cam.valid()) << c.what;
    EXPECT_NE(cam.error().find("refused"), std::string::npos) << c.what << ": " << cam.error();
    put_layout(h, good);
    h.writer_pid = good_pid;
  }
  ShmStereoCamera cam(ch);
  ASSERT_TRUE(cam.valid()) << cam.error();
  EXPECT_EQ(cam.layout(), ipc::camera_layout(kW, kH));
  // A smaller geometry that a writer could make and that fits is a channel like any other.
  header_of(m).width_px = 16;
  header_of(m).slot_bytes = ipc::camera_slot_bytes(16, kH);
  ShmStereoCamera smaller(ch);
  EXPECT_TRUE(smaller.valid()) << smaller.error();
  EXPECT_LE(smaller.layout().end_bytes(), smaller.mapping_bytes());
}

// A live channel: a writer, a reader that has taken its first frame (left 1, right 2), and a
// second, writable view of the segment for the garbage.
class CameraChannelUnderGarbage : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(w.valid()) << w.error();
    ASSERT_TRUE(cam.valid()) << cam.error();
    ASSERT_TRUE(m.valid());
    ASSERT_TRUE(w.publish(image(1), image(2), 10));
    ASSERT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  }
  const std::string ch = channel("h");
  CameraWriter w{ch, kW, kH};
  ShmStereoCamera cam{ch};
  ipc::SharedMemory m = scribbler(ch);
  hal::StereoFrameStorage<kW, kH> buf{};
  hal::StereoFrameInfo info;
};

TEST_F(CameraChannelUnderGarbage, GarbageInALiveHeaderMovesNeitherSidesCopies) {
  CameraChannelHeader& h = header_of(m);
  const ipc::CameraLayout good = ipc::layout_in_header(h);
  h.slot_count = 0;                         // was: a division by zero on both sides
  h.header_bytes = std::uint64_t{1} << 62;  // was: a copy far outside the mapping
  h.slot_bytes = std::uint64_t{1} << 40;
  h.width_px = 65535;
  h.height_px = 65535;
  ASSERT_TRUE(w.publish(image(3), image(4), 20));  // the writer uses its own geometry
  EXPECT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kDisconnected);
  EXPECT_EQ(cam.wait_frame(0), hal::CameraStatus::kDisconnected);
  EXPECT_GE(cam.counters().corrupt_header, 2U);
  EXPECT_EQ(cam.geometry().width_px, kW);  // the geometry validated at open

  put_layout(h, good);
  ASSERT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  EXPECT_EQ(info.frame_counter, 2U);  // written to the right slot while the header lied
  EXPECT_EQ(buf.left[kW * kH - 1], 3);
  EXPECT_EQ(buf.right[0], 4);
}

// A garbage frame number that the reader refuses (its slot looks half-written, or its check
// fails) must not become the reader's "newest frame": it would make every real frame after it
// look old, and the camera would stay dark after the garbage is gone (seen once in CI: 0 of
// 78 387 captures accepted under the scribbler below).
TEST_F(CameraChannelUnderGarbage, ARefusedGarbageFrameNumberDoesNotStallTheReader) {
  CameraChannelHeader& h = header_of(m);
  const ipc::CameraLayout layout = ipc::layout_in_header(h);
  auto* base = static_cast<std::uint8_t*>(m.data());
  constexpr std::uint64_t kGarbage = std::uint64_t{1} << 40;
  auto& slot = *reinterpret_cast<ipc::CameraSlotHeader*>(base + layout.slot_offset(kGarbage));

  // 1. Torn: the garbage frame's slot stays odd (being written) through every pass.
  h.latest_frame.store(kGarbage);
  slot.seq.store(slot.seq.load() | 1U);
  EXPECT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kCorrupt);
  EXPECT_EQ(cam.integrity().torn_frames, 1U);
  ASSERT_TRUE(w.publish(image(2), image(2), 20));  // the writer puts latest_frame back
  ASSERT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  EXPECT_EQ(info.frame_counter, 2U);

  // 2. Corrupt: the slot claims another garbage number and is complete; its check fails.
  ASSERT_TRUE(w.publish(image(3), image(3), 30));
  constexpr std::uint64_t kOtherGarbage = kGarbage + 4;  // the same slot
  h.latest_frame.store(kOtherGarbage);
  slot.seq.store(slot.seq.load() + 1U);  // even: complete
  slot.frame_counter = kOtherGarbage;
  EXPECT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kCorrupt);
  EXPECT_EQ(cam.integrity().corrupt_frames, 1U);
  ASSERT_TRUE(w.publish(image(4), image(4), 40));
  EXPECT_EQ(cam.wait_frame(0), hal::CameraStatus::kOk);
  ASSERT_EQ(cam.capture(buf.buffers(), info, 0), hal::CameraStatus::kOk);
  EXPECT_EQ(info.frame_counter, 4U);
  EXPECT_EQ(buf.left[0], 4);
}

TEST(CameraChannelTrust, GarbageFromAnotherProcessWhileTheReaderCaptures) {
  const std::string ch = channel("c");
  CameraWriter w(ch, kW, kH);
  ASSERT_TRUE(w.valid()) << w.error();
  ShmStereoCamera cam(ch);
  ASSERT_TRUE(cam.valid()) << cam.error();
  const auto run_for = std::chrono::milliseconds(300);
  const pid_t child = fork();
  if (child == 0) {  // the hostile writer: random bytes at random offsets, header included
    auto m = scribbler(ch);
    if (!m.valid()) _exit(2);
    auto* p = static_cast<std::uint8_t*>(m.data());
    // In every other run of 256 writes the geometry is put back after each write, so that
    // frames keep being copied under garbage in the slots, the frame counters and the futex
    // word, not only refused; in between it stays garbled.
    constexpr std::size_t kGeometryAt = offsetof(CameraChannelHeader, slot_count);
    constexpr std::size_t kGeometryEnd = offsetof(CameraChannelHeader, writer_pid);
    std::uint8_t geometry[kGeometryEnd - kGeometryAt];
    std::memcpy(geometry, p + kGeometryAt, sizeof(geometry));
    std::mt19937_64 rng(42);
    const auto end = std::chrono::steady_clock::now() + run_for;
    for (std::uint64_t i = 0; std::chrono::steady_clock::now() < end; ++i) {
      const std::size_t at = rng() % (rng() % 4 == 0 ? sizeof(CameraChannelHeader) : m.size());
      const std::size_t n = std::min<std::size_t>(1 + rng() % 16, m.size() - at);
      for (std::size_t k = 0; k < n; ++k)
        p[at + k] = static_cast<std::uint8_t>(rng());
      if ((i / 256) % 2 == 0) std::memcpy(p + kGeometryAt, geometry, sizeof(geometry));
    }
    _exit(0);
  }
  ASSERT_GT(child, 0);
  hal::StereoFrameStorage<kW, kH> buf{};
  hal::StereoFrameInfo info;
  int captures = 0;
  int ok = 0;
  const auto end = std::chrono::steady_clock::now() + run_for;
  for (std::uint8_t v = 0; std::chrono::steady_clock::now() < end; ++v) {
    w.publish(image(v), image(v), v);
    const auto st = cam.capture(buf.buffers(), info, 0);
    ++captures;
    // kCorrupt: a slot the scribbler hit failed its check (camera_channel.hpp, Integrity).
    ASSERT_TRUE(st == hal::CameraStatus::kOk || st == hal::CameraStatus::kNoFrame ||
                st == hal::CameraStatus::kDisconnected || st == hal::CameraStatus::kCorrupt)
        << hal::to_string(st);
    if (st == hal::CameraStatus::kOk) {
      ++ok;
      EXPECT_EQ(info.geometry.width_px, kW);
      EXPECT_EQ(info.geometry.height_px, kH);
    }
    (void)cam.wait_frame(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "scribbler status " << status;
  EXPECT_GT(captures, 100);
  EXPECT_GT(ok, 0);  // frames still arrive while only the slots and counters are garbled
  std::printf("%d captures under garbage, %d frames accepted, %llu refused (corrupt header)\n",
              captures, ok, static_cast<unsigned long long>(cam.counters().corrupt_header));
}

}  // namespace
}  // namespace parallax::sim
