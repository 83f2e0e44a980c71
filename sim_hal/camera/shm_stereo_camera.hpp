// The simulated stereo camera as a HAL backend: reads the shared-memory camera channel
// that parallax-sim writes (see camera_channel.hpp for the layout and the protocol).
#pragma once

#include <string>

#include "hal/stereo_camera.hpp"
#include "sim_hal/camera/camera_channel.hpp"
#include "sim_hal/ipc/shared_memory.hpp"

namespace parallax::sim {

struct CameraReaderCounters {
  std::uint64_t frames = 0;
  std::uint64_t skipped = 0;  // newer frames arrived before older ones were read
  std::uint64_t torn_retries = 0;
};

class ShmStereoCamera final : public hal::StereoCamera {
 public:
  // Opens the channel; on failure valid() is false and error() says why (not running,
  // wrong magic or version).
  explicit ShmStereoCamera(const std::string& channel);

  [[nodiscard]] bool valid() const { return header_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const CameraReaderCounters& counters() const { return counters_; }

  [[nodiscard]] hal::ImageGeometry geometry() const override;
  hal::CameraStatus capture(hal::StereoFrameBuffers buffers, hal::StereoFrameInfo& info,
                            hal::TimeNs timeout_ns) override;

 private:
  [[nodiscard]] bool writer_gone() const;
  ipc::SharedMemory shm_;
  const CameraChannelHeader* header_ = nullptr;
  std::string error_;
  std::uint64_t last_frame_ = 0;
  CameraReaderCounters counters_{};
};

}  // namespace parallax::sim
