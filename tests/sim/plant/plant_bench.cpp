// One simulated plant second: 1000 RK4 steps at 1 kHz in voltage mode with chassis
// inertia and encoder noise (the most expensive configuration). Budget: well under 1 ms.
#include <benchmark/benchmark.h>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"

namespace {

using parallax::sim::DiffDrivePlant;
using parallax::sim::InputMode;
using parallax::sim::PlantOptions;

void BM_PlantSecondVoltage(benchmark::State& state) {
  PlantOptions o;
  o.encoder_noise_ticks = 0.5;
  DiffDrivePlant plant(parallax::config::kDefaultRobot, o);
  plant.set_motor_voltage_v(6.0, 5.0);
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i)
      plant.step(1e-3);
    benchmark::DoNotOptimize(plant.state());
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_PlantSecondVoltage)->Unit(benchmark::kMicrosecond);

void BM_PlantSecondKinematic(benchmark::State& state) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  DiffDrivePlant plant(parallax::config::kDefaultRobot, o);
  plant.set_wheel_omega_rad_s(6.0, 5.0);
  for (auto _ : state) {
    plant.advance_s(1.0);
    benchmark::DoNotOptimize(plant.state());
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_PlantSecondKinematic)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
