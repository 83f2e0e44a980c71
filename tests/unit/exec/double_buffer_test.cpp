// DoubleBuffer: newest-value semantics on one thread, and no torn value when a writer and
// a reader hammer it from two threads (every field of the struct carries the same
// sequence number, so a mix of two writes is visible).
#include "firmware/exec/double_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace parallax::exec {
namespace {

struct Decision {
  double v_m_s;
  double omega_rad_s;
  std::int64_t stamp_ns;
};

TEST(DoubleBuffer, ReadFailsBeforeFirstWrite) {
  const DoubleBuffer<Decision> buf;
  Decision d{1.0, 2.0, 3};
  EXPECT_FALSE(buf.read(d));
  EXPECT_FALSE(buf.read_if_new(d));
  EXPECT_EQ(d.stamp_ns, 3);  // untouched
  EXPECT_EQ(buf.writes(), 0U);
}

TEST(DoubleBuffer, ReadReturnsTheNewestValueAndKeepsIt) {
  DoubleBuffer<Decision> buf;
  buf.write({0.1, 0.0, 1});
  Decision d{};
  ASSERT_TRUE(buf.read(d));
  EXPECT_EQ(d.stamp_ns, 1);
  buf.write({0.2, 0.5, 2});
  buf.write({0.3, -0.5, 3});  // overwrites the unread 2: newest wins, nothing queues
  ASSERT_TRUE(buf.read(d));
  EXPECT_EQ(d.stamp_ns, 3);
  EXPECT_DOUBLE_EQ(d.omega_rad_s, -0.5);
  d = {};
  ASSERT_TRUE(buf.read(d));  // no new write: the same value again
  EXPECT_EQ(d.stamp_ns, 3);
  EXPECT_EQ(buf.writes(), 3U);
}

TEST(DoubleBuffer, ReadIfNewReportsOnlyFreshValues) {
  DoubleBuffer<int> buf;
  int v = 0;
  buf.write(7);
  EXPECT_TRUE(buf.read_if_new(v));
  EXPECT_EQ(v, 7);
  EXPECT_FALSE(buf.read_if_new(v));
  buf.write(8);
  EXPECT_TRUE(buf.read(v));  // read() also consumes freshness
  EXPECT_EQ(v, 8);
  EXPECT_FALSE(buf.read_if_new(v));
  buf.write(9);
  EXPECT_TRUE(buf.read_if_new(v));
  EXPECT_EQ(v, 9);
}

// Large enough that a copy is many instructions, so a race would tear it.
struct Stamped {
  std::array<std::uint64_t, 16> field;
};

TEST(DoubleBuffer, TwoThreadStressNeverTearsAndNeverGoesBack) {
  constexpr std::uint64_t kWrites = 200'000;
  DoubleBuffer<Stamped> buf;
  std::atomic<bool> writer_done{false};
  std::thread writer([&] {
    Stamped s{};
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      s.field.fill(i);
      buf.write(s);
    }
    writer_done.store(true, std::memory_order_release);
  });

  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  std::uint64_t reads = 0;
  std::uint64_t last = 0;
  Stamped s{};
  // Bounded: the writer finishes after kWrites; one more read after that sees the last one.
  for (bool done = false; !done;) {
    done = writer_done.load(std::memory_order_acquire);
    if (!buf.read(s)) continue;
    ++reads;
    for (const std::uint64_t f : s.field) {
      if (f != s.field[0]) {
        ++torn;
        break;
      }
    }
    if (s.field[0] < last) ++backwards;
    last = s.field[0];
  }
  writer.join();

  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_EQ(last, kWrites);  // the final value always arrives
  EXPECT_GT(reads, 0U);
  EXPECT_EQ(buf.writes(), kWrites);
}

}  // namespace
}  // namespace parallax::exec
