// Cross-process wait/wake on a 32-bit word in shared memory (Linux futex, shared — not
// FUTEX_PRIVATE, which C++20's std::atomic::wait may use and which does not work across
// processes).
#pragma once

#include <atomic>
#include <cstdint>

#include "hal/clock.hpp"

namespace hal::sim_link {

// Sleeps while *word == expected, at most timeout_ns (<0: no limit). Returns on a wake,
// a value change, the timeout or a signal; the caller re-checks its condition. The word
// may lie in a read-only mapping (FUTEX_WAIT only reads it).
void futex_wait(const std::atomic<std::uint32_t>& word, std::uint32_t expected, TimeNs timeout_ns);
// Wakes every waiter on the word.
void futex_wake_all(std::atomic<std::uint32_t>& word);

static_assert(sizeof(std::atomic<std::uint32_t>) == 4 &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "futex words must be plain lock-free 32-bit atomics");
static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "shared-memory counters must be lock-free");

}  // namespace hal::sim_link
