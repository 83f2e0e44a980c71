// Cross-process lockstep time, as PX4's lockstep SITL: the simulator owns time and never
// runs ahead of a firmware that is due to run. This file is the shared layout; the
// simulator's side is sim_hal/lockstep/lockstep_channel.hpp (LockstepServer), the
// firmware's side the HAL clock backend lockstep_client.hpp next to this file.
//
// Shared block /dev/shm/parallax-lockstep-<NAME> (LockstepBlock, version 2).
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
// for forever; a simulator that stops advancing time (or whose process, sim_pid, is gone)
// is reported to the firmware as a lost clock, not waited for forever either. A firmware
// may then re-attach to a restarted simulator's new block (LockstepClient::reattach): the
// simulator always creates a new file (SharedMemory::create unlinks a leftover), so the
// dead one's block, still mapped by the firmware, is never truncated under it.
//
// Version 2 added sim_pid.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace hal::sim_link {

inline constexpr std::uint32_t kLockstepMagic = 0x4B54534C;  // "LSTK"
inline constexpr std::uint32_t kLockstepVersion = 2;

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
  std::int32_t sim_pid;                 // the simulator's process (written before magic)
};

inline std::string lockstep_shm_name(const std::string& n) {
  return "parallax-lockstep-" + n;
}

}  // namespace hal::sim_link
