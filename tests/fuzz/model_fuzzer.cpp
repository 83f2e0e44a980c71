// libFuzzer harness: the firmware's model loaders on the same bytes — the int8 detector
// (.pxq8, perception::Model::load) and the DQN policy (.pxpl, control::Policy::load), each
// on the input as given and on a copy whose trailing CRC-32 is recomputed, so mutations get
// past the CRC to the table, shape and value checks behind it (a fuzzer cannot forge a
// CRC-32 by chance) — and the stereo calibration text (.yaml, parse_calibration), the third
// file ModelStore checks at start-up.
//
// A file that loads is then used the way the firmware uses it: the detector runs once on
// both kernel paths in an arena of the planned size (the engine trusts the tables load()
// accepted, so this is where a loader gap would show as an out-of-bounds access), the
// policy computes Q-values. Invariants (a violation traps): a refusal carries a message;
// an accepted policy gives a greedy action in range; an accepted calibration passes its own
// check().
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "firmware/control/policy.hpp"
#include "firmware/core/crc32.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/stereo/calibration.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

namespace perception = parallax::perception;
namespace control = parallax::control;

// Run the engine only on models small enough to keep the fuzzer fast.
constexpr std::size_t kMaxArenaBytes = 256U << 10;
constexpr double kMaxMacs = 4e6;

double estimated_macs(const perception::Model& m) {
  double macs = 0.0;
  for (std::size_t i = 0; i < m.layer_count(); ++i) {
    const perception::LayerInfo& l = m.layer(i);
    const double out = static_cast<double>(m.tensor(l.outputs[0]).shape.elements());
    const double in_c = static_cast<double>(m.tensor(l.inputs[0]).shape.channels);
    const double k = std::max(1, l.kernel);
    macs += out * std::max(1.0, k * k * in_c);
  }
  return macs;
}

void run_detector(const perception::Model& m) {
  if (m.arena_bytes_required() > kMaxArenaBytes || estimated_macs(m) > kMaxMacs) return;
  std::vector<std::uint8_t> arena(m.arena_bytes_required() + 1);
  perception::Engine e;
  const perception::Status s = e.init(m, arena);
  if (!s.ok()) {
    FUZZ_CHECK(s.what()[0] != '\0');
    return;
  }
  const perception::Shape in = m.tensor(m.input_tensor()).shape;
  std::vector<std::uint8_t> image(in.elements());
  for (std::size_t i = 0; i < image.size(); ++i)
    image[i] = static_cast<std::uint8_t>(i * 37U + 11U);
  for (const auto path : {perception::KernelPath::kReference, perception::KernelPath::kOptimised}) {
    if (!e.set_input(image, in.width, in.height, static_cast<std::size_t>(in.width)).ok()) return;
    FUZZ_CHECK(e.invoke(path));
  }
  for (std::size_t i = 0; i < e.level_count(); ++i)
    (void)e.head_level(i);
}

void fuzz_detector(std::span<const std::uint8_t> file) {
  perception::Model m;
  const perception::Status s = m.load(file);
  if (!s.ok()) {
    FUZZ_CHECK(!m.loaded());
    FUZZ_CHECK(s.what()[0] != '\0');
    return;
  }
  FUZZ_CHECK(m.loaded());
  run_detector(m);
}

void fuzz_policy(std::span<const std::uint8_t> file) {
  control::Policy p;
  const control::PolicyStatus s = p.load(file);
  if (s != control::PolicyStatus::kOk) {
    FUZZ_CHECK(!p.loaded());
    FUZZ_CHECK(control::to_string(s)[0] != '\0');
    return;
  }
  FUZZ_CHECK(p.loaded());
  (void)p.check_compatible(control::StateConfig{}, control::ActionConfig{},
                           control::kPolicyFlagSectorMemory);
  control::PolicyState state{};
  for (std::size_t i = 0; i < state.size(); ++i)
    state[i] = 0.1F * static_cast<float>(i);
  (void)p.q_values(state);
  FUZZ_CHECK(p.greedy_action(state) < control::kActions);
}

// Both loaders see the same bytes: the corpus holds seeds of both formats.
void fuzz_both(std::span<const std::uint8_t> file) {
  fuzz_detector(file);
  fuzz_policy(file);
}

void fuzz_calibration(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);  // NUL-terminated
  perception::StereoCalibration c;
  std::array<char, 128> why{};
  if (perception::parse_calibration(text.c_str(), c, &why) == perception::StereoStatus::kOk) {
    FUZZ_CHECK(c.check() == perception::StereoStatus::kOk);
  } else {
    FUZZ_CHECK(why[0] != '\0');
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> file(data, size);
  fuzz_both(file);
  if (size < 8192) fuzz_calibration(data, size);
  if (size >= 8) {
    std::vector<std::uint8_t> sealed(data, data + size);
    const std::uint32_t crc = parallax::core::crc32_ieee(std::span(sealed.data(), size - 4));
    for (int b = 0; b < 4; ++b)
      sealed[size - 4 + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(crc >> (8 * b));
    fuzz_both(sealed);
  }
  return 0;
}
