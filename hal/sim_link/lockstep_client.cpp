#include "hal/sim_link/lockstep_client.hpp"

#include <signal.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <ctime>

#include "hal/linux/deadline.hpp"
#include "hal/sim_link/futex.hpp"

namespace hal::sim_link {

namespace {
TimeNs mono_ns() {
  return linux_backend::Deadline::mono_ns();
}

// The simulator stores the magic last, with release (LockstepServer): an acquire load that
// sees it sees version and sim_pid too.
bool block_complete(const LockstepBlock& b) {
  const std::uint32_t magic = std::atomic_ref<std::uint32_t>(const_cast<std::uint32_t&>(b.magic))
                                  .load(std::memory_order_acquire);
  return magic == kLockstepMagic && b.version == kLockstepVersion;
}
}  // namespace

LockstepClient::LockstepClient(const std::string& name, LockstepClientOptions options)
    : options_(options) {
  const std::string shm_name = lockstep_shm_name(name);
  if (shm_name.size() + 2 > shm_path_.size()) {
    error_ = "lockstep channel name '" + name + "' is too long";
    return;
  }
  std::snprintf(shm_path_.data(), shm_path_.size(), "/%s", shm_name.c_str());
  // Read-write: the firmware's half of the handshake (fw_*) lives in the block.
  shm_ = SharedMemory::open(shm_name, ShmAccess::kReadWrite, error_);
  if (!shm_.valid()) return;
  auto* b = static_cast<LockstepBlock*>(shm_.data());
  if (shm_.size() < sizeof(LockstepBlock) || !block_complete(*b)) {
    error_ = "lockstep channel '" + name + "' has the wrong magic or version";
    return;
  }
  // Kept privately: a later write to the block cannot make the client signal-check another
  // process (kill(0 or -1, 0) would ask about a whole group).
  const std::int32_t pid = b->sim_pid;
  if (pid <= 0) {
    error_ = "lockstep channel '" + name + "': simulator pid " + std::to_string(pid) +
             " is not a process";
    return;
  }
  sim_pid_ = pid;
  block_ = b;
  attach();
}

void LockstepClient::attach() {
  // Due at once: the simulator waits for our initialisation before advancing time.
  block_->fw_wake_ns.store(block_->sim_time_ns.load());
  block_->fw_attached.store(1, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  futex_wake_all(block_->fw_seq);
}

bool LockstepClient::reattach(TimeNs timeout_ns) {
  if (block_ == nullptr || loss_ == ClockLoss::kNone || loss_ == ClockLoss::kShutdown) return false;
  const std::int32_t lost_pid = sim_pid_;
  const TimeNs resume_ns = now_ns();
  // Let a hung (not dead) simulator know we left, so it does not wait for us.
  block_->fw_attached.store(0, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  futex_wake_all(block_->fw_seq);
  const TimeNs end_ns = mono_ns() + timeout_ns;
  // Bounded: one pass per poll slice until end_ns.
  while (mono_ns() < end_ns) {
    SharedMemory m = SharedMemory::open_existing(shm_path_.data(), ShmAccess::kReadWrite);
    if (m.valid() && m.size() >= sizeof(LockstepBlock)) {
      auto* b = static_cast<LockstepBlock*>(m.data());
      // magic is written last by the simulator: a block with it is complete.
      const std::int32_t pid = block_complete(*b) ? b->sim_pid : 0;
      if (pid > 0 && pid != lost_pid && b->shutdown.load(std::memory_order_acquire) == 0 &&
          !(kill(pid, 0) != 0 && errno == ESRCH)) {
        shm_ = std::move(m);
        block_ = b;
        sim_pid_ = pid;
        offset_ns_ = resume_ns - block_->sim_time_ns.load(std::memory_order_acquire);
        loss_ = ClockLoss::kNone;
        ++reattachments_;
        attach();
        return true;
      }
    }
    const TimeNs slice = options_.poll_slice_ns;
    timespec ts{static_cast<time_t>(slice / kNsPerS), static_cast<long>(slice % kNsPerS)};
    nanosleep(&ts, nullptr);
  }
  return false;
}

LockstepClient::~LockstepClient() {
  if (block_ == nullptr) return;
  block_->fw_attached.store(0, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  futex_wake_all(block_->fw_seq);
}

TimeNs LockstepClient::now_ns() const {
  return block_ == nullptr ? 0 : block_->sim_time_ns.load(std::memory_order_acquire) + offset_ns_;
}

bool LockstepClient::simulator_gone() const {
  return kill(sim_pid_, 0) != 0 && errno == ESRCH;
}

bool LockstepClient::sleep_until_ns(TimeNs deadline_ns) {
  if (block_ == nullptr) {
    loss_ = ClockLoss::kSourceGone;
    return false;
  }
  if (loss_ != ClockLoss::kNone) return false;
  // The block holds simulated time; the firmware's time is offset from it (reattach()).
  const TimeNs sim_deadline_ns = deadline_ns - offset_ns_;
  block_->fw_wake_ns.store(sim_deadline_ns, std::memory_order_release);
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
    if (sim_ns >= sim_deadline_ns) return true;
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

}  // namespace hal::sim_link
