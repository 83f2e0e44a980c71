#include "hal/event.hpp"

#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#endif

namespace hal {

void Event::signal() {
  seq_.fetch_add(1, std::memory_order_acq_rel);
#if defined(__linux__)
  // Private: both threads are in this process.
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&seq_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr,
          nullptr, 0);
#endif
}

}  // namespace hal
