#include "hal/sim_link/shm_stereo_camera.hpp"

#include <signal.h>

#include <atomic>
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

// The writer stores the magic last, with release: an acquire load that sees it sees the
// rest of the header (also on weakly ordered CPUs).
std::uint32_t load_magic(const CameraChannelHeader& h) {
  return std::atomic_ref<std::uint32_t>(const_cast<std::uint32_t&>(h.magic))
      .load(std::memory_order_acquire);
}
}  // namespace

ShmStereoCamera::ShmStereoCamera(const std::string& channel, ShmTimestamps timestamps)
    : timestamps_(timestamps) {
  shm_ = SharedMemory::open(camera_shm_name(channel), ShmAccess::kReadOnly, error_);
  if (!shm_.valid()) return;
  const std::string what = "camera channel '" + channel + "': ";
  if (shm_.size() < sizeof(CameraChannelHeader)) {
    error_ = what + "truncated mapping (" + std::to_string(shm_.size()) + " bytes)";
    return;
  }
  const auto* h = static_cast<const CameraChannelHeader*>(shm_.data());
  if (load_magic(*h) != kCameraChannelMagic) {
    error_ = what + "bad magic (not a Parallax camera channel)";
    return;
  }
  if (h->version != kCameraChannelVersion) {
    error_ = what + "version " + std::to_string(h->version) + ", this reader speaks " +
             std::to_string(kCameraChannelVersion);
    return;
  }
  // Read once: from here on only the private copy is used (camera_channel.hpp, "Trust").
  const CameraLayout layout = layout_in_header(*h);
  const std::int32_t pid = h->writer_pid;
  if (const char* why = validate_camera_layout(layout, shm_.size())) {
    error_ = what + "refused: " + why + " (" + std::to_string(layout.width_px) + "x" +
             std::to_string(layout.height_px) + ", " + std::to_string(layout.slot_count) +
             " slots of " + std::to_string(layout.slot_bytes) + " bytes after " +
             std::to_string(layout.header_bytes) + ", mapping " + std::to_string(shm_.size()) +
             " bytes)";
    return;
  }
  if (pid <= 0) {
    error_ = what + "refused: writer pid " + std::to_string(pid) + " is not a process";
    return;
  }
  layout_ = layout;
  writer_pid_ = pid;
  header_ = h;
}

hal::ImageGeometry ShmStereoCamera::geometry() const {
  return {layout_.width_px, layout_.height_px};
}

bool ShmStereoCamera::writer_gone() const {
  if (header_->writer_state.load(std::memory_order_acquire) ==
      static_cast<std::uint32_t>(WriterState::kClosed))
    return true;
  return kill(writer_pid_, 0) != 0 && errno == ESRCH;
}

bool ShmStereoCamera::header_intact() {
  if (layout_in_header(*header_) == layout_) return true;
  ++counters_.corrupt_header;
  return false;
}

hal::CameraStatus ShmStereoCamera::wait_frame(TimeNs timeout_ns) {
  if (header_ == nullptr) return hal::CameraStatus::kDisconnected;
  const TimeNs end = mono_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  // Bounded: each pass returns or waits on the futex until the end.
  for (int pass = 0; pass < 64; ++pass) {
    if (!header_intact()) return hal::CameraStatus::kDisconnected;
    const std::uint32_t seen_seq = header_->publish_seq.load(std::memory_order_acquire);
    if (is_new(header_->latest_frame.load(std::memory_order_acquire)))
      return hal::CameraStatus::kOk;
    if (writer_gone()) return hal::CameraStatus::kDisconnected;
    const TimeNs left = end - mono_ns();
    if (left <= 0) return hal::CameraStatus::kNoFrame;
    futex_wait(header_->publish_seq, seen_seq, left);
  }
  return hal::CameraStatus::kNoFrame;
}

