// Counts heap allocations (operator new, malloc and friends) process-wide, so a test or
// the firmware itself can prove that a code region does not allocate.
//
// How: in a normal build this file's .cpp replaces the global operator new/delete and
// interposes malloc/calloc/realloc/aligned allocation, forwarding to glibc's __libc_*
// entry points; under AddressSanitizer it installs ASan's malloc/free hooks instead (ASan
// owns malloc there). Linking parallax_heap_monitor into a program is what enables it; a
// program that does not link it pays nothing.
#pragma once

#include <cstdint>

namespace parallax::core {

// Allocations (not bytes) since program start, all threads.
std::uint64_t heap_allocations();
// Allocations made by threads that called mark_this_thread_hot(), since program start.
// Why a second count: a program that also runs third-party threads (Cyclone DDS's
// receive threads, the telemetry drain that calls dds_write) allocates process-wide by
// design; the firmware's guarantee is about its control and perception threads only.
std::uint64_t hot_thread_heap_allocations();
// Marks the calling thread as a hot-path thread (idempotent; there is no unmarking: a
// hot thread stays one until it exits).
void mark_this_thread_hot();
[[nodiscard]] bool this_thread_is_hot();
// Bytes requested by those allocations.
std::uint64_t heap_bytes_allocated();
// True when the interposition is active in this program (it always is when linked).
bool heap_monitor_active();

// Counts allocations made between construction and allocations().
class HeapRegion {
 public:
  HeapRegion() : start_(heap_allocations()) {}
  [[nodiscard]] std::uint64_t allocations() const { return heap_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace parallax::core
