#include "hal/sim/lockstep_client.hpp"

#include <signal.h>

#include <cerrno>
#include <ctime>

#include "hal/linux/deadline.hpp"
#include "hal/sim/futex.hpp"

namespace hal::sim_backend {

namespace {
TimeNs mono_ns() {
  return linux_backend::Deadline::mono_ns();
}
}  // namespace

LockstepClient::LockstepClient(const std::string& name, LockstepClientOptions options)
    : options_(options) {
  shm_ = SharedMemory::open(lockstep_shm_name(name), error_);
  if (!shm_.valid()) return;
  auto* b = static_cast<LockstepBlock*>(shm_.data());
  if (shm_.size() < sizeof(LockstepBlock) || b->magic != kLockstepMagic ||
      b->version != kLockstepVersion) {
    error_ = "lockstep channel '" + name + "' has the wrong magic or version";
    return;
  }
  block_ = b;
  // Due at once: the simulator waits for our initialisation before advancing time.
  block_->fw_wake_ns.store(block_->sim_time_ns.load());
  block_->fw_attached.store(1, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  futex_wake_all(block_->fw_seq);
}

LockstepClient::~LockstepClient() {
  if (block_ == nullptr) return;
  block_->fw_attached.store(0, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  futex_wake_all(block_->fw_seq);
}

TimeNs LockstepClient::now_ns() const {
  return block_ == nullptr ? 0 : block_->sim_time_ns.load(std::memory_order_acquire);
}

bool LockstepClient::simulator_gone() const {
  return block_->sim_pid > 0 && kill(block_->sim_pid, 0) != 0 && errno == ESRCH;
}

bool LockstepClient::sleep_until_ns(TimeNs deadline_ns) {
  if (block_ == nullptr) {
    loss_ = ClockLoss::kSourceGone;
    return false;
  }
  if (loss_ != ClockLoss::kNone) return false;
  block_->fw_wake_ns.store(deadline_ns, std::memory_order_release);
  block_->fw_steps.fetch_add(1, std::memory_order_relaxed);
  block_->fw_seq.fetch_add(1, std::memory_order_acq_rel);
  futex_wake_all(block_->fw_seq);
  TimeNs last_progress_ns = mono_ns();
  TimeNs last_sim_ns = block_->sim_time_ns.load(std::memory_order_acquire);
  // Bounded in real time: every pass either returns or waits at most one poll slice, and
  // the stall timeout ends the loop unless simulated time keeps advancing.
  for (;;) {
    const std::uint32_t seen = block_->time_seq.load(std::memory_order_acquire);
    if (block_->shutdown.load(std::memory_order_acquire) != 0) {
      loss_ = ClockLoss::kShutdown;
      return false;
    }
    const TimeNs sim_ns = block_->sim_time_ns.load(std::memory_order_acquire);
    if (sim_ns >= deadline_ns) return true;
    const TimeNs now = mono_ns();
    if (sim_ns != last_sim_ns) {
      last_sim_ns = sim_ns;
      last_progress_ns = now;
    }
    if (simulator_gone()) {
      loss_ = ClockLoss::kSourceGone;
      return false;
    }
    if (now - last_progress_ns >= options_.stall_timeout_ns) {
      loss_ = ClockLoss::kStalled;
      return false;
    }
    futex_wait(block_->time_seq, seen, options_.poll_slice_ns);
  }
}

}  // namespace hal::sim_backend