hal::CameraStatus ShmStereoCamera::capture(hal::StereoFrameBuffers buffers,
                                           hal::StereoFrameInfo& info, TimeNs timeout_ns) {
  if (header_ == nullptr) return hal::CameraStatus::kDisconnected;
  const std::size_t image_bytes = layout_.image_bytes();
  if (buffers.left.size() < image_bytes || buffers.right.size() < image_bytes) {
    return hal::CameraStatus::kBufferTooSmall;
  }
  const TimeNs end = mono_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  const auto* base = static_cast<const std::uint8_t*>(shm_.data());
  // The newest frame, while it was marked as being written on every pass since the first
  // that saw it (0: none): a write that never completes is refused once the passes are used
  // up, also when it arrived during a wait. `seen`: the frame the previous copy attempt saw.
  std::uint64_t torn = 0;
  std::uint64_t seen = 0;
  // Bounded: each pass either copies a frame, waits on the futex, or retries a torn copy.
  for (int pass = 0; pass < kCapturePasses; ++pass) {
    // Only a sign of corruption: the copy below uses the private layout either way.
    if (!header_intact()) return hal::CameraStatus::kDisconnected;
    const std::uint32_t seen_seq = header_->publish_seq.load(std::memory_order_acquire);
    const std::uint64_t latest = header_->latest_frame.load(std::memory_order_acquire);
    if (latest == 0 || !is_new(latest)) {
      if (writer_gone()) return hal::CameraStatus::kDisconnected;
      const TimeNs left = end - mono_ns();
      if (left <= 0) return hal::CameraStatus::kNoFrame;
      futex_wait(header_->publish_seq, seen_seq, left);
      continue;
    }
    // Within the mapping whatever `latest` is: validate_camera_layout checked end_bytes().
    const std::uint8_t* slot_base = base + layout_.slot_offset(latest);
    const auto* slot = reinterpret_cast<const CameraSlotHeader*>(slot_base);
    const std::uint64_t s1 = slot->seq.load(std::memory_order_acquire);
    if ((s1 & 1U) != 0U) {
      ++counters_.torn_retries;
      torn = latest != seen || torn == latest ? latest : 0;
      seen = latest;
      continue;
    }
    torn = 0;
    seen = latest;
    // The slot may be rewritten while we copy: atomic accesses (camera_channel.hpp), and
    // nothing copied counts until seq is seen unchanged below.
    const std::uint64_t frame = load_relaxed(slot->frame_counter);
    const std::int64_t capture_ns = load_relaxed(slot->capture_time_ns);
    const std::int64_t publish_ns = load_relaxed(slot->publish_monotonic_ns);
    const std::uint64_t stored_check = load_relaxed(slot->check);
    std::uint64_t check = slot_check_fields(frame, capture_ns, publish_ns);
    check = seqlock_copy_out_checked(slot_base + sizeof(CameraSlotHeader), buffers.left.data(),
                                     image_bytes, check);
    check = seqlock_copy_out_checked(slot_base + sizeof(CameraSlotHeader) + image_bytes,
                                     buffers.right.data(), image_bytes, check);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot->seq.load(std::memory_order_relaxed) != s1 || frame != latest) {
      ++counters_.torn_retries;
      continue;
    }
    if (check != stored_check) {
      // Consistent by its seqlock, yet not what the writer wrote: refused and not retried
      // (the same bytes would fail again), so the next frame is the next one tried.
      ++counters_.corrupt_slots;
      refused_frame_ = latest;
      return hal::CameraStatus::kCorrupt;
    }
    if (last_frame_ != 0 && frame > last_frame_ + 1) counters_.skipped += frame - last_frame_ - 1;
    last_frame_ = frame;
    ++counters_.frames;
    info.frame_counter = frame;
    info.capture_time_ns = timestamps_ == ShmTimestamps::kSimulated ? capture_ns : publish_ns;
    info.geometry = geometry();
    return hal::CameraStatus::kOk;
  }
  if (torn != 0) {
    // The newest frame stayed marked as being written through every pass (a writer that
    // laps the reader publishes a newer frame meanwhile): refused, not retried.
    ++counters_.torn_frames;
    refused_frame_ = torn;
    return hal::CameraStatus::kCorrupt;
  }
  return hal::CameraStatus::kNoFrame;
}

}  // namespace hal::sim_link
