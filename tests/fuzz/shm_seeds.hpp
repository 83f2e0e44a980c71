// Seeds of the shm harness (shm_fuzzer.cpp, whose header describes the record format):
// a clean publish/capture sequence, and sequences that garble the header's geometry, the
// slot headers, the magic and the whole segment, then restore and re-open. Used by
// make_seeds.cpp (tools/parallax fuzz --seeds).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace parallax::fuzz_seeds {

class ShmSeed {
 public:
  ShmSeed& publish(std::uint8_t v) { return op(0).raw({v}); }
  ShmSeed& capture() { return op(1); }
  ShmSeed& wait() { return op(2); }
  ShmSeed& poke(std::uint16_t at, const std::vector<std::uint8_t>& bytes) {
    op(3).raw({static_cast<std::uint8_t>(at), static_cast<std::uint8_t>(at >> 8U),
               static_cast<std::uint8_t>(bytes.size() - 1)});
    return raw(bytes);
  }
  // Fields in CameraChannelHeader order: 0 magic, 1 version, 2 slot_count, 3 width,
  // 4 height, 5 header_bytes, 6 slot_bytes, 7 writer_pid, 8 writer_state, 9 publish_seq,
  // 10 latest_frame.
  ShmSeed& header(std::uint8_t field, std::uint64_t value) { return op(4).raw({field}).u64(value); }
  // Slot fields: 0 seq, 1 frame_counter, 2 capture_time_ns, 3 publish_monotonic_ns.
  ShmSeed& slot(std::uint8_t slot, std::uint8_t field, std::uint64_t value) {
    return op(5).raw({static_cast<std::uint8_t>(slot | (field << 2U))}).u64(value);
  }
  ShmSeed& reopen() { return op(6); }
  ShmSeed& restore() { return op(7); }
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  ShmSeed& op(std::uint8_t o) { return raw({o}); }
  ShmSeed& raw(const std::vector<std::uint8_t>& b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  ShmSeed& u64(std::uint64_t v) {
    std::uint8_t b[8];
    std::memcpy(b, &v, 8);
    return raw(std::vector<std::uint8_t>(b, b + 8));
  }
  std::vector<std::uint8_t> bytes_;
};

inline std::vector<std::pair<std::string, std::vector<std::uint8_t>>> shm_seeds() {
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> seeds;
  seeds.emplace_back("clean.bin", ShmSeed{}
                                      .capture()
                                      .publish(1)
                                      .capture()
                                      .publish(2)
                                      .publish(3)
                                      .wait()
                                      .capture()
                                      .capture()
                                      .bytes());
  seeds.emplace_back("header_geometry.bin", ShmSeed{}
                                                .publish(5)
                                                .capture()
                                                .header(2, 0)
                                                .publish(6)
                                                .capture()
                                                .wait()
                                                .header(5, std::uint64_t{1} << 62U)
                                                .header(6, std::uint64_t{1} << 40U)
                                                .capture()
                                                .reopen()
                                                .restore()
                                                .publish(7)
                                                .capture()
                                                .reopen()
                                                .publish(8)
                                                .capture()
                                                .bytes());
  seeds.emplace_back("slot_headers.bin", ShmSeed{}
                                             .publish(1)
                                             .slot(1, 0, 1)
                                             .capture()
                                             .publish(2)
                                             .slot(2, 1, ~std::uint64_t{0})
                                             .header(10, ~std::uint64_t{0})
                                             .capture()
                                             .publish(3)
                                             .capture()
                                             .header(8, 2)
                                             .capture()
                                             .wait()
                                             .bytes());
  // A smaller geometry that fits: a re-opened reader may take it (one slot of 16 x 4).
  seeds.emplace_back("other_geometry.bin", ShmSeed{}
                                               .publish(9)
                                               .header(3, 16)
                                               .header(2, 1)
                                               .header(6, 192)
                                               .reopen()
                                               .publish(10)
                                               .capture()
                                               .header(7, 0)
                                               .reopen()
                                               .capture()
                                               .bytes());
  seeds.emplace_back("magic_and_bytes.bin", ShmSeed{}
                                                .publish(4)
                                                .poke(0, {0xDE, 0xAD, 0xBE, 0xEF})
                                                .reopen()
                                                .capture()
                                                .poke(0, {0x58, 0x43, 0x41, 0x4D})
                                                .reopen()
                                                .poke(70, std::vector<std::uint8_t>(32, 0xFF))
                                                .poke(300, std::vector<std::uint8_t>(32, 0x01))
                                                .publish(5)
                                                .capture()
                                                .poke(8, std::vector<std::uint8_t>(24, 0))
                                                .capture()
                                                .restore()
                                                .capture()
                                                .bytes());
  return seeds;
}

}  // namespace parallax::fuzz_seeds
