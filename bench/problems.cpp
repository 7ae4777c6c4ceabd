#include "bench/problems.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <variant>

#include <nlohmann/json.hpp>

#include "estimators/options_reader.hpp"
#include "estimators/stage1/ellipsoid.hpp"
#include "estimators/stage1/ml.hpp"
#include "estimators/stage1/paper_ls.hpp"
#include "estimators/stage1/twostep.hpp"
#include "estimators/stage2/integrated.hpp"
#include "estimators/stage2/kabsch.hpp"
#include "estimators/stage2/paper_lm.hpp"
#include "estimators/stage3/dot_product.hpp"
#include "estimators/stage3/plane_normal.hpp"
#include "estimators/stage3/wahba.hpp"
#include "estimators/stage3/wahba_known_field.hpp"

namespace mgtcal::bench {
namespace {

ExperimentKind kind_of(Stage stage) {
  switch (stage) {
    case Stage::Intrinsic:
      return ExperimentKind::Intrinsic;
    case Stage::InterSensor:
      return ExperimentKind::InterSensor;
    case Stage::Ins:
      return ExperimentKind::InsAlignment;
  }
  return ExperimentKind::Intrinsic;
}

sim::ExperimentPlan paper_plan(Stage stage) {
  switch (stage) {
    case Stage::Intrinsic:
      return sim::paper_intrinsic_plan();
    case Stage::InterSensor:
      return sim::paper_inter_sensor_plan();
    case Stage::Ins:
      return sim::paper_ins_alignment_plan();
  }
  return sim::paper_intrinsic_plan();
}

/// Poses of a derivative-free solver's largest scaling problem: beyond it a solve takes seconds.
constexpr std::size_t kDerivativeFreeMaxPoses = 1080;

using Solve = std::function<SolveSummary(const StageInputs&)>;

/// The estimator's Options read from `settings` as a scenario file would give them, bound to
/// the stage input it consumes.
template <class Data, class Options, class Result>
Solve bind_options(Result (*estimate)(const Data&, const Options&), const Data StageInputs::*input,
                   const nlohmann::json& settings, const std::string& name) {
  const Options options = options_from_json<Options>(settings, name);
  return [estimate, input, options](const StageInputs& inputs) { return estimate(inputs.*input, options).summary; };
}

struct Entry {
  Stage stage;
  bool iterative;  ///< takes the "solver" setting
  std::function<Solve(const nlohmann::json&, const std::string&)> make;
};

template <class Data, class Options, class Result>
Entry entry(Stage stage, bool iterative, Result (*estimate)(const Data&, const Options&),
            const Data StageInputs::*input) {
  return {stage, iterative, [estimate, input](const nlohmann::json& settings, const std::string& name) {
            return bind_options(estimate, input, settings, name);
          }};
}

/// The registry's estimators (estimators/registry.cpp) without its preset solver variants,
/// called directly so that only estimate() runs: the registry's stage-2 entries also extract
/// their input from the experiment.
const std::map<std::string, Entry>& table() {
  static const std::map<std::string, Entry> entries = {
      {"paper_ls", entry(Stage::Intrinsic, false, &paper_ls::estimate, &StageInputs::intrinsic)},
      {"ellipsoid", entry(Stage::Intrinsic, false, &ellipsoid::estimate, &StageInputs::intrinsic)},
      {"ml", entry(Stage::Intrinsic, true, &ml::estimate, &StageInputs::intrinsic)},
      {"twostep", entry(Stage::Intrinsic, true, &twostep::estimate, &StageInputs::intrinsic)},
      {"paper_lm", entry(Stage::InterSensor, true, &paper_lm::estimate, &StageInputs::inter_sensor)},
      {"kabsch", entry(Stage::InterSensor, false, &kabsch::estimate, &StageInputs::inter_sensor)},
      {"integrated", entry(Stage::InterSensor, true, &integrated::estimate, &StageInputs::integrated)},
      {"plane_normal", entry(Stage::Ins, true, &plane_normal::estimate, &StageInputs::ins)},
      {"dot_product", entry(Stage::Ins, true, &dot_product::estimate, &StageInputs::ins)},
      {"wahba", entry(Stage::Ins, true, &wahba::estimate, &StageInputs::ins)},
      {"wahba_known_field", entry(Stage::Ins, false, &wahba_known_field::estimate, &StageInputs::ins)},
  };
  return entries;
}

}  // namespace

std::string to_string(Stage stage) {
  switch (stage) {
    case Stage::Intrinsic:
      return "Stage1";
    case Stage::InterSensor:
      return "Stage2";
    case Stage::Ins:
      return "Stage3";
  }
  return "Stage?";
}

const sim::TrialGenerator& paper_generator() {
  static const sim::TrialGenerator generator{sim::SimConfig{}};
  return generator;
}

sim::StreamId problem_stream(std::uint64_t trial) { return sim::StreamId{kSeed, 0, trial}; }

StageInputs stage_inputs(const Dataset& dataset) {
  const Calibration& truth = dataset.truth.value().calibration;
  StageInputs inputs;
  if (const Experiment* e = dataset.find(ExperimentKind::Intrinsic)) inputs.intrinsic = intrinsic_data(*e, 0);
  if (const Experiment* e = dataset.find(ExperimentKind::InterSensor)) {
    inputs.inter_sensor = inter_sensor_data(*e, truth, 1);
    inputs.integrated = integrated_data(*e, truth, 1);
  }
  if (const Experiment* e = dataset.find(ExperimentKind::InsAlignment)) {
    inputs.ins = ins_data(*e, truth);
    inputs.ins.B_nav_nT = dataset.truth->B_nav_background_nT;
  }
  return inputs;
}

StageInputs paper_inputs(std::uint64_t trial) {
  return stage_inputs(paper_generator().generate(problem_stream(trial)));
}

StageInputs scaled_inputs(Stage stage, std::size_t poses, std::uint64_t trial) {
  sim::SimConfig config;
  for (auto& plan : config.experiments) {
    if (plan.kind == kind_of(stage)) plan = plan_with_poses(stage, poses);
  }
  return stage_inputs(sim::TrialGenerator(config).generate(problem_stream(trial)));
}

sim::ExperimentPlan plan_with_poses(Stage stage, std::size_t poses) {
  sim::ExperimentPlan plan = paper_plan(stage);
  auto& sweeps = std::get<sim::SweepPlan>(plan.poses);
  const std::size_t axes = sweeps.axes.size();
  if (poses == 0 || poses % axes != 0) {
    throw std::invalid_argument(to_string(stage) + ": " + std::to_string(poses) +
                                " poses are not a whole number of poses on each of " + std::to_string(axes) +
                                " sweeps");
  }
  sweeps.step_deg = 360.0 / static_cast<double>(poses / axes);
  if (const sim::Validation problem = plan.validate()) throw std::invalid_argument(problem->message);
  return plan;
}

std::vector<std::size_t> pose_counts(const Candidate& candidate) {
  std::vector<std::size_t> counts = candidate.stage == Stage::Intrinsic
                                        ? std::vector<std::size_t>{12, 24, 36, 72, 144, 360, 720, 1080, 1800, 3600}
                                        : std::vector<std::size_t>{6, 12, 24, 36, 72, 144, 360, 720, 1080, 1800, 3600};
  const bool derivative_free = candidate.solver == "nlopt_sbplx" || candidate.solver == "nlopt_neldermead";
  if (derivative_free) {
    counts.erase(std::upper_bound(counts.begin(), counts.end(), kDerivativeFreeMaxPoses), counts.end());
  }
  return counts;
}

std::size_t paper_poses(Stage stage) { return paper_plan(stage).pose_count(); }

std::size_t sweep_count(Stage stage) { return std::get<sim::SweepPlan>(paper_plan(stage).poses).axes.size(); }

std::string Candidate::benchmark_name() const {
  return "BM_" + to_string(stage) + "_" + estimator + (solver.empty() ? "" : "_" + solver);
}

const std::vector<std::string>& solver_names() {
  static const std::vector<std::string> names = {"ceres_tiny",       "ceres",      "ceres_analytic", "nlopt_sbplx",
                                                 "nlopt_neldermead", "nlopt_lbfgs"};
  return names;
}

Candidate make_candidate(Stage stage, const std::string& estimator, const std::string& solver) {
  const auto it = table().find(estimator);
  if (it == table().end() || it->second.stage != stage) {
    throw std::invalid_argument("no " + to_string(stage) + " estimator '" + estimator + "'");
  }
  const Entry& e = it->second;
  if (!solver.empty() && !e.iterative) throw std::invalid_argument(estimator + " is a closed form: it takes no solver");
  const nlohmann::json settings = solver.empty() ? nlohmann::json() : nlohmann::json{{"solver", solver}};
  return {stage, estimator, solver, e.make(settings, estimator)};
}

std::vector<Candidate> all_candidates() {
  std::vector<Candidate> out;
  for (Stage stage : kStages) {
    for (const auto& [name, e] : table()) {
      if (e.stage != stage) continue;
      if (!e.iterative) {
        out.push_back(make_candidate(stage, name));
        continue;
      }
      for (const auto& solver : solver_names()) out.push_back(make_candidate(stage, name, solver));
    }
  }
  return out;
}

}  // namespace mgtcal::bench
