// Simulator throughput: one paper-sized trial (36 + 72 + 72 calibration poses and 60
// validation poses, four fluxgates) and one dipole field evaluation.
#include <benchmark/benchmark.h>

#include "sim/generator.hpp"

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
