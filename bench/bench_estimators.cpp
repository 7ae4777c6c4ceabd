// Time per solve of every estimator with every solver, on the same seeded inputs, against the
// number of poses (the paper's count is one of the arguments). Only estimate() is timed: the
// inputs are simulated once per stage and pose count, before the timed loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "bench/problems.hpp"
#include "bench/suites.hpp"

namespace mgtcal::bench {
namespace {

/// Seeded problems (trials 0 to kProblemsPerCount - 1) of each pose count, solved in turn: an
/// iterative solver's iteration count differs from one problem to the next (4 to 18 for
/// paper_lm), and one problem per count would make the time-against-poses line follow that draw
/// rather than the cost per pose.
constexpr std::uint64_t kProblemsPerCount = 8;

/// Inputs by stage and pose count, simulated on first use. Benchmarks run one at a time on the
/// main thread, so the cache needs no lock.
const std::vector<StageInputs>& cached_inputs(Stage stage, std::size_t poses) {
  static std::map<std::pair<Stage, std::size_t>, std::vector<StageInputs>> cache;
  const auto key = std::make_pair(stage, poses);
  auto it = cache.find(key);
  if (it == cache.end()) {
    std::vector<StageInputs> problems;
    for (std::uint64_t trial = 0; trial < kProblemsPerCount; ++trial)
      problems.push_back(scaled_inputs(stage, poses, trial));
    it = cache.emplace(key, std::move(problems)).first;
  }
  return it->second;
}

/// The counters say what was timed, averaged over the solves: a solve that fails early is cheap,
/// not fast. The label is the status of the last solve.
void time_solve(benchmark::State& state, const Candidate& candidate) {
  const std::vector<StageInputs>& problems = cached_inputs(candidate.stage, static_cast<std::size_t>(state.range(0)));
  SolveSummary summary;
  std::size_t next = 0;
  double usable = 0.0, iterations = 0.0;
  for (auto _ : state) {
    summary = candidate.solve(problems[next]);
    benchmark::DoNotOptimize(summary);
    next = (next + 1) % problems.size();
    usable += summary.usable() ? 1.0 : 0.0;
    iterations += summary.iterations;
  }
  state.SetComplexityN(state.range(0));
  state.SetLabel(to_string(summary.status));
  state.counters["usable"] = benchmark::Counter(usable, benchmark::Counter::kAvgIterations);
  state.counters["solver_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["problems"] =
      static_cast<double>(std::min(problems.size(), static_cast<std::size_t>(state.iterations())));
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
