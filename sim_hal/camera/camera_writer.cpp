#include "sim_hal/camera/camera_writer.hpp"

#include <unistd.h>

#include <cstring>
#include <ctime>

#include "hal/sim_link/futex.hpp"

namespace parallax::sim {

namespace sb = hal::sim_link;

CameraWriter::CameraWriter(const std::string& channel, std::uint16_t width_px,
                           std::uint16_t height_px) {
  shm_ = sb::SharedMemory::create(sb::camera_shm_name(channel),
                                  sb::camera_channel_bytes(width_px, height_px), error_);
  if (!shm_.valid()) return;
  auto* h = new (shm_.data()) CameraChannelHeader{};
  h->version = sb::kCameraChannelVersion;
  h->slot_count = sb::kCameraSlots;
  h->width_px = width_px;
  h->height_px = height_px;
  h->header_bytes = sb::align64(sizeof(CameraChannelHeader));
  h->slot_bytes = sb::camera_slot_bytes(width_px, height_px);
  h->writer_pid = static_cast<std::int32_t>(getpid());
  auto* base = static_cast<std::uint8_t*>(shm_.data());
  for (std::uint32_t i = 0; i < sb::kCameraSlots; ++i) {
    new (base + h->header_bytes + i * h->slot_bytes) sb::CameraSlotHeader{};
  }
  h->writer_state.store(static_cast<std::uint32_t>(sb::WriterState::kRunning));
  // The magic goes last: a reader that sees it sees a fully initialised header.
  std::atomic_thread_fence(std::memory_order_release);
  h->magic = sb::kCameraChannelMagic;
}

CameraWriter::~CameraWriter() {
  if (!shm_.valid()) return;
  header()->writer_state.store(static_cast<std::uint32_t>(sb::WriterState::kClosed));
  header()->publish_seq.fetch_add(1);
  sb::futex_wake_all(header()->publish_seq);
}

CameraChannelHeader* CameraWriter::header() const {
  return static_cast<CameraChannelHeader*>(shm_.data());
}

bool CameraWriter::publish(std::span<const std::uint8_t> left, std::span<const std::uint8_t> right,
                           hal::TimeNs capture_time_ns) {
  if (!shm_.valid()) return false;
  CameraChannelHeader* h = header();
  const std::size_t image_bytes = static_cast<std::size_t>(h->width_px) * h->height_px;
  if (left.size() < image_bytes || right.size() < image_bytes) return false;
  const std::uint64_t frame = next_frame_++;
  auto* slot_base = static_cast<std::uint8_t*>(shm_.data()) + h->header_bytes +
                    (frame % h->slot_count) * h->slot_bytes;
  auto* slot = reinterpret_cast<sb::CameraSlotHeader*>(slot_base);
  std::uint8_t* pixels = slot_base + sizeof(sb::CameraSlotHeader);
  const std::uint64_t s = slot->seq.load(std::memory_order_relaxed);
  slot->seq.store(s + 1, std::memory_order_relaxed);  // odd: being written
  std::atomic_thread_fence(std::memory_order_release);
  slot->frame_counter = frame;
  slot->capture_time_ns = capture_time_ns;
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  slot->publish_monotonic_ns = static_cast<std::int64_t>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
  std::memcpy(pixels, left.data(), image_bytes);
  std::memcpy(pixels + image_bytes, right.data(), image_bytes);
  slot->seq.store(s + 2, std::memory_order_release);  // even: complete
  h->latest_frame.store(frame, std::memory_order_release);
  h->publish_seq.fetch_add(1, std::memory_order_release);
  sb::futex_wake_all(h->publish_seq);
  return true;
}

}  // namespace parallax::sim
