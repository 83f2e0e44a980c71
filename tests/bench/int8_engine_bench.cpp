// Cost of the int8 detector on a realistic-size synthetic YOLOv8-family model (256x192 grey
// input, 16..64 channels, C2f depths 1/2/2/1, DFL head on strides 8/16/32): whole
// inference on the reference and the optimised kernels, model load (CRC + validation) and
// decode + NMS. After the benchmarks a per-layer table (reference vs optimised time) is
// printed, so it is visible where the time goes. With PARALLAX_BENCH_MODEL=FILE.pxq8 the
// same runs use that model (e.g. models/detector_int8.pxq8) on a synthetic image of its size.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "firmware/perception/detection_decoder.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "tests/unit/perception/synthetic_detector.hpp"

namespace parallax::perception {
namespace {

struct Fixture {
  std::vector<std::uint8_t> file;
  std::vector<std::uint8_t> image;
  Model model;
  std::vector<std::uint8_t> arena;
  Engine engine;
  // The firmware's arrangement (FramePipeline): the weights packed once at init.
  std::vector<std::uint8_t> packed_arena;
  std::vector<std::uint8_t> packed;
  Engine packed_engine;
  int width = 256;
  int height = 192;
  Fixture() {
    if (const char* path = std::getenv("PARALLAX_BENCH_MODEL"); path != nullptr) {
      std::ifstream in(path, std::ios::binary);
      file.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } else {
      testing::SyntheticDetectorConfig c;
      c.input_width = width;
      c.input_height = height;
      c.widths = {16, 32, 64, 64, 64};
      c.backbone_depth = {1, 2, 2, 1};
      c.neck_depth = 1;
      file = testing::build_synthetic_detector(c);
    }
    const Status s = model.load(file);
    if (!s.ok()) {
      std::fprintf(stderr, "load failed: %s\n", s.what());
      std::exit(1);
    }
    const Shape& input = model.tensor(model.input_tensor()).shape;
    width = input.width;
    height = input.height;
    image = testing::synthetic_image(width, height, 5);
    arena.resize(model.arena_bytes_required());
    (void)engine.init(model, arena);
    packed_arena.resize(model.arena_bytes_required());
    packed.resize(Engine::packed_weights_bytes(model));
    (void)packed_engine.init(model, packed_arena);
    (void)packed_engine.set_packed_weights(packed);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Invoke(benchmark::State& state, KernelPath path, bool packed) {
  Fixture& f = fixture();
  Engine& e = packed ? f.packed_engine : f.engine;
  for (auto _ : state) {
    (void)e.set_input(f.image, f.width, f.height, f.width);
    e.invoke(path);
    benchmark::ClobberMemory();
  }
  state.SetLabel(path == KernelPath::kReference ? "reference" : optimised_isa());
  state.counters["packed_bytes"] = static_cast<double>(packed ? f.packed.size() : 0);
}
BENCHMARK_CAPTURE(BM_Invoke, reference, KernelPath::kReference, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Invoke, optimised, KernelPath::kOptimised, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Invoke, optimised_packed, KernelPath::kOptimised, true)
    ->Unit(benchmark::kMillisecond);

void BM_LoadModel(benchmark::State& state) {
  Fixture& f = fixture();
  Model m;
  for (auto _ : state)
    benchmark::DoNotOptimize(m.load(f.file).ok());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(f.file.size()));
}
BENCHMARK(BM_LoadModel)->Unit(benchmark::kMicrosecond);

void BM_DecodeNms(benchmark::State& state) {
  Fixture& f = fixture();
  (void)f.engine.set_input(f.image, f.width, f.height, f.width);
  f.engine.invoke(KernelPath::kOptimised);
  static DetectionDecoder decoder;
  (void)decoder.configure(f.engine);
  Detections d;
  for (auto _ : state) {
    decoder.decode(f.engine, DecodeOptions{}, d);
    benchmark::DoNotOptimize(d.count);
  }
  state.counters["candidates"] = static_cast<double>(d.candidates);
  state.counters["detections"] = static_cast<double>(d.count);
}
BENCHMARK(BM_DecodeNms)->Unit(benchmark::kMicrosecond);

double macs(const Model& m, const LayerInfo& l) {
  if (l.op != Op::kConv2d) return 0.0;
  const Shape& in = m.tensor(l.inputs[0]).shape;
  return static_cast<double>(m.tensor(l.outputs[0]).shape.elements()) * l.kernel * l.kernel *
         in.channels;
}

// Minimum over repetitions of one layer's time, in milliseconds (the layers run in order,
// so each repetition is a full pass).
std::vector<std::array<double, 2>> time_layers(int reps) {
  Fixture& f = fixture();
  std::vector<std::array<double, 2>> best(f.model.layer_count(), {1e30, 1e30});
  for (int r = 0; r < reps; ++r) {
    for (int p = 0; p < 2; ++p) {
      const KernelPath path = p == 0 ? KernelPath::kReference : KernelPath::kOptimised;
      (void)f.engine.set_input(f.image, f.width, f.height, f.width);
      for (std::size_t i = 0; i < f.model.layer_count(); ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        f.engine.run_layer(i, path);
        const auto t1 = std::chrono::steady_clock::now();
        best[i][static_cast<std::size_t>(p)] =
            std::min(best[i][static_cast<std::size_t>(p)],
                     std::chrono::duration<double, std::milli>(t1 - t0).count());
      }
    }
  }
  return best;
}

void print_layer_table() {
  Fixture& f = fixture();
  const auto t = time_layers(3);
  std::printf(
      "\nPer-layer time (best of 3), %dx%d input, optimised = %s, arena %zu bytes (tensors %zu + "
      "scratch %zu)\n",
      f.width, f.height, optimised_isa(), f.model.arena_bytes_required(),
      f.model.arena_plan().tensor_bytes, f.model.arena_plan().scratch_bytes);
  std::printf("%5s %-17s %-13s %9s %10s %10s %8s\n", "layer", "op", "output", "MMAC", "ref ms",
              "opt ms", "speedup");
  std::array<std::array<double, 2>, 8> by_op{};
  double total[2] = {0, 0};
  double total_macs = 0;
  for (std::size_t i = 0; i < f.model.layer_count(); ++i) {
    const LayerInfo& l = f.model.layer(i);
    const Shape& o = f.model.tensor(l.outputs[0]).shape;
    char shape[32];
    std::snprintf(shape, sizeof shape, "%dx%dx%d", o.height, o.width, o.channels);
    char op[32];
    std::snprintf(
        op, sizeof op, "%s%s", op_name(l.op),
        l.op == Op::kConv2d ? (l.kernel == 3 ? (l.stride == 2 ? " 3x3/2" : " 3x3") : " 1x1") : "");
    std::printf("%5zu %-17s %-13s %9.2f %10.3f %10.3f %7.1fx\n", i, op, shape,
                macs(f.model, l) / 1e6, t[i][0], t[i][1], t[i][0] / std::max(t[i][1], 1e-6));
    for (int p = 0; p < 2; ++p) {
      by_op[static_cast<std::size_t>(l.op)][static_cast<std::size_t>(p)] +=
          t[i][static_cast<std::size_t>(p)];
      total[p] += t[i][static_cast<std::size_t>(p)];
    }
    total_macs += macs(f.model, l);
  }
  std::printf("\nBy op:\n");
  for (std::size_t op = 1; op < by_op.size(); ++op) {
    if (by_op[op][0] == 0.0) continue;
    std::printf("  %-17s ref %9.3f ms  opt %8.3f ms  %6.1fx\n", op_name(static_cast<Op>(op)),
                by_op[op][0], by_op[op][1], by_op[op][0] / std::max(by_op[op][1], 1e-6));
  }
  std::printf("  %-17s ref %9.3f ms  opt %8.3f ms  %6.1fx   (%.1f MMAC: %.2f / %.2f GMAC/s)\n",
              "total", total[0], total[1], total[0] / total[1], total_macs / 1e6,
              total_macs / total[0] / 1e6, total_macs / total[1] / 1e6);
}

}  // namespace
}  // namespace parallax::perception

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  parallax::perception::print_layer_table();
  return 0;
}
