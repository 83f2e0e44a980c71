// A second core for one task's job: fork-join inside a job, not a task of its own. The
// perception task posts the dense stereo bands here and runs the detector meanwhile
// (firmware/app/perception_task.cpp); the bands need only the rectified pair, so the frame →
// decision time becomes about max(detector, bands) instead of their sum.
//
// One thread, created by start() (init: std::thread allocates there only) and joined by
// stop() or the destructor. post() hands over one job and returns at once; wait() returns
// when that job has finished, with everything the job wrote visible to the caller
// (release/acquire on the completion counter). Both are a few atomic operations and at
// most one futex wake or wait each (std::atomic wait/notify): no lock, no allocation.
// wait() is as bounded as the job itself: post only bounded work. One posting thread; one
// job in flight (post() while a job runs is refused and counted).
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

namespace parallax::exec {

class HelperJob {
 public:
  virtual ~HelperJob() = default;
  virtual void run_on_helper() = 0;
};

class HelperThread {
 public:
  // Runs once on the helper thread before its first job (e.g. SCHED_FIFO and pinning to
  // another CPU through hal::apply_realtime, or marking the thread for the heap monitor).
  using StartHook = void (*)(void* context);

  HelperThread() = default;
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;
  ~HelperThread() { stop(); }

  // Init only. False when already started.
  bool start(StartHook hook = nullptr, void* context = nullptr);
  // Joins the thread after the job in flight, if any, has finished. Idempotent.
  void stop();
  [[nodiscard]] bool running() const { return thread_.joinable(); }

  // The posting thread only. False (nothing posted, counted) when not running or when the
  // previous job has not been waited for.
  bool post(HelperJob& job);
  // Until the last posted job has finished; at once when none is in flight.
  void wait();

  // The posting thread only: true when the last posted job has finished (wait() would
  // return at once) or none was posted.
  [[nodiscard]] bool idle() const { return done_.load(std::memory_order_acquire) == last_posted_; }
  [[nodiscard]] std::uint64_t jobs_done() const { return done_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t refused_posts() const { return refused_; }

 private:
  void loop(StartHook hook, void* context, std::uint32_t seen);

  std::thread thread_;
  HelperJob* job_ = nullptr;
  // Sequence numbers: posted_ counts posts (and one more for stop), done_ finished jobs.
  // 32-bit words: std::atomic<uint32_t>::wait is a plain futex on Linux.
  std::atomic<std::uint32_t> posted_{0};
  std::atomic<std::uint32_t> done_{0};
  std::atomic<bool> stopping_{false};
  std::uint32_t last_posted_ = 0;  // the posting thread's copy of posted_
  std::uint64_t refused_ = 0;
};

}  // namespace parallax::exec
