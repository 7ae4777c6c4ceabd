#include "estimators/solver/least_squares.hpp"

#include "estimators/solver/tall_svd.hpp"

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <Eigen/QR>

#include <glog/logging.h>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>

namespace mgtcal {

std::string to_string(Backend backend) {
  switch (backend) {
    case Backend::CeresTiny:
      return "ceres_tiny";
    case Backend::CeresAutoDiff:
      return "ceres";
    case Backend::CeresAnalytic:
      return "ceres_analytic";
    case Backend::NloptSubplex:
      return "nlopt_sbplx";
    case Backend::NloptNelderMead:
      return "nlopt_neldermead";
    case Backend::NloptLbfgs:
      return "nlopt_lbfgs";
  }
  return "unknown";
}

Backend backend_from_string(const std::string& text) {
  for (auto b : {Backend::CeresTiny, Backend::CeresAutoDiff, Backend::CeresAnalytic, Backend::NloptSubplex,
                 Backend::NloptNelderMead, Backend::NloptLbfgs}) {
    if (to_string(b) == text) return b;
  }
  throw std::invalid_argument(
      "unknown solver '" + text +
      "' (expected ceres_tiny, ceres, ceres_analytic, nlopt_sbplx, nlopt_neldermead or nlopt_lbfgs)");
}

std::string SolverOptions::validate() const {
  if (max_iterations < 1) return "solver.max_iterations must be at least 1";
  if (max_evaluations < 1) return "solver.max_evaluations must be at least 1";
  if (!(function_tolerance > 0.0)) return "solver.function_tolerance must be positive";
  if (!(parameter_tolerance > 0.0)) return "solver.parameter_tolerance must be positive";
  if (!(gradient_tolerance > 0.0)) return "solver.gradient_tolerance must be positive";
  if (!(huber_scale >= 0.0)) return "solver.huber_scale must be zero (off) or positive";
  if (!(initial_step > 0.0)) return "solver.initial_step must be positive";
  return {};
}

void quiet_solver_logging(const char* program_name) {
  FLAGS_logtostderr = true;  // glog would otherwise write files under /tmp
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(program_name);
}

namespace detail {

void block_loss(double scale, double s, double rho[3]) {
  if (scale > 0.0) {
    ceres::HuberLoss(scale).Evaluate(s, rho);
  } else {
    rho[0] = s;
    rho[1] = 1.0;
    rho[2] = 0.0;
  }
}

void describe_tiny_stop(int status, bool hit_iteration_limit, SolveSummary* summary) {
  // ceres::TinySolver's Status, in its order.
  static const char* const kStops[] = {"gradient below gradient_tolerance", "step below parameter_tolerance",
                                       "cost below its threshold", "iteration limit reached",
                                       "cost change below function_tolerance"};
  const bool known = status >= 0 && status < static_cast<int>(std::size(kStops));
  summary->reason = std::string("ceres_tiny: ") + (known ? kStops[status] : "unknown stop");
  summary->status =
      !hit_iteration_limit && std::isfinite(summary->final_cost) ? Status::Converged : Status::NotConverged;
}

/// A failed solver stop counts as a minimum when the Gauss-Newton step from it is below this
/// many parameter tolerances: the solvers' own tolerance tests are on consecutive iterates,
/// which sit closer together than the distance to the minimum, so allow a margin of 1000.
constexpr double kStationaryStepFactor = 1e3;

/// Solvers give up at an exact minimum: NLopt's L-BFGS divides by a zero cost on exact data,
/// and Ceres LM started at the optimum (a closed-form start) sees only round-off cost changes
/// and rejects them as invalid steps. Such a stop is a minimum when a Gauss-Newton step from it
/// is below the parameter tolerance.
void accept_stationary_stop(const Objective& objective, const SolverOptions& options, const Eigen::VectorXd& x,
                            SolveSummary* summary) {
  if (summary->status != Status::NotConverged || !std::isfinite(summary->final_cost)) return;
  const Linearization end = objective.linearize(x.data(), true);
  if (!end.finite || !end.jacobian.allFinite()) return;
  const Eigen::VectorXd step = end.jacobian.colPivHouseholderQr().solve(-end.residuals);
  const double scale = std::max(1.0, x.norm());
  if (step.allFinite() && step.norm() <= kStationaryStepFactor * options.parameter_tolerance * scale) {
    summary->status = Status::Converged;
    summary->reason += " at a minimum (a Gauss-Newton step from it is below the parameter tolerance)";
  }
}

SolveSummary run_ceres(const CostSet& costs, const SolverOptions& options, Eigen::VectorXd* x) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (std::size_t i = 0; i < costs.blocks.size(); ++i)
    problem.AddResidualBlock(costs.blocks[i].get(), costs.losses.empty() ? nullptr : costs.losses[i].get(), x->data());

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.num_threads = 1;  // trials run in parallel; a solve stays on one thread
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);

  SolveSummary summary;
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.reason = "ceres: " + ceres_summary.message;
  const bool converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.status = converged && std::isfinite(summary.final_cost) ? Status::Converged : Status::NotConverged;
  return summary;
}

