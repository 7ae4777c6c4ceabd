// mgtcal_solver_accuracy: accuracy beside speed. For each objective that several solvers can
// minimise, every solver runs from the estimator's own start on the same seeded paper-sized
// problems; per problem its final cost is compared with the lowest any of them reached.
//
//   stage1_ml           ml's objective 1/2 sum (|Q (Bm - h)| - F)^2 (nT^2), from the ellipsoid fit
//   stage2_objective17  paper_lm's objective (17) (nT^2), from zero angles; kabsch is its closed form
//   stage3_objective34  plane_normal's objective (34) (nT^2), from zero angles
//
// Usage: mgtcal_solver_accuracy [--problems N] [--out FILE]. Writes JSON (to stdout without --out).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>
#include "estimators/solver/least_squares.hpp"

#include "bench/problems.hpp"

namespace mgtcal::bench {
namespace {

using nlohmann::json;

/// A final cost this far above the best (relative) is another stopping point, not the same
/// minimum: every solver is asked for a relative cost decrease of 1e-14 (SolverOptions), and the
/// spread of a well-converged minimum between solvers is of that order.
constexpr double kOffMinimum = 1e-6;

struct Objective {
  const char* name;
  const char* description;
  std::vector<Candidate> candidates;
};

std::vector<Candidate> with_every_solver(Stage stage, const std::string& estimator) {
  std::vector<Candidate> out;
  for (const auto& solver : solver_names()) out.push_back(make_candidate(stage, estimator, solver));
  return out;
}

std::vector<Objective> objectives() {
  std::vector<Objective> out = {
      {"stage1_ml", "ml: 1/2 sum (|Q (Bm - h)| - F)^2, nT^2; start: the ellipsoid fit",
       with_every_solver(Stage::Intrinsic, "ml")},
      {"stage2_objective17", "paper_lm: objective (17), 1/N sum ||R B_v - B_1||^2, nT^2; start: zero angles",
       with_every_solver(Stage::InterSensor, "paper_lm")},
      {"stage3_objective34", "plane_normal: objective (34), nT^2; start: zero angles",
       with_every_solver(Stage::Ins, "plane_normal")},
  };
  out[1].candidates.push_back(make_candidate(Stage::InterSensor, "kabsch"));
  return out;
}

struct Run {
  SolveSummary summary;
  double time_s = 0.0;
};

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

json distribution(const std::vector<double>& values) {
  if (values.empty()) return json{{"count", 0}};
  double sum = 0.0;
  for (double v : values) sum += v;
  return {{"count", values.size()},
          {"median", quantile(values, 0.5)},
          {"p90", quantile(values, 0.9)},
          {"max", quantile(values, 1.0)},
          {"mean", sum / static_cast<double>(values.size())}};
}

std::string iterations_meaning(const Candidate& candidate) {
  if (candidate.solver.empty()) return "none (closed form)";
  if (candidate.solver.rfind("nlopt", 0) == 0) return "cost evaluations (NLopt reports no iteration count)";
  return "Levenberg-Marquardt iterations";
}

/// The summary of one solver over all problems; runs[p] is its run on problem p.
json score(const Candidate& candidate, const std::vector<Run>& runs, const std::vector<double>& best_cost) {
  std::vector<double> excess, iterations, time_us;
  std::map<std::string, int> statuses;
  int failures = 0, off_minimum = 0;
  json per_problem = json::array();
  for (std::size_t p = 0; p < runs.size(); ++p) {
    const SolveSummary& s = runs[p].summary;
    ++statuses[to_string(s.status)];
    if (!s.usable()) ++failures;
    const double e = s.final_cost / best_cost[p] - 1.0;
    if (std::isfinite(e)) {
      excess.push_back(e);
      if (e > kOffMinimum) ++off_minimum;
    } else {
      ++off_minimum;
    }
    iterations.push_back(s.iterations);
    time_us.push_back(1e6 * runs[p].time_s);
    per_problem.push_back({{"final_cost", std::isfinite(s.final_cost) ? json(s.final_cost) : json()},
                           {"iterations", s.iterations},
                           {"status", to_string(s.status)}});
  }
  return {{"estimator", candidate.estimator},
          {"solver", candidate.solver.empty() ? "closed_form" : candidate.solver},
          {"benchmark", candidate.benchmark_name()},
          {"relative_excess_cost", distribution(excess)},
          {"off_minimum", off_minimum},
          {"failures", failures},
          {"statuses", statuses},
          {"iterations", distribution(iterations)},
          {"iterations_are", iterations_meaning(candidate)},
          {"time_us", distribution(time_us)},
          {"per_problem", per_problem}};
}

json evaluate(const Objective& objective, const std::vector<StageInputs>& problems) {
  std::vector<std::vector<Run>> runs(objective.candidates.size());
  std::vector<double> best_cost(problems.size(), HUGE_VAL);
  for (std::size_t c = 0; c < objective.candidates.size(); ++c) {
    for (std::size_t p = 0; p < problems.size(); ++p) {
      const auto start = std::chrono::steady_clock::now();
      Run run{objective.candidates[c].solve(problems[p])};
      run.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (std::isfinite(run.summary.final_cost)) best_cost[p] = std::min(best_cost[p], run.summary.final_cost);
      runs[c].push_back(std::move(run));
    }
  }
  json solvers = json::array();
  for (std::size_t c = 0; c < objective.candidates.size(); ++c) {
    solvers.push_back(score(objective.candidates[c], runs[c], best_cost));
  }
  return {{"objective", objective.name}, {"description", objective.description}, {"solvers", solvers}};
}

}  // namespace
}  // namespace mgtcal::bench

int main(int argc, char** argv) {
  mgtcal::quiet_solver_logging(argv[0]);
  using namespace mgtcal::bench;
  CLI::App app{"Final cost, iterations and failures of every solver on the shared objectives"};
  int problem_count = 50;
  std::string out_file;
  app.add_option("--problems", problem_count, "seeded paper-sized problems per objective")->check(CLI::PositiveNumber);
  app.add_option("--out", out_file, "JSON output file (default: stdout)");
  CLI11_PARSE(app, argc, argv);

  std::vector<StageInputs> problems;
  for (int t = 0; t < problem_count; ++t) problems.push_back(paper_inputs(static_cast<std::uint64_t>(t)));
  nlohmann::json report = {
      {"problems", problem_count},
      {"seed", kSeed},
      {"off_minimum_threshold", kOffMinimum},
      {"relative_excess_cost_is", "final_cost / lowest final cost of any solver on the problem - 1"},
      {"objectives", nlohmann::json::array()}};
  for (const auto& objective : objectives()) report["objectives"].push_back(evaluate(objective, problems));

  if (out_file.empty()) {
    std::cout << report.dump(2) << '\n';
    return 0;
  }
  std::ofstream out(out_file);
  out << report.dump(2) << '\n';
  if (!out) {
    std::cerr << "cannot write " << out_file << '\n';
    return 1;
  }
  return 0;
}
