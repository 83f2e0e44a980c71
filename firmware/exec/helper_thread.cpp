#include "firmware/exec/helper_thread.hpp"

namespace parallax::exec {

bool HelperThread::start(StartHook hook, void* context) {
  if (thread_.joinable()) return false;
  stopping_.store(false, std::memory_order_relaxed);
  // Posts start counting from here (a restarted helper must not rerun an old job).
  const std::uint32_t base = posted_.load(std::memory_order_relaxed);
  thread_ = std::thread([this, hook, context, base] { loop(hook, context, base); });
  return true;
}

void HelperThread::stop() {
  if (!thread_.joinable()) return;
  wait();
  stopping_.store(true, std::memory_order_relaxed);
  posted_.fetch_add(1, std::memory_order_release);  // wakes the loop, which sees stopping_
  posted_.notify_one();
  thread_.join();
  last_posted_ = posted_.load(std::memory_order_relaxed);
  done_.store(last_posted_, std::memory_order_relaxed);
}

bool HelperThread::post(HelperJob& job) {
  if (!thread_.joinable() || done_.load(std::memory_order_acquire) != last_posted_) {
    ++refused_;
    return false;
  }
  job_ = &job;
  last_posted_ = posted_.fetch_add(1, std::memory_order_release) + 1;
  posted_.notify_one();
  return true;
}

void HelperThread::wait() {
  for (std::uint32_t d = done_.load(std::memory_order_acquire); d != last_posted_;
       d = done_.load(std::memory_order_acquire)) {
    done_.wait(d, std::memory_order_acquire);
  }
}

void HelperThread::loop(StartHook hook, void* context, std::uint32_t seen) {
  if (hook != nullptr) hook(context);
  for (;;) {
    std::uint32_t p = posted_.load(std::memory_order_acquire);
    while (p == seen) {
      posted_.wait(p, std::memory_order_acquire);
      p = posted_.load(std::memory_order_acquire);
    }
    seen = p;
    if (stopping_.load(std::memory_order_relaxed)) return;
    job_->run_on_helper();
    done_.store(seen, std::memory_order_release);
    done_.notify_one();
  }
}

}  // namespace parallax::exec