struct NloptContext {
  const Objective* objective;
  int evaluations = 0;
};

/// The derivative-free methods ask for no gradient, and then no Jacobian is computed.
double nlopt_cost(unsigned n, const double* x, double* gradient, void* data) {
  auto* context = static_cast<NloptContext*>(data);
  ++context->evaluations;
  if (gradient == nullptr) return context->objective->cost(x);
  const Linearization lin = context->objective->linearize(x, true);
  // A model that cannot be evaluated at x leaves the gradient empty: copying it would read past it.
  if (lin.gradient.size() == static_cast<Eigen::Index>(n)) {
    Eigen::Map<Eigen::VectorXd>(gradient, n) = lin.gradient;
  } else {
    Eigen::Map<Eigen::VectorXd>(gradient, n).setZero();
  }
  return lin.finite ? lin.cost : HUGE_VAL;
}

nlopt::algorithm nlopt_algorithm(Backend backend) {
  switch (backend) {
    case Backend::NloptSubplex:
      return nlopt::LN_SBPLX;
    case Backend::NloptNelderMead:
      return nlopt::LN_NELDERMEAD;
    default:
      return nlopt::LD_LBFGS;
  }
}

std::string describe(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stop value reached";
    case nlopt::FTOL_REACHED:
      return "function tolerance reached";
    case nlopt::XTOL_REACHED:
      return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED:
      return "evaluation limit reached";
    case nlopt::MAXTIME_REACHED:
      return "time limit reached";
    default:
      return "failure";
  }
}

SolveSummary run_nlopt(const Objective& objective, const SolverOptions& options, Eigen::VectorXd* x) {
  const auto n = static_cast<unsigned>(objective.parameters());
  NloptContext context{&objective};
  SolveSummary summary;
  summary.initial_cost = objective.linearize(x->data(), false).cost;
  // nlopt::opt::optimize leaves its best point in xv even when it throws.
  std::vector<double> xv(x->data(), x->data() + n);
  try {
    nlopt::opt opt(nlopt_algorithm(options.backend), n);
    opt.set_min_objective(nlopt_cost, &context);
    opt.set_ftol_rel(options.function_tolerance);
    opt.set_xtol_rel(options.parameter_tolerance);
    const bool gradient_based = options.backend == Backend::NloptLbfgs;
    opt.set_maxeval(gradient_based ? std::min(options.max_evaluations, 10 * options.max_iterations)
                                   : options.max_evaluations);
    if (!gradient_based) opt.set_initial_step(options.initial_step);
    double cost = 0.0;
    const nlopt::result result = opt.optimize(xv, cost);
    summary.reason = std::string("nlopt ") + opt.get_algorithm_name() + ": " + describe(result);
    const bool converged = result == nlopt::SUCCESS || result == nlopt::FTOL_REACHED || result == nlopt::XTOL_REACHED;
    summary.status = converged ? Status::Converged : Status::NotConverged;
  } catch (const nlopt::roundoff_limited&) {
    summary.reason = "nlopt: stopped by round-off";
    summary.status = Status::NotConverged;
  } catch (const std::exception& e) {
    summary.reason = std::string("nlopt: ") + e.what();
    summary.status = Status::NotConverged;
  }
  *x = Eigen::Map<Eigen::VectorXd>(xv.data(), n);
  summary.final_cost = objective.linearize(x->data(), false).cost;
  if (!std::isfinite(summary.final_cost)) summary.status = Status::NotConverged;
  // NLopt reports no iteration count: iterations holds the number of cost evaluations.
  summary.iterations = context.evaluations;
  return summary;
}

void add_quality(const Linearization& lin, SolveSummary* summary) {
  if (!lin.finite || !lin.jacobian.allFinite()) {
    summary->status = Status::NotConverged;
    summary->reason += "; the cost is not finite at the answer";
    return;
  }
  const auto m = lin.jacobian.rows(), n = lin.jacobian.cols();
  const double sigma2 = m > n ? lin.residuals.squaredNorm() / static_cast<double>(m - n) : kNaN;
  // Well conditioned: from the Gram matrix, a fraction of the cost of an SVD.
  Eigen::MatrixXd inverse;
  if (Eigen::VectorXd s; m > n && gram_inverse(lin.jacobian, &inverse, &s)) {
    summary->condition_number = s(0) / s(n - 1);
    summary->covariance = sigma2 * inverse;
    return;
  }
  const TallSvd svd = tall_svd(lin.jacobian, true);
  const Eigen::VectorXd& s = svd.singular_values;
  summary->condition_number = s.size() == n && s(n - 1) > 0.0 ? s(0) / s(n - 1) : HUGE_VAL;
  if (m <= n || !(s(n - 1) > 0.0)) return;
  const Eigen::VectorXd inv_s2 = s.array().square().inverse();
  summary->covariance = sigma2 * svd.V * inv_s2.asDiagonal() * svd.V.transpose();
}

}  // namespace detail
}  // namespace mgtcal
