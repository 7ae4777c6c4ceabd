#pragma once
// One objective, several solvers.
//
// A model is a sum of residual blocks, cost(x) = 1/2 sum_i rho(||r_i(x)||^2), with
// Model::kBlockSize residuals per block and Model::kParameters parameters. Its residual is
// written once, generic in the scalar so that automatic differentiation applies:
//   int num_blocks() const;
//   template <class T> bool operator()(int block, const T* x, T* r) const;
//   double residual_per_nT(int block) const;  // block's residual units per nT of misfit
// The last gives the robust loss's scale in nT whatever weighting the model uses.
// A model may also provide analytic derivatives (then kHasAnalyticJacobian = true):
//   bool jacobian(int block, const double* x, double* r, double* J_row_major) const;
// minimize() hands the model to Ceres' Levenberg-Marquardt (automatic or analytic derivatives)
// or to NLopt (derivative-free Subplex and Nelder-Mead, gradient-based L-BFGS using the same
// derivatives), so solvers can be swapped and compared on the same objective.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "estimators/result.hpp"

namespace mgtcal {

enum class Backend { CeresAutoDiff, CeresAnalytic, NloptSubplex, NloptNelderMead, NloptLbfgs };
std::string to_string(Backend backend);
/// "ceres", "ceres_analytic", "nlopt_sbplx", "nlopt_neldermead", "nlopt_lbfgs"; throws std::invalid_argument.
Backend backend_from_string(const std::string& text);

struct SolverOptions {
  Backend backend = Backend::CeresAutoDiff;  ///< default: the paper's LM, automatic derivatives
  int max_iterations = 200;                  ///< LM iterations (Ceres) / L-BFGS iterations (NLopt)
  int max_evaluations = 20000;               ///< cap on cost evaluations for NLopt's algorithms
  double function_tolerance = 1e-14;         ///< relative decrease of the cost that counts as converged
  double parameter_tolerance = 1e-12;        ///< relative step size that counts as converged
  double gradient_tolerance = 1e-16;         ///< Ceres' max-norm gradient tolerance
  double huber_scale = 0.0;                  ///< default 0 (squares); > 0: Huber loss, quadratic up to this misfit (nT) of one residual block
  double initial_step = 1e-3;                ///< first step of NLopt's derivative-free methods (parameter units)
  std::string validate() const;
};

/// Cost, Jacobian and derived quality figures of a model at a point.
struct Linearization {
  double cost = 0.0;              ///< 1/2 sum rho(||r_i||^2)
  Eigen::VectorXd gradient;       ///< of the cost
  Eigen::MatrixXd jacobian;       ///< stacked block Jacobians (plain residuals, no loss)
  Eigen::VectorXd residuals;
  bool finite = false;
};

/// Keeps Ceres's own log lines (glog, stderr) off: every solver stop is already reported in the
/// SolveSummary, and a log line per trial swamps a Monte-Carlo run. Call once, from main().
void quiet_solver_logging(const char* program_name);

namespace detail {

/// The block cost functions and loss that every back-end evaluates.
struct CostSet {
  std::vector<std::unique_ptr<ceres::CostFunction>> blocks;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;  ///< one per block; empty for plain squares
  int num_parameters = 0;
  int block_size = 0;
};

Linearization linearize(const CostSet& costs, const double* x);
SolveSummary run_ceres(const CostSet& costs, const SolverOptions& options, Eigen::VectorXd* x);
SolveSummary run_nlopt(const CostSet& costs, const SolverOptions& options, Eigen::VectorXd* x);
/// Fills condition number and covariance sigma^2 (J^T J)^-1 at x, sigma^2 = RSS / (m - n).
void add_quality(const CostSet& costs, const Eigen::VectorXd& x, SolveSummary* summary);

template <class Model>
struct AutoBlock {
  const Model* model;
  int block;
  template <class T>
  bool operator()(const T* x, T* r) const { return (*model)(block, x, r); }
};

template <class Model>
class AnalyticBlock final : public ceres::SizedCostFunction<Model::kBlockSize, Model::kParameters> {
 public:
  AnalyticBlock(const Model* model, int block) : model_(model), block_(block) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    if (J != nullptr && J[0] != nullptr) return model_->jacobian(block_, x[0], r, J[0]);
    return (*model_)(block_, x[0], r);
  }

 private:
  const Model* model_;
  int block_;
};

template <class Model>
bool make_costs(const Model& model, const SolverOptions& options, CostSet* costs) {
  constexpr int kR = Model::kBlockSize, kP = Model::kParameters;
  costs->num_parameters = kP;
  costs->block_size = kR;
  for (int i = 0; i < model.num_blocks(); ++i) {
    if (options.huber_scale > 0.0)
      costs->losses.push_back(std::make_unique<ceres::HuberLoss>(options.huber_scale * model.residual_per_nT(i)));
    if (options.backend == Backend::CeresAnalytic) {
      if constexpr (Model::kHasAnalyticJacobian) {
        costs->blocks.push_back(std::make_unique<AnalyticBlock<Model>>(&model, i));
      } else {
        return false;
      }
    } else {
      costs->blocks.push_back(std::make_unique<ceres::AutoDiffCostFunction<AutoBlock<Model>, kR, kP>>(
          new AutoBlock<Model>{&model, i}));
    }
  }
  return true;
}

}  // namespace detail

/// Minimises the model from *x (updated in place). Never throws: failures come back as a status.
template <class Model>
SolveSummary minimize(const Model& model, const SolverOptions& options, Eigen::VectorXd* x) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary;
  if (const std::string problem = options.validate(); !problem.empty()) {
    summary.reason = problem;
    return summary;
  }
  if (x->size() != Model::kParameters || !x->allFinite()) {
    summary.reason = "the starting point has the wrong size or is not finite";
    return summary;
  }
  detail::CostSet costs;
  if (!detail::make_costs(model, options, &costs)) {
    summary.reason = "backend ceres_analytic needs a model with an analytic Jacobian";
    return summary;
  }
  const bool use_ceres = options.backend == Backend::CeresAutoDiff || options.backend == Backend::CeresAnalytic;
  summary = use_ceres ? detail::run_ceres(costs, options, x) : detail::run_nlopt(costs, options, x);
  if (summary.status != Status::BadInput) detail::add_quality(costs, *x, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

/// The cost, gradient and Jacobian of the model at x, with the default derivatives.
template <class Model>
Linearization linearize(const Model& model, const Eigen::VectorXd& x, const SolverOptions& options = {}) {
  detail::CostSet costs;
  detail::make_costs(model, options, &costs);
  return detail::linearize(costs, x.data());
}

}  // namespace mgtcal
