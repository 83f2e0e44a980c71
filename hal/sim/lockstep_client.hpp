// The firmware's side of the lockstep channel (lockstep_block.hpp): a hal::Clock whose time
// is the simulator's.
//
// sleep_until_ns() never blocks forever. It returns false, with loss() saying why, when
//   - the simulator shut the run down (kShutdown: an orderly end),
//   - the simulator's process is gone (kSourceGone: checked every poll slice), or
//   - simulated time did not advance for stall_timeout_ns of real time (kStalled: a hung
//     or stopped simulator).
// Once lost, the clock stays lost: every later sleep returns false at once, and now_ns()
// keeps the last simulated time.
#pragma once

#include <string>

#include "hal/board.hpp"
#include "hal/clock.hpp"
#include "hal/sim/lockstep_block.hpp"
#include "hal/sim/shared_memory.hpp"

namespace hal::sim_backend {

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

 private:
  [[nodiscard]] bool simulator_gone() const;
  SharedMemory shm_;
  LockstepBlock* block_ = nullptr;
  LockstepClientOptions options_;
  ClockLoss loss_ = ClockLoss::kNone;
  std::string error_;
};

}  // namespace hal::sim_backend
