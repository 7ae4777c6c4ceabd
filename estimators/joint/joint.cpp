#include "estimators/joint/joint.hpp"

#include <chrono>
#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

namespace mgtcal::joint {

namespace {

using FluxgateCost = ceres::AutoDiffCostFunction<FluxgateResidual, 3, 4, 6, 3, 3, 3, 2>;
using ReferenceCost = ceres::AutoDiffCostFunction<ReferenceResidual, 4, 4>;

SolveSummary failure(Status status, std::string reason) {
  SolveSummary s;
  s.status = status;
  s.reason = std::move(reason);
  return s;
}

/// "" if every sample has a finite reading of every sensor and a finite attitude.
std::string check_data(const Data& data) {
  if (data.sensors < 2) return "the joint model needs at least two sensors";
  if (data.start.sensor_count() != data.sensors || data.start.R_array_sensor.size() != data.sensors)
    return "the start calibration has " + std::to_string(data.start.sensor_count()) + " sensors, the data " +
           std::to_string(data.sensors);
  if (data.experiments.empty()) return "no calibration experiment";
  for (const Experiment* e : data.experiments) {
    for (const Sample& s : e->samples) {
      if (s.raw_nT.size() != data.sensors) return "experiment '" + e->name + "' has a sample with a wrong sensor count";
      for (const Vec3& r : s.raw_nT) {
        if (!r.allFinite()) return "experiment '" + e->name + "' has a non-finite reading";
      }
      if (!std::isfinite(s.ins_deg.roll_deg + s.ins_deg.pitch_deg + s.ins_deg.yaw_deg))
        return "experiment '" + e->name + "' has a non-finite attitude";
      if (std::isinf(s.scalar_nT)) return "experiment '" + e->name + "' has an infinite scalar reading";
    }
  }
  return {};
}

std::size_t sample_count(const Data& data) {
  std::size_t n = 0;
  for (const Experiment* e : data.experiments) n += e->samples.size();
  return n;
}

double calibration_norm(const Point& p, const Layout& layout) {
  return Eigen::Map<const Eigen::VectorXd>(p.global.data(), layout.calibration_size()).norm();
}

double total_norm(const Point& p) {
  double ss =
      Eigen::Map<const Eigen::VectorXd>(p.global.data(), static_cast<Eigen::Index>(p.global.size())).squaredNorm();
  for (const auto& s : p.samples) ss += Eigen::Map<const Eigen::Vector4d>(s.data()).squaredNorm();
  return std::sqrt(ss);
}

ceres::LinearSolverType linear_solver(const std::string& name) {
  if (name == "sparse_schur") return ceres::SPARSE_SCHUR;
  if (name == "iterative_schur") return ceres::ITERATIVE_SCHUR;
  return ceres::DENSE_SCHUR;
}

/// Builds the Ceres problem over `point`'s storage: per-sample blocks in elimination group 0.
void build(const Problem& problem, Point* point, std::array<double, 3>* zero_rotation, ceres::Problem* ceres_problem,
           ceres::ParameterBlockOrdering* ordering) {
  const Layout& L = problem.layout;
  double* x = point->global.data();
  std::size_t i = 0;
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) {
    const std::array<Vec3, 2> tangent = tangent_basis(problem.direction0[e]);
    for (const Sample& s : problem.experiments[e]->samples) {
      double* sample = point->samples[i++].data();
      const Vec3 reported(deg_to_rad(s.ins_deg.roll_deg), deg_to_rad(s.ins_deg.pitch_deg),
                          deg_to_rad(s.ins_deg.yaw_deg));
      for (std::size_t v = 0; v < L.sensors; ++v) {
        auto* cost = new FluxgateCost(new FluxgateResidual{s.raw_nT[v], reported, problem.base.R_array_sensor[v],
                                                           problem.base.R_ins_array, problem.direction0[e], tangent,
                                                           1.0 / problem.noise.fluxgate_nT[v]});
        double* q = x + L.intrinsic(v);
        double* d_sensor = v == 0 ? zero_rotation->data() : x + L.inter_sensor(v);
        ceres_problem->AddResidualBlock(cost, nullptr, {sample, q, q + 6, d_sensor, x + L.ins(), x + L.direction(e)});
      }
      const Vec3 attitude_weight = problem.noise.attitude_rad.cwiseInverse();
      ceres_problem->AddResidualBlock(
          new ReferenceCost(new ReferenceResidual{s.scalar_nT, 1.0 / problem.noise.scalar_nT, attitude_weight}),
          nullptr, sample);
      ordering->AddElementToGroup(sample, 0);
    }
  }
  ceres_problem->SetParameterBlockConstant(zero_rotation->data());
  for (std::size_t v = 0; v < L.sensors; ++v) {
    ordering->AddElementToGroup(x + L.intrinsic(v), 1);
    ordering->AddElementToGroup(x + L.intrinsic(v) + 6, 1);
    if (v > 0) ordering->AddElementToGroup(x + L.inter_sensor(v), 1);
  }
  ordering->AddElementToGroup(zero_rotation->data(), 1);
  ordering->AddElementToGroup(x + L.ins(), 1);
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) ordering->AddElementToGroup(x + L.direction(e), 1);
}

