#include "sim_hal/lockstep/lockstep_channel.hpp"

#include <ctime>

#include "sim_hal/ipc/futex.hpp"

namespace parallax::sim {

namespace {
hal::TimeNs mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}
constexpr hal::TimeNs kPollSliceNs = 20 * hal::kNsPerMs;  // re-check period while waiting
}  // namespace

LockstepServer::LockstepServer(const std::string& name) {
  shm_ = ipc::SharedMemory::create(lockstep_shm_name(name), sizeof(LockstepBlock), error_);
  if (!shm_.valid()) return;
  block_ = new (shm_.data()) LockstepBlock{};
  block_->version = kLockstepVersion;
  block_->fw_wake_ns.store(-1);
  std::atomic_thread_fence(std::memory_order_release);
  block_->magic = kLockstepMagic;
}

LockstepServer::~LockstepServer() {
  shutdown();
}

void LockstepServer::publish_time(hal::TimeNs t_ns) {
  if (block_ == nullptr) return;
  block_->sim_time_ns.store(t_ns, std::memory_order_release);
  block_->time_seq.fetch_add(1, std::memory_order_acq_rel);
  ipc::futex_wake_all(block_->time_seq);
}

bool LockstepServer::firmware_attached() const {
  return block_ != nullptr && block_->fw_attached.load(std::memory_order_acquire) != 0;
}

bool LockstepServer::wait_for_attach(hal::TimeNs timeout_ns) {
  const hal::TimeNs end = mono_ns() + timeout_ns;
  while (!firmware_attached()) {
    const std::uint32_t seen = block_->fw_seq.load(std::memory_order_acquire);
    if (mono_ns() >= end) return false;
    ipc::futex_wait(block_->fw_seq, seen, kPollSliceNs);
  }
  return true;
}

bool LockstepServer::wait_for_firmware(hal::TimeNs t_ns, hal::TimeNs timeout_ns) {
  if (block_ == nullptr) return true;
  const hal::TimeNs end = mono_ns() + timeout_ns;
  for (;;) {
    const std::uint32_t seen = block_->fw_seq.load(std::memory_order_acquire);
    if (block_->fw_attached.load(std::memory_order_acquire) == 0) return true;
    if (block_->fw_wake_ns.load(std::memory_order_acquire) > t_ns) return true;
    if (mono_ns() >= end) return false;
    ipc::futex_wait(block_->fw_seq, seen, kPollSliceNs);
  }
}

void LockstepServer::shutdown() {
  if (block_ == nullptr) return;
  block_->shutdown.store(1, std::memory_order_release);
  block_->time_seq.fetch_add(1);
  ipc::futex_wake_all(block_->time_seq);
}

std::uint64_t LockstepServer::firmware_steps() const {
  return block_ == nullptr ? 0 : block_->fw_steps.load();
}

LockstepClient::LockstepClient(const std::string& name) {
  shm_ = ipc::SharedMemory::open(lockstep_shm_name(name), error_);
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
  ipc::futex_wake_all(block_->fw_seq);
}

LockstepClient::~LockstepClient() {
  if (block_ == nullptr) return;
  block_->fw_attached.store(0, std::memory_order_release);
  block_->fw_seq.fetch_add(1);
  ipc::futex_wake_all(block_->fw_seq);
}

hal::TimeNs LockstepClient::now_ns() const {
  return block_ == nullptr ? 0 : block_->sim_time_ns.load(std::memory_order_acquire);
}

bool LockstepClient::sleep_until_ns(hal::TimeNs deadline_ns) {
  if (block_ == nullptr) return false;
  block_->fw_wake_ns.store(deadline_ns, std::memory_order_release);
  block_->fw_steps.fetch_add(1, std::memory_order_relaxed);
  block_->fw_seq.fetch_add(1, std::memory_order_acq_rel);
  ipc::futex_wake_all(block_->fw_seq);
  for (;;) {
    const std::uint32_t seen = block_->time_seq.load(std::memory_order_acquire);
    if (block_->shutdown.load(std::memory_order_acquire) != 0) return false;
    if (block_->sim_time_ns.load(std::memory_order_acquire) >= deadline_ns) return true;
    ipc::futex_wait(block_->time_seq, seen, kPollSliceNs);
  }
}

}  // namespace parallax::sim
