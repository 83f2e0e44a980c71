// The shared-memory camera channel between parallax-sim (writer: sim_hal/camera/
// camera_writer.hpp) and the firmware's simulated stereo camera (reader: the HAL backend
// shm_stereo_camera.hpp next to this file), at /dev/shm/parallax-cam-<NAME>. The layout
// lives here, in the HAL backend, so the simulator includes the firmware side's layout and
// not the other way round.
//
// Layout (version 2, native endianness, offsets from the start of the mapping):
//   CameraChannelHeader                                   at 0
//   slot i: CameraSlotHeader, then left[W*H], right[W*H]  at header_bytes + i*slot_bytes
// Images are 8-bit grey, row-major, no padding. Frames go to slot (frame_counter mod
// slot_count) in turn.
//
// Concurrency: a seqlock per slot, no mutex. The writer makes the slot's `seq` odd, writes,
// makes it even, then publishes `latest_frame` and bumps the futex word `publish_seq`. A
// reader copies the newest slot and accepts the copy only if `seq` was even and unchanged
// around it (and the slot still holds the frame it wanted), else it retries. Readers never
// write anything the writer waits for, so a crashed reader can hold nothing, and a crashed
// writer leaves the readers with "no new frame" (or kDisconnected once writer_state says
// closed or its pid is gone).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace hal::sim_link {

inline constexpr std::uint32_t kCameraChannelMagic = 0x4D414358;  // "XCAM"
inline constexpr std::uint32_t kCameraChannelVersion = 2;         // 2: publish_monotonic_ns
inline constexpr std::uint32_t kCameraSlots = 4;

enum class WriterState : std::uint32_t { kStarting = 0, kRunning = 1, kClosed = 2 };

struct alignas(64) CameraChannelHeader {
  std::uint32_t magic;
  std::uint32_t version;
  std::uint32_t slot_count;
  std::uint16_t width_px;
  std::uint16_t height_px;
  std::uint64_t header_bytes;
  std::uint64_t slot_bytes;
  std::int32_t writer_pid;
  std::atomic<std::uint32_t> writer_state;
  std::atomic<std::uint32_t> publish_seq;   // futex word: +1 per published frame
  std::atomic<std::uint64_t> latest_frame;  // newest complete frame counter, 0 = none yet
};

struct alignas(64) CameraSlotHeader {
  std::atomic<std::uint64_t> seq;  // odd while being written
  std::uint64_t frame_counter;
  std::int64_t capture_time_ns;       // simulated time of the exposure
  std::int64_t publish_monotonic_ns;  // writer's CLOCK_MONOTONIC when the frame was published
};

constexpr std::uint64_t align64(std::uint64_t n) {
  return (n + 63U) & ~std::uint64_t{63};
}
constexpr std::uint64_t camera_slot_bytes(std::uint16_t w, std::uint16_t h) {
  return align64(sizeof(CameraSlotHeader) + 2ULL * w * h);
}
constexpr std::uint64_t camera_channel_bytes(std::uint16_t w, std::uint16_t h) {
  return align64(sizeof(CameraChannelHeader)) + kCameraSlots * camera_slot_bytes(w, h);
}

inline std::string camera_shm_name(const std::string& channel) {
  return "parallax-cam-" + channel;
}

}  // namespace hal::sim_link
