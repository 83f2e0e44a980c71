// The allocation counter must see every kind of heap allocation, and see none where there
// is none: the firmware's no-allocation-after-init guarantee rests on it.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "firmware/core/heap_monitor.hpp"

namespace parallax::core {
namespace {

// Keeps the optimiser from eliding new/delete pairs (allowed since C++14).
template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

// heap_monitor_active() is true whenever the monitor is linked; what the name promises is
// that the interposition counts, so an allocation must move both counters.
TEST(HeapMonitor, IsActive) {
  ASSERT_TRUE(heap_monitor_active());
  const std::uint64_t allocations_before = heap_allocations();
  const std::uint64_t bytes_before = heap_bytes_allocated();
  auto p = std::make_unique<std::array<char, 4096>>();
  escape(p.get());
  EXPECT_GE(heap_allocations(), allocations_before + 1U);
  EXPECT_GE(heap_bytes_allocated(), bytes_before + 4096U);
}

TEST(HeapMonitor, CatchesOperatorNew) {
  HeapRegion region;
  auto p = std::make_unique<int>(42);
  escape(p.get());
  EXPECT_GE(region.allocations(), 1U);
}

TEST(HeapMonitor, CatchesArrayNewAndContainers) {
  HeapRegion region;
  std::vector<double> v(1000, 1.0);
  escape(v.data());
  std::string s(200, 'x');  // longer than the small-string buffer
  escape(s.data());
  EXPECT_GE(region.allocations(), 2U);
}

TEST(HeapMonitor, CatchesMallocFamily) {
  HeapRegion region;
  void* a = std::malloc(64);
  escape(a);
  void* b = std::calloc(4, 16);
  escape(b);
  a = std::realloc(a, 4096);
  escape(a);
  std::free(a);
  std::free(b);
  EXPECT_GE(region.allocations(), 3U);
}

TEST(HeapMonitor, CountsNothingInAFixedAllocationRegion) {
  std::array<int, 256> buf{};
  HeapRegion region;
  int sum = 0;
  for (int i = 0; i < 256; ++i) {
    buf[static_cast<std::size_t>(i)] = i * i;
    sum += buf[static_cast<std::size_t>(i)];
  }
  escape(&sum);
  EXPECT_EQ(region.allocations(), 0U);
}

// The hot-thread count sees a marked thread's allocations and none of an unmarked
// thread's, so a program with third-party threads can still prove its loop allocates nothing.
TEST(HeapMonitor, HotThreadCountSeesOnlyMarkedThreads) {
  const std::uint64_t before = hot_thread_heap_allocations();
  std::thread cold([] {
    EXPECT_FALSE(this_thread_is_hot());
    auto p = std::make_unique<int>(1);
    escape(p.get());
  });
  cold.join();
  EXPECT_EQ(hot_thread_heap_allocations(), before);

  std::thread hot([] {
    mark_this_thread_hot();
    EXPECT_TRUE(this_thread_is_hot());
    auto p = std::make_unique<int>(2);
    escape(p.get());
  });
  hot.join();
  EXPECT_GE(hot_thread_heap_allocations(), before + 1U);
}

}  // namespace
}  // namespace parallax::core
