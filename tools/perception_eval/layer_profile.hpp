// Where the int8 engine's time goes on the shipped model: each layer timed alone
// (Engine::run_layer, best of `reps` full passes, reference and optimised kernels), summed
// per operation kind ("conv 3x3/2", "maxpool", ...), reported as a split beside the
// engine-versus-libtorch latency; tests/bench/int8_engine_bench.cpp prints the per-layer
// table for a synthetic model.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"

namespace parallax::perception_eval {

struct OpTime {
  std::string op;  // op_name, plus kernel/stride for convolutions
  int layers = 0;
  double ref_ms = 0.0;
  double opt_ms = 0.0;
};

// `engine` is initialised on `model`; `input` is one width×height grey frame.
std::vector<OpTime> time_by_op(perception::Engine& engine, const perception::Model& model,
                               std::span<const std::uint8_t> input, int width, int height,
                               int reps);

}  // namespace parallax::perception_eval
