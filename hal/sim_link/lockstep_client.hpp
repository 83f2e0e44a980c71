// The firmware's side of the lockstep channel (lockstep_block.hpp): a hal::Clock whose time
// is the simulator's. The block is opened only when it is this user's segment with mode
// 0600 (SharedMemory::open), and the simulator's pid is read once when attaching.
//
// sleep_until_ns() never blocks forever. It returns false, with loss() saying why, when
//   - the simulator shut the run down (kShutdown: an orderly end),
//   - the simulator's process is gone (kSourceGone: checked every poll slice), or
//   - simulated time did not advance for stall_timeout_ns of real time (kStalled: a hung
//     or stopped simulator).
// Once lost, the clock stays lost: every later sleep returns false at once, and now_ns()
// keeps the last simulated time, until reattach() finds a new simulator on the same channel
// (a restarted parallax-sim). Its time starts again from zero, so the client keeps the
// firmware's time monotonic with an offset: now_ns() = simulated time + offset, and the
// offset is chosen at re-attach so that the firmware's time goes on from where it stopped.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hal/board.hpp"
#include "hal/clock.hpp"
#include "hal/sim_link/lockstep_block.hpp"
#include "hal/sim_link/shared_memory.hpp"

namespace hal::sim_link {

struct LockstepClientOptions {
  TimeNs stall_timeout_ns = 2000 * kNsPerMs;  // real time without progress → kStalled
  TimeNs poll_slice_ns = 10 * kNsPerMs;       // how often the simulator's pid is checked
};

class LockstepClient final : public Clock {
 public:
  explicit LockstepClient(const std::string& name, LockstepClientOptions options = {});
  ~LockstepClient() override;
  LockstepClient(const LockstepClient&) = delete;
  LockstepClient& operator=(const LockstepClient&) = delete;

  [[nodiscard]] bool valid() const { return block_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }

  [[nodiscard]] TimeNs now_ns() const override;
  bool sleep_until_ns(TimeNs deadline_ns) override;

  [[nodiscard]] ClockLoss loss() const { return loss_; }

  // After a loss other than kShutdown: waits up to timeout_ns of real time for a simulator
  // other than the lost one (another pid) to publish a valid block on the channel, attaches
  // to it and returns true; loss() is kNone again. False when none came (or the loss was an
  // orderly shutdown). Bounded (polls every poll slice) and allocation-free, so it may run
  // on the firmware's task thread.
  bool reattach(TimeNs timeout_ns);
  [[nodiscard]] std::uint32_t reattachments() const { return reattachments_; }
  // Added to the simulator's time (0 until the first re-attach).
  [[nodiscard]] TimeNs offset_ns() const { return offset_ns_; }

 private:
  [[nodiscard]] bool simulator_gone() const;
  void attach();
  SharedMemory shm_;
  LockstepBlock* block_ = nullptr;
  std::int32_t sim_pid_ = 0;  // the block's sim_pid, read once when attaching
  LockstepClientOptions options_;
  ClockLoss loss_ = ClockLoss::kNone;
  TimeNs offset_ns_ = 0;
  std::uint32_t reattachments_ = 0;
  std::array<char, 96> shm_path_{};  // "/<shm name>", made at construction for reattach()
  std::string error_;
};

}  // namespace hal::sim_link
