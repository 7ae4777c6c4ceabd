// Simulator cost per sample of a moving experiment (sim/trajectory.hpp, sim/timing.hpp): one
// experiment of n rows at 100 Hz with every timing effect on (INS latency and records at 100 Hz,
// fluxgate skews, a low-pass, a noisy walking gyro), for n from 10^3 to 10^6; items are rows, so
// the reported rate is rows per second, and the fitted complexity says whether it is linear.
#include <benchmark/benchmark.h>

#include "sim/generator.hpp"

namespace {

using namespace mgtcal::sim;

constexpr double kRowsPerSecond = 100.0;

SimConfig moving_config(MotionKind kind, double rows) {
  SimConfig c;
  MotionPlan m;
  m.kind = kind;
  m.sample_rate_Hz = kRowsPerSecond;
  m.duration_s = rows / kRowsPerSecond;
  // Manoeuvres last as long as their periods say: stretch the periods to the rows asked for.
  if (auto* manoeuvres = std::get_if<ManoeuvreMotion>(&m.kind)) {
    const double scale = m.duration_s / manoeuvres->duration_s();
    manoeuvres->roll_period_s *= scale;
    manoeuvres->pitch_period_s *= scale;
    manoeuvres->yaw_period_s *= scale;
    manoeuvres->turn_s *= scale;
  }
  ExperimentPlan plan;
  plan.kind = mgtcal::ExperimentKind::Validation;
  plan.name = "moving";
  plan.motion = m;
  c.experiments = {plan};
  c.fluxgates.skew_s = Spread::uniform(0.0, 1e-3);
  c.fluxgates.bandwidth_Hz = 50.0;
  c.ins.latency_s = Spread::fixed(0.005);
  c.ins.gyro.bias_deg_per_h = Spread::normal(0.0, 10.0);
  c.ins.gyro.noise_deg_per_sqrt_h = Spread::fixed(0.1);
  c.ins.gyro.bias_walk_deg_per_h_per_sqrt_h = Spread::fixed(0.5);
  return c;
}

void moving_trial(benchmark::State& state, MotionKind kind) {
  const TrialGenerator generator(moving_config(kind, static_cast<double>(state.range(0))));
  std::uint64_t trial = 0;
  for (auto _ : state) benchmark::DoNotOptimize(generator.generate(StreamId{1, 0, trial++}));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetComplexityN(state.range(0));
}

void BM_Sim_MovingContinuous(benchmark::State& state) { moving_trial(state, ContinuousMotion{}); }
void BM_Sim_MovingTumble(benchmark::State& state) { moving_trial(state, TumbleMotion{}); }
void BM_Sim_MovingManoeuvres(benchmark::State& state) { moving_trial(state, ManoeuvreMotion{}); }

BENCHMARK(BM_Sim_MovingContinuous)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_Sim_MovingTumble)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_Sim_MovingManoeuvres)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