/// The same model re-based at the solution, so that the information is of left perturbations
/// there and of the directions' tangents at the fitted directions.
std::pair<Problem, Point> rebased(const Problem& problem, const Point& solution) {
  Problem at = problem;
  at.base = calibration_at(problem, solution);
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) {
    const std::array<Vec3, 2> t = tangent_basis(problem.direction0[e]);
    const double* ab = solution.global.data() + problem.layout.direction(e);
    at.direction0[e] = (problem.direction0[e] + ab[0] * t[0] + ab[1] * t[1]).normalized();
  }
  Point p = base_point(at);
  p.samples = solution.samples;
  return {at, p};
}

/// Converged: the quality checks of the answer (fit, conditioning) decide the final status.
/// `at` and `point`: the model re-based at the solution.
void judge(const Problem& at, const Point& point, std::size_t residuals, const Options& options,
           SolveSummary* summary) {
  double condition = kNaN;
  const auto covariance = invert_information(information(at, point), options.max_condition_number, &condition);
  summary->condition_number = condition;
  if (covariance) {
    const int n = at.layout.calibration_size();
    summary->covariance = covariance->topLeftCorner(n, n);
  }
  if (summary->status != Status::Converged) return;
  const double rms = std::sqrt(2.0 * summary->final_cost / static_cast<double>(residuals));
  if (!covariance) {
    summary->status = std::isfinite(condition) ? Status::IllConditioned : Status::Unobservable;
    summary->reason += std::isfinite(condition) ? "; the information's condition number " + std::to_string(condition) +
                                                      " exceeds max_condition_number"
                                                : "; the information is singular: a parameter is not constrained";
  } else if (!(rms <= options.max_rms_residual)) {
    summary->status = Status::NotConverged;
    summary->reason += "; the RMS whitened residual " + std::to_string(rms) +
                       " exceeds max_rms_residual: a wrong start or data the model does not fit";
  }
}

}  // namespace

std::string Options::validate() const {
  for (const double sd : {fluxgate_noise_nT, scalar_noise_nT, roll_noise_deg, pitch_noise_deg, yaw_noise_deg}) {
    if (!(sd > 0.0) || !std::isfinite(sd)) return "every noise level must be positive and finite";
  }
  if (linear_solver != "dense_schur" && linear_solver != "sparse_schur" && linear_solver != "iterative_schur")
    return "linear_solver must be dense_schur, sparse_schur or iterative_schur, not '" + linear_solver + "'";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(function_tolerance > 0.0) || !(parameter_tolerance > 0.0) || !(gradient_tolerance > 0.0))
    return "the tolerances must be positive";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (!(max_rms_residual > 0.0)) return "max_rms_residual must be positive";
  return {};
}

