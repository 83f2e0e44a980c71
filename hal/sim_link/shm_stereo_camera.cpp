#include "hal/sim_link/shm_stereo_camera.hpp"

#include <signal.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "hal/linux/deadline.hpp"
#include "hal/sim_link/futex.hpp"

namespace hal::sim_link {

namespace {
TimeNs mono_ns() {
  return linux_backend::Deadline::mono_ns();
}
}  // namespace

ShmStereoCamera::ShmStereoCamera(const std::string& channel, ShmTimestamps timestamps)
    : timestamps_(timestamps) {
  shm_ = SharedMemory::open(camera_shm_name(channel), error_);
  if (!shm_.valid()) return;
  const auto* h = static_cast<const CameraChannelHeader*>(shm_.data());
  if (shm_.size() < sizeof(CameraChannelHeader) || h->magic != kCameraChannelMagic) {
    error_ = "camera channel '" + channel + "': bad magic (not a Parallax camera channel)";
    return;
  }
  if (h->version != kCameraChannelVersion) {
    error_ = "camera channel '" + channel + "': version " + std::to_string(h->version) +
             ", this reader speaks " + std::to_string(kCameraChannelVersion);
    return;
  }
  if (shm_.size() < camera_channel_bytes(h->width_px, h->height_px) || h->slot_count == 0) {
    error_ = "camera channel '" + channel + "': truncated mapping";
    return;
  }
  header_ = h;
}

hal::ImageGeometry ShmStereoCamera::geometry() const {
  if (header_ == nullptr) return {};
  return {header_->width_px, header_->height_px};
}

bool ShmStereoCamera::writer_gone() const {
  if (header_->writer_state.load() == static_cast<std::uint32_t>(WriterState::kClosed)) return true;
  return kill(header_->writer_pid, 0) != 0 && errno == ESRCH;
}

hal::CameraStatus ShmStereoCamera::wait_frame(TimeNs timeout_ns) {
  if (header_ == nullptr) return hal::CameraStatus::kDisconnected;
  const TimeNs end = mono_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  auto* mutable_header = const_cast<CameraChannelHeader*>(header_);
  // Bounded: each pass returns or waits on the futex until the end.
  for (int pass = 0; pass < 64; ++pass) {
    const std::uint32_t seen_seq = header_->publish_seq.load(std::memory_order_acquire);
    if (header_->latest_frame.load(std::memory_order_acquire) > last_frame_)
      return hal::CameraStatus::kOk;
    if (writer_gone()) return hal::CameraStatus::kDisconnected;
    const TimeNs left = end - mono_ns();
    if (left <= 0) return hal::CameraStatus::kNoFrame;
    futex_wait(mutable_header->publish_seq, seen_seq, left);
  }
  return hal::CameraStatus::kNoFrame;
}

hal::CameraStatus ShmStereoCamera::capture(hal::StereoFrameBuffers buffers,
                                           hal::StereoFrameInfo& info, TimeNs timeout_ns) {
  if (header_ == nullptr) return hal::CameraStatus::kDisconnected;
  const std::size_t image_bytes = geometry().bytes();
  if (buffers.left.size() < image_bytes || buffers.right.size() < image_bytes) {
    return hal::CameraStatus::kBufferTooSmall;
  }
  const TimeNs end = mono_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  auto* mutable_header = const_cast<CameraChannelHeader*>(header_);
  // Bounded: each pass either copies a frame, waits on the futex, or retries a torn copy.
  for (int pass = 0; pass < 64; ++pass) {
    const std::uint32_t seen_seq = header_->publish_seq.load(std::memory_order_acquire);
    const std::uint64_t latest = header_->latest_frame.load(std::memory_order_acquire);
    if (latest == 0 || latest <= last_frame_) {
      if (writer_gone()) return hal::CameraStatus::kDisconnected;
      const TimeNs left = end - mono_ns();
      if (left <= 0) return hal::CameraStatus::kNoFrame;
      futex_wait(mutable_header->publish_seq, seen_seq, left);
      continue;
    }
    const auto* slot_base = static_cast<const std::uint8_t*>(shm_.data()) + header_->header_bytes +
                            (latest % header_->slot_count) * header_->slot_bytes;
    const auto* slot = reinterpret_cast<const CameraSlotHeader*>(slot_base);
    const std::uint64_t s1 = slot->seq.load(std::memory_order_acquire);
    if ((s1 & 1U) != 0U) {
      ++counters_.torn_retries;
      continue;
    }
    const std::uint64_t frame = slot->frame_counter;
    const TimeNs t = timestamps_ == ShmTimestamps::kSimulated ? slot->capture_time_ns
                                                              : slot->publish_monotonic_ns;
    std::memcpy(buffers.left.data(), slot_base + sizeof(CameraSlotHeader), image_bytes);
    std::memcpy(buffers.right.data(), slot_base + sizeof(CameraSlotHeader) + image_bytes,
                image_bytes);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot->seq.load(std::memory_order_relaxed) != s1 || frame != latest) {
      ++counters_.torn_retries;
      continue;
    }
    if (last_frame_ != 0 && frame > last_frame_ + 1) counters_.skipped += frame - last_frame_ - 1;
    last_frame_ = frame;
    ++counters_.frames;
    info.frame_counter = frame;
    info.capture_time_ns = t;
    info.geometry = geometry();
    return hal::CameraStatus::kOk;
  }
  return hal::CameraStatus::kNoFrame;
}

}  // namespace hal::sim_link
