// The simulated stereo camera as a HAL backend: reads the shared-memory camera channel
// that parallax-sim writes (see camera_channel.hpp for the layout and the protocol).
#pragma once

#include <string>

#include "hal/sim_link/camera_channel.hpp"
#include "hal/sim_link/shared_memory.hpp"
#include "hal/stereo_camera.hpp"

namespace hal::sim_link {

struct CameraReaderCounters {
  std::uint64_t frames = 0;
  std::uint64_t skipped = 0;  // newer frames arrived before older ones were read
  std::uint64_t torn_retries = 0;
  // Captures refused (kDisconnected) because the header's geometry no longer matched the
  // one validated at open: the segment was overwritten by something other than its writer.
  std::uint64_t corrupt_header = 0;
  // Newest frames refused, never returned (capture says kCorrupt; camera_channel.hpp,
  // "Integrity"): a slot that stayed marked as being written, and a complete-looking slot
  // whose check did not match its bytes.
  std::uint64_t torn_frames = 0;
  std::uint64_t corrupt_slots = 0;
};

// Which time the reader reports as StereoFrameInfo::capture_time_ns, so that it is on the
// firmware's clock: the simulated time (the firmware runs on the lockstep clock) or the
// writer's CLOCK_MONOTONIC publish instant (the firmware runs on the POSIX clock).
enum class ShmTimestamps : std::uint8_t { kSimulated, kMonotonic };

class ShmStereoCamera final : public hal::StereoCamera {
 public:
  // Copy attempts per capture (a torn copy is retried at once).
  static constexpr int kCapturePasses = 64;
  // Opens the channel read-only; on failure valid() is false and error() says why (not
  // running, not this user's 0600 segment, wrong magic or version, a geometry that is not
  // this version's layout or does not fit the mapping, no writer pid).
  explicit ShmStereoCamera(const std::string& channel,
                           ShmTimestamps timestamps = ShmTimestamps::kSimulated);

  [[nodiscard]] bool valid() const { return header_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const CameraReaderCounters& counters() const { return counters_; }
  // The geometry validated at open (all zero when invalid); the only one the reader uses.
  [[nodiscard]] const CameraLayout& layout() const { return layout_; }
  [[nodiscard]] std::size_t mapping_bytes() const { return shm_.size(); }

  [[nodiscard]] hal::ImageGeometry geometry() const override;
  hal::CameraStatus capture(hal::StereoFrameBuffers buffers, hal::StereoFrameInfo& info,
                            TimeNs timeout_ns) override;
  hal::CameraStatus wait_frame(TimeNs timeout_ns) override;  // futex on publish_seq
  [[nodiscard]] hal::CameraIntegrity integrity() const override {
    return {counters_.torn_frames, counters_.corrupt_slots, counters_.torn_retries,
            counters_.corrupt_header};
  }

 private:
  [[nodiscard]] bool writer_gone() const;
  [[nodiscard]] bool header_intact();
  // A frame number the reader has not taken yet and may try (see last_frame_).
  [[nodiscard]] bool is_new(std::uint64_t latest) const {
    return latest > last_frame_ && latest != refused_frame_;
  }
  SharedMemory shm_;
  const CameraChannelHeader* header_ = nullptr;
  CameraLayout layout_{};
  std::int32_t writer_pid_ = 0;
  ShmTimestamps timestamps_ = ShmTimestamps::kSimulated;
  std::string error_;
  // The newest frame handed out, so only a frame that passed every check moves it: a
  // refused frame number may be garbage (a latest_frame another process scribbled), and
  // taking it as seen would make every real frame after it look old for good.
  std::uint64_t last_frame_ = 0;
  std::uint64_t refused_frame_ = 0;  // the last refused frame (torn or corrupt), not retried
  CameraReaderCounters counters_{};
};

}  // namespace hal::sim_link
