#pragma once
// The problems that the benchmarks time and the accuracy tool scores, and the estimator-solver
// combinations they compare.
//
// A problem is one simulated trial of the paper's default SimConfig (noise on) reduced to what
// one stage's estimators consume (estimators/inputs.hpp), the upstream stages corrected with the
// trial's TRUE calibration, so that every estimator of a stage sees the same, correctly
// prepared data. Trials are seeded (kSeed, stream 0, trial t): a problem depends only on t and
// its pose plan.
//
// The pose count of a stage is changed by the paper's plan with another table step (the same
// axes, mounting tilt and table errors), so that the paper-sized problem is one point of each
// scaling curve: stage 1 on 3 axes (12 to 3600 poses, the paper's 36), stage 2 on 3 axes
// (6 to 3600, the paper's 72), stage 3 on the paper's 2 sweeps (6 to 3600, the paper's 72).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "estimators/inputs.hpp"
#include "estimators/result.hpp"
#include "sim/generator.hpp"
#include "sim/plans.hpp"

namespace mgtcal::bench {

/// Master seed of every benchmark and accuracy problem.
constexpr std::uint32_t kSeed = 20250705;

enum class Stage { Intrinsic, InterSensor, Ins };
/// "Stage1", "Stage2", "Stage3", as in the benchmark names.
std::string to_string(Stage stage);

/// What the estimators of each stage consume. A stage whose experiment was not simulated is empty.
struct StageInputs {
  IntrinsicData intrinsic;       ///< sensor 1 (index 0)
  InterSensorData inter_sensor;  ///< sensor 2 (index 1) against sensor 1, true intrinsic calibration applied
  IntegratedData integrated;     ///< the same pair, sensor 2 raw
  InsData ins;                   ///< true stages 1 and 2 applied; B_nav_nT: the trial's background field
};

/// The default SimConfig's generator, made once (immutable, so shareable between threads).
const sim::TrialGenerator& paper_generator();
/// The random stream of problem `trial`: (kSeed, stream 0, trial).
sim::StreamId problem_stream(std::uint64_t trial);

/// The inputs of every stage from a simulated dataset (which must carry its truth).
StageInputs stage_inputs(const Dataset& dataset);
/// Trial `trial` of the default SimConfig: the paper's experiments.
StageInputs paper_inputs(std::uint64_t trial);
/// Trial `trial` of the default SimConfig with `stage`'s experiment planned with `poses` poses;
/// with the paper's count it is paper_inputs(trial).
StageInputs scaled_inputs(Stage stage, std::size_t poses, std::uint64_t trial = 0);

/// The paper's plan of a stage's experiment with the table step that gives `poses` poses.
/// Throws std::invalid_argument if `poses` is not a whole number of poses per sweep.
sim::ExperimentPlan plan_with_poses(Stage stage, std::size_t poses);
/// Poses of the paper's plan: 36, 72, 72.
std::size_t paper_poses(Stage stage);
/// Single-axis sweeps of the paper's plan, kept at every pose count: 3, 3, 2.
std::size_t sweep_count(Stage stage);
/// The stages in order.
constexpr Stage kStages[] = {Stage::Intrinsic, Stage::InterSensor, Stage::Ins};

/// One estimator with one solver, run on a stage's inputs.
struct Candidate {
  Stage stage;
  std::string estimator;  ///< registry name
  std::string solver;     ///< backend name (SolverOptions), empty for a closed form
  std::function<SolveSummary(const StageInputs&)> solve;
  /// BM_<Stage>_<estimator>[_<solver>].
  std::string benchmark_name() const;
};

/// The pose counts of `candidate`'s scaling benchmarks, ascending, 36 and the paper's count among
/// them: up to 3600, or up to 1080 for a derivative-free solver (which would take seconds a solve
/// beyond).
std::vector<std::size_t> pose_counts(const Candidate& candidate);

/// The backend names, the default (ceres::TinySolver) first, then ceres::Solver (the paper's LM as the first suite ran it).
const std::vector<std::string>& solver_names();
/// Every registered estimator of every stage; the iterative ones once per solver.
std::vector<Candidate> all_candidates();
/// `estimator` of `stage` with `solver` (empty: the estimator's default). Throws
/// std::invalid_argument for an unknown name or a solver the estimator does not take.
Candidate make_candidate(Stage stage, const std::string& estimator, const std::string& solver = {});

}  // namespace mgtcal::bench
