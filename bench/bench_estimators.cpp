// Time per solve of every estimator with every solver, on the same seeded inputs, against the
// number of poses (the paper's count is one of the arguments). Only estimate() is timed: the
// inputs are simulated once per stage and pose count, before the timed loop.
#include <benchmark/benchmark.h>

#include <map>
#include <utility>

#include "bench/problems.hpp"
#include "bench/suites.hpp"

namespace mgtcal::bench {
namespace {

/// Inputs by stage and pose count, simulated on first use. Benchmarks run one at a time on the
/// main thread, so the cache needs no lock.
const StageInputs& cached_inputs(Stage stage, std::size_t poses) {
  static std::map<std::pair<Stage, std::size_t>, StageInputs> cache;
  const auto key = std::make_pair(stage, poses);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, scaled_inputs(stage, poses)).first;
  return it->second;
}

/// The counters say what was timed: a solve that fails early is cheap, not fast.
void time_solve(benchmark::State& state, const Candidate& candidate) {
  const StageInputs& inputs = cached_inputs(candidate.stage, static_cast<std::size_t>(state.range(0)));
  SolveSummary summary;
  for (auto _ : state) {
    summary = candidate.solve(inputs);
    benchmark::DoNotOptimize(summary);
  }
  state.SetComplexityN(state.range(0));
  state.SetLabel(to_string(summary.status));
  state.counters["usable"] = summary.usable() ? 1.0 : 0.0;
  state.counters["solver_iterations"] = summary.iterations;
  state.counters["final_cost"] = summary.final_cost;
}

}  // namespace

void register_estimator_benchmarks() {
  for (const Candidate& candidate : all_candidates()) {
    auto* family = benchmark::RegisterBenchmark(candidate.benchmark_name().c_str(), time_solve, candidate);
    family->ArgName("poses")->Unit(benchmark::kMicrosecond)->Complexity(benchmark::oN);
    for (std::size_t poses : pose_counts(candidate)) family->Arg(static_cast<std::int64_t>(poses));
  }
}

}  // namespace mgtcal::bench
