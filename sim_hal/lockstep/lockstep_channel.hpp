// Cross-process lockstep time, as PX4's lockstep SITL: the simulator owns time and never
// runs ahead of a firmware that is due to run.
//
// Shared block /dev/shm/parallax-lockstep-<NAME> (LockstepBlock, version 1).
// Handshake, per simulator tick t (1 ms):
//   1. sim:  publish_time(t): sim_time_ns = t, time_seq += 1, wake the firmware.
//   2. sim:  if the firmware is attached and fw_wake_ns <= t (it is due), wait until it
//            sleeps again with fw_wake_ns > t (it bumps fw_seq each time it goes to sleep).
//   3. fw:   wakes when sim_time_ns >= its deadline, runs its tasks — reading CAN frames and
//            camera frames the simulator produced up to t, sending its own — then calls
//            sleep_until_ns(next deadline): fw_wake_ns = deadline, fw_seq += 1, wake the sim.
//   4. sim:  only then computes tick t: reads the firmware's frames, steps the motor
//            controllers and the plant, renders. The two sides never run at the same time.
// Frames sent on the loopback CAN bus are in the receiver's socket queue when send
// returns, so when the simulator sees the firmware asleep it has all of its frames: the run
// is deterministic. On attach the firmware sets fw_wake_ns = sim_time (due at once), so the
// simulator waits for its initialisation; on exit it detaches. A firmware that does not go
// back to sleep within the simulator's timeout is reported (hung or crashed), not waited
// for forever.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "hal/clock.hpp"
#include "sim_hal/ipc/shared_memory.hpp"

namespace parallax::sim {

inline constexpr std::uint32_t kLockstepMagic = 0x4B54534C;  // "LSTK"
inline constexpr std::uint32_t kLockstepVersion = 1;

struct alignas(64) LockstepBlock {
  std::uint32_t magic;
  std::uint32_t version;
  std::atomic<std::int64_t> sim_time_ns;
  std::atomic<std::uint32_t> time_seq;  // futex word the firmware sleeps on
  std::atomic<std::uint32_t> fw_seq;    // futex word the simulator waits on
  std::atomic<std::int64_t> fw_wake_ns;
  std::atomic<std::uint32_t> fw_attached;
  std::atomic<std::uint32_t> shutdown;  // set by the simulator at the end of the run
  std::atomic<std::uint64_t> fw_steps;  // how often the firmware went to sleep
};

inline std::string lockstep_shm_name(const std::string& n) {
  return "parallax-lockstep-" + n;
}

// The simulator's side.
class LockstepServer {
 public:
  explicit LockstepServer(const std::string& name);
  ~LockstepServer();
  LockstepServer(const LockstepServer&) = delete;
  LockstepServer& operator=(const LockstepServer&) = delete;

  [[nodiscard]] bool valid() const { return block_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }

  void publish_time(hal::TimeNs t_ns);
  [[nodiscard]] bool firmware_attached() const;
  // Waits (in real time, at most timeout_ns) for a firmware to attach.
  bool wait_for_attach(hal::TimeNs timeout_ns);
  // Step 2 above. False when the firmware stayed busy past timeout_ns of real time.
  bool wait_for_firmware(hal::TimeNs t_ns, hal::TimeNs timeout_ns);
  void shutdown();
  [[nodiscard]] std::uint64_t firmware_steps() const;

 private:
  ipc::SharedMemory shm_;
  LockstepBlock* block_ = nullptr;
  std::string error_;
};

// The firmware's side: a hal::Clock whose time is the simulator's.
class LockstepClient final : public hal::Clock {
 public:
  explicit LockstepClient(const std::string& name);
  ~LockstepClient() override;
  LockstepClient(const LockstepClient&) = delete;
  LockstepClient& operator=(const LockstepClient&) = delete;

  [[nodiscard]] bool valid() const { return block_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }

  [[nodiscard]] hal::TimeNs now_ns() const override;
  // Returns false once the simulator has shut the run down.
  bool sleep_until_ns(hal::TimeNs deadline_ns) override;

 private:
  ipc::SharedMemory shm_;
  LockstepBlock* block_ = nullptr;
  std::string error_;
};

}  // namespace parallax::sim
