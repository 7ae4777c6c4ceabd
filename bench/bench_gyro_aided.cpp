// Cost per sample of the gyro-aided calibration (estimators/motion/): one fluxgate of a hand-held
// tumble (30 deg/s rms, MAGYC's 10 Hz, fluxgate noise 10 nT, a gyro of 1 deg/h bias and 0.1
// deg/sqrt(h)), n samples from 10^3 to 10^6; items are samples, so the rate is samples per second
// and the fitted complexity says whether the cost is linear.
#include <benchmark/benchmark.h>

#include <map>

#include "estimators/inputs.hpp"
#include "estimators/motion/gyro_aided.hpp"
#include "estimators/motion/gyro_offsets.hpp"
#include "sim/generator.hpp"

namespace {

using namespace mgtcal;

constexpr double kSamplesPerSecond = 10.0;

/// Sensor 1's data of a tumble of n samples (simulated once per n).
const IntrinsicData& tumble(std::int64_t n) {
  static std::map<std::int64_t, IntrinsicData> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  sim::SimConfig c;
  sim::MotionPlan m;
  m.kind = sim::TumbleMotion{};
  m.sample_rate_Hz = kSamplesPerSecond;
  m.duration_s = static_cast<double>(n) / kSamplesPerSecond;
  sim::ExperimentPlan plan;
  plan.motion = m;
  c.experiments = {plan};
  c.fluxgates.noise_nT = sim::Spread::fixed(10.0);
  c.ins.rate_Hz = kSamplesPerSecond;
  c.ins.gyro.bias_deg_per_h = sim::Spread::fixed(1.0);
  c.ins.gyro.noise_deg_per_sqrt_h = sim::Spread::fixed(0.1);
  const Dataset d = sim::TrialGenerator(c).generate(sim::StreamId{1, 0, 0});
  return cache.emplace(n, intrinsic_data(d.experiments.front(), 0)).first->second;
}

template <class Options>
void fit(benchmark::State& state, IntrinsicResult (*estimate)(const IntrinsicData&, const Options&)) {
  const IntrinsicData& data = tumble(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(estimate(data, Options{}));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetComplexityN(state.range(0));
}

void BM_Motion_GyroAided(benchmark::State& state) { fit(state, &gyro_aided::estimate); }
void BM_Motion_GyroOffsets(benchmark::State& state) { fit(state, &gyro_offsets::estimate); }

BENCHMARK(BM_Motion_GyroAided)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_Motion_GyroOffsets)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
