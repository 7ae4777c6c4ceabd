// Simulator throughput: one paper-sized trial (36 + 72 + 72 calibration poses and 60
// validation poses, four fluxgates), the floor of such a trial while its data stay the same, and
// one dipole field evaluation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sim/generator.hpp"
#include "sim/random.hpp"

namespace {

using mgtcal::Vec3;
using mgtcal::sim::Dipole;

void BM_Sim_GenerateTrial(benchmark::State& state) {
  const mgtcal::sim::TrialGenerator generator{mgtcal::sim::SimConfig{}};
  std::uint64_t trial = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(generator.generate(mgtcal::sim::StreamId{1, 0, trial++}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Sim_GenerateTrial)->Unit(benchmark::kMicrosecond);

/// The least a paper-sized trial can cost while its data stay bit for bit the same: only the
/// random draws and libm calls whose results the readings are (sim/generator.cpp). Per pose, the
/// generator's normals (3 per fluxgate, 3 for the INS attitude, 1 for the scalar reading) in
/// Box-Muller pairs, a log and a sincos each; the reported attitude from the pose (an asin and
/// two atan2), its rotation (three sines and cosines) and the diurnal variation (three sines).
/// The draws that realise the poses and all the arithmetic are left out: a lower bound.
void BM_Sim_DataFloor(benchmark::State& state) {
  const mgtcal::sim::SimConfig config;
  std::size_t poses = 0;
  for (const auto& plan : config.experiments) poses += plan.pose_count();
  std::vector<double> z(3 * config.geometry.sensor_count() + 4);
  std::uint64_t trial = 0;
  for (auto _ : state) {
    mgtcal::sim::RandomStream rng(mgtcal::sim::StreamId{1, 0, trial++}, 1);
    double sum = 0.0;
    for (std::size_t p = 0; p < poses; ++p) {
      rng.fill_normal(z.data(), z.size());
      const double a = 1e-3 * z[0];  // an angle from the draws, so that no call can be hoisted
      sum += std::asin(a) + std::atan2(a, 1.0) + std::atan2(1.0, a);
      for (int k = 0; k < 3; ++k) sum += std::sin(a + k) * std::cos(a + k) + std::sin(2.0 * a + k);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Sim_DataFloor)->Unit(benchmark::kMicrosecond);

void BM_Sim_DipoleField(benchmark::State& state) {
  const Dipole dipole{Vec3(30.0, 0.0, -1.0), Vec3(0.0, 20.0, -40.0)};
  Vec3 point(29.0, 0.5, 1.5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mgtcal::sim::dipole_field_nT(dipole, point));
    point.x() += 1e-9;  // a new point each time, so the call cannot be hoisted
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Sim_DipoleField);

}  // namespace