void Options::read(OptionReader& reader) {
  reader.read("fluxgate_noise_nT", &fluxgate_noise_nT);
  reader.read("scalar_noise_nT", &scalar_noise_nT);
  reader.read("roll_noise_deg", &roll_noise_deg);
  reader.read("pitch_noise_deg", &pitch_noise_deg);
  reader.read("yaw_noise_deg", &yaw_noise_deg);
  reader.read("linear_solver", &linear_solver);
  reader.read("max_iterations", &max_iterations);
  reader.read("function_tolerance", &function_tolerance);
  reader.read("parameter_tolerance", &parameter_tolerance);
  reader.read("gradient_tolerance", &gradient_tolerance);
  reader.read("max_condition_number", &max_condition_number);
  reader.read("max_rms_residual", &max_rms_residual);
}

Noise Options::noise(std::size_t sensors) const {
  return Noise{std::vector<double>(sensors, fluxgate_noise_nT), scalar_noise_nT,
               Vec3(deg_to_rad(roll_noise_deg), deg_to_rad(pitch_noise_deg), deg_to_rad(yaw_noise_deg))};
}

Data data(const Dataset& dataset, const Calibration& start) {
  Data d;
  for (const Experiment& e : dataset.experiments) {
    if (e.kind != ExperimentKind::Validation) d.experiments.push_back(&e);
  }
  d.sensors = dataset.geometry.sensor_count();
  d.start = start;
  return d;
}

std::vector<Vec3> start_directions(const std::vector<const Experiment*>& experiments, const Calibration& start) {
  std::vector<Vec3> out;
  for (const Experiment* e : experiments) {
    Vec3 sum = Vec3::Zero();
    for (const Sample& s : e->samples)
      sum += C_nav_ins_from_attitude(s.ins_deg) * start.R_ins_array * start.array_mean(s.raw_nT);
    out.push_back(sum.normalized());
  }
  return out;
}

Result estimate(const Data& data, const Options& options) {
  const auto clock_start = std::chrono::steady_clock::now();
  Result result;
  result.calibration = data.start;
  if (const std::string problem = options.validate(); !problem.empty()) {
    result.summary = failure(Status::BadInput, "invalid options: " + problem);
    return result;
  }
  if (const std::string problem = check_data(data); !problem.empty()) {
    result.summary = failure(Status::BadInput, problem);
    return result;
  }
  const std::size_t samples = sample_count(data);
  const Layout layout{data.sensors, data.experiments.size()};
  // Each sample brings 3 n + 4 residuals and 4 nuisance parameters.
  if (3 * data.sensors * samples < static_cast<std::size_t>(layout.size())) {
    result.summary = failure(Status::TooFewSamples,
                             std::to_string(samples) + " samples for " + std::to_string(layout.size()) + " parameters");
    return result;
  }
  Problem problem{layout, data.experiments, data.start, start_directions(data.experiments, data.start),
                  options.noise(data.sensors)};
  Point point = base_point(problem);
  std::array<double, 3> zero_rotation = {0.0, 0.0, 0.0};
  ceres::Problem ceres_problem;
  auto* ordering = new ceres::ParameterBlockOrdering;
  build(problem, &point, &zero_rotation, &ceres_problem, ordering);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = linear_solver(options.linear_solver);
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  // Ceres tests the step against the whole vector, which the samples' field magnitudes (5e4 nT
  // each) dominate; the option is relative to the calibration's own parameters.
  solver_options.parameter_tolerance =
      options.parameter_tolerance * calibration_norm(point, layout) / total_norm(point);
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.num_threads = 1;  // trials run in parallel; a solve stays on one thread
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &ceres_problem, &ceres_summary);

  SolveSummary& summary = result.summary;
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.reason = "ceres (" + options.linear_solver + "): " + ceres_summary.message;
  const bool converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.status = converged && std::isfinite(summary.final_cost) ? Status::Converged : Status::NotConverged;
  const auto [at, at_point] = rebased(problem, point);
  judge(at, at_point, static_cast<std::size_t>(ceres_summary.num_residuals), options, &summary);
  result.calibration = at.base;
  result.B_nav_direction = at.direction0;
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace mgtcal::joint
