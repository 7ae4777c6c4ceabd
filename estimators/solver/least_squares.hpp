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
// A model may also provide analytic derivatives (then kHasAnalyticJacobian = true), evaluated
// at a Point that holds what every block shares at x (a rotation matrix, say), so that an
// evaluation of all blocks computes it once:
//   using Point = ...;
//   Point point(const double* x) const;
//   bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;  // J may be null
// minimize() hands the model to one of the back-ends:
//   ceres_tiny (default)  ceres::TinySolver: Levenberg-Marquardt on the small dense normal
//                         equations of all blocks at once, analytic derivatives, no Ceres Problem
//                         and no heap allocation per iteration;
//   ceres                 ceres::Solver's Levenberg-Marquardt (dense QR), one residual block per
//                         block, automatic derivatives: the paper's LM as the first suite ran it;
//   ceres_analytic        the same with the analytic derivatives;
//   nlopt_sbplx, nlopt_neldermead, nlopt_lbfgs
//                         NLopt's derivative-free Subplex and Nelder-Mead, and L-BFGS with the
//                         analytic gradient,
// so solvers can be swapped and compared on the same objective. A robust loss reaches
// TinySolver, which knows only squares, as the residuals r~_i = sqrt(rho(s_i) / s_i) r_i,
// s_i = ||r_i||^2, whose squares sum to the robust cost: the same objective, the same minimum.
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <ceres/loss_function.h>
#include <ceres/sized_cost_function.h>
#include <ceres/tiny_solver.h>
#include <Eigen/Core>

#include "estimators/result.hpp"

namespace mgtcal {

enum class Backend { CeresTiny, CeresAutoDiff, CeresAnalytic, NloptSubplex, NloptNelderMead, NloptLbfgs };
std::string to_string(Backend backend);
/// "ceres_tiny", "ceres", "ceres_analytic", "nlopt_sbplx", "nlopt_neldermead", "nlopt_lbfgs";
/// throws std::invalid_argument.
Backend backend_from_string(const std::string& text);

struct SolverOptions {
  Backend backend = Backend::CeresTiny;  ///< default: Levenberg-Marquardt by ceres::TinySolver
  int max_iterations = 200;              ///< LM iterations (Ceres) / L-BFGS iterations (NLopt)
  int max_evaluations = 20000;           ///< cap on cost evaluations for NLopt's algorithms
  /// Relative decrease of the cost that counts as converged (ceres, ceres_analytic, NLopt).
  /// ceres_tiny has no relative test (TinySolver's is absolute): it stops on the step and
  /// gradient tolerances, which leave it at the minimum to rounding (kTinyStepFraction).
  double function_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;  ///< relative step size that counts as converged
  double gradient_tolerance =
      1e-16;  ///< max-norm gradient tolerance (Ceres; for ceres_tiny of the Jacobi-scaled problem)
  double huber_scale =
      0.0;  ///< default 0 (squares); > 0: Huber loss, quadratic up to this misfit (nT) of one residual block
  double initial_step = 1e-3;  ///< first step of NLopt's derivative-free methods (parameter units)
  std::string validate() const;
};

/// Cost, Jacobian and derived quality figures of a model at a point.
struct Linearization {
  double cost = 0.0;         ///< 1/2 sum rho(||r_i||^2)
  Eigen::VectorXd gradient;  ///< of the cost
  Eigen::MatrixXd jacobian;  ///< stacked block Jacobians (plain residuals, no loss)
  Eigen::VectorXd residuals;
  bool finite = false;
};

/// Keeps Ceres's own log lines (glog, stderr) off: every solver stop is already reported in the
/// SolveSummary, and a log line per trial swamps a Monte-Carlo run. Call once, from main().
void quiet_solver_logging(const char* program_name);

namespace detail {

/// rho(s), rho'(s), rho''(s) of a block at squared norm s: Ceres' HuberLoss with that scale when
/// scale > 0, else plain squares (s, 1, 0).
void block_loss(double scale, double s, double rho[3]);

/// What the non-template parts of the back-ends need of a model.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual int parameters() const = 0;
  /// Cost with the loss, its gradient and the plain Jacobian at x; without the Jacobian only
  /// the cost and residuals are filled.
  virtual Linearization linearize(const double* x, bool with_jacobian) const = 0;
  /// The cost alone, HUGE_VAL where it is not finite: what the derivative-free methods ask for
  /// at every step.
  virtual double cost(const double* x) const = 0;
};

/// Every block of a model at once: the plain residuals (m = kBlockSize * num_blocks) and, on
/// request, the m x kParameters Jacobian, from the analytic derivatives (one Point per
/// evaluation) unless automatic ones are asked for or the model has no others. Holds a
/// reference to the model.
template <class Model>
class DenseModel final : public Objective {
 public:
  static constexpr int kR = Model::kBlockSize, kP = Model::kParameters;
  using BlockJacobian = Eigen::Matrix<double, kR, kP, Eigen::RowMajor>;

  DenseModel(const Model& model, double huber_scale, bool automatic)
      : model_(model), huber_scale_(huber_scale), automatic_(automatic || !Model::kHasAnalyticJacobian) {}
  int parameters() const override { return kP; }
  int blocks() const { return model_.num_blocks(); }
  int rows() const { return kR * blocks(); }
  /// The Huber scale of a block in its residual's units, 0 for plain squares.
  double loss_scale(int block) const { return huber_scale_ > 0.0 ? huber_scale_ * model_.residual_per_nT(block) : 0.0; }
  bool robust() const { return huber_scale_ > 0.0; }

  /// r: rows() values; J: rows() x kP column-major, or null.
  bool evaluate(const double* x, double* r, double* J) const {
    if (automatic_) return evaluate_automatic(x, r, J);
    if constexpr (Model::kHasAnalyticJacobian) {
      const auto p = model_.point(x);
      BlockJacobian J_block;
      for (int i = 0; i < blocks(); ++i) {
        if (!model_.jacobian(p, i, r + kR * i, J != nullptr ? J_block.data() : nullptr)) return false;
        if (J != nullptr) scatter(J_block, i, J);
      }
    }
    return true;
  }

  Linearization linearize(const double* x, bool with_jacobian) const override {
    Linearization lin;
    lin.residuals.resize(rows());
    if (with_jacobian) lin.jacobian.resize(rows(), kP);
    if (!evaluate(x, lin.residuals.data(), with_jacobian ? lin.jacobian.data() : nullptr)) return lin;
    lin.gradient = Eigen::VectorXd::Zero(kP);
    // The sums run in a local: through lin.cost, which the compiler cannot keep in a register
    // beside the residuals, each addition waited for the previous store.
    double cost = 0.0;
    if (!with_jacobian && !robust()) {
      // The derivative-free methods' inner loop: plain squares, rho(s) = s.
      for (int i = 0; i < blocks(); ++i) cost += 0.5 * lin.residuals.template segment<kR>(kR * i).squaredNorm();
      lin.cost = cost;
      lin.finite = std::isfinite(cost);
      return lin;
    }
    for (int i = 0; i < blocks(); ++i) {
      const auto r = lin.residuals.template segment<kR>(kR * i);
      double rho[3];
      block_loss(loss_scale(i), r.squaredNorm(), rho);
      cost += 0.5 * rho[0];
      // d/dx 1/2 rho(||r||^2) = rho'(s) J^T r
      if (with_jacobian) lin.gradient += rho[1] * lin.jacobian.template middleRows<kR>(kR * i).transpose() * r;
    }
    lin.cost = cost;
    lin.finite = std::isfinite(cost) && lin.gradient.allFinite();
    return lin;
  }

  /// Without a robust loss or automatic derivatives, block by block without keeping the
  /// residuals (no allocation): the same sums as linearize().
  double cost(const double* x) const override {
    if constexpr (Model::kHasAnalyticJacobian) {
      if (!automatic_ && !robust()) {
        const auto p = model_.point(x);
        Eigen::Matrix<double, kR, 1> r;
        double cost = 0.0;
        for (int i = 0; i < blocks(); ++i) {
          if (!model_.jacobian(p, i, r.data(), nullptr)) return HUGE_VAL;
          cost += 0.5 * r.squaredNorm();
        }
        return std::isfinite(cost) ? cost : HUGE_VAL;
      }
    }
    const Linearization lin = linearize(x, false);
    return lin.finite ? lin.cost : HUGE_VAL;
  }

 private:
  bool evaluate_automatic(const double* x, double* r, double* J) const {
    using Jet = ceres::Jet<double, kP>;
    Jet x_jet[kP], r_jet[kR];
    for (int j = 0; j < kP; ++j) x_jet[j] = Jet(x[j], j);
    BlockJacobian J_block;
    for (int i = 0; i < blocks(); ++i) {
      if (!model_(i, x_jet, r_jet)) return false;
      for (int a = 0; a < kR; ++a) {
        r[kR * i + a] = r_jet[a].a;
        J_block.row(a) = r_jet[a].v.transpose();
      }
      if (J != nullptr) scatter(J_block, i, J);
    }
    return true;
  }
  void scatter(const BlockJacobian& J_block, int block, double* J) const {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kP>>(J, rows(), kP).template middleRows<kR>(kR * block) = J_block;
  }

  const Model& model_;
  double huber_scale_;
  bool automatic_;
};

/// A model for ceres::TinySolver: all blocks at once, the loss folded into the residuals
/// r~ = g r, g = sqrt(rho(s) / s), with Jacobian g J + (rho'(s) - rho(s) / s) / (g s) r r^T J.
template <class Model>
class TinyFunction {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = Model::kParameters };
  static constexpr int kR = Model::kBlockSize;

  explicit TinyFunction(const DenseModel<Model>& dense) : dense_(dense) {}
  int NumResiduals() const { return dense_.rows(); }

  bool operator()(const double* x, double* r, double* J) const {
    if (!dense_.evaluate(x, r, J)) return false;
    if (dense_.robust()) {
      for (int i = 0; i < dense_.blocks(); ++i) robustify(i, r, J);
    }
    return true;
  }

 private:
  void robustify(int block, double* r, double* J) const {
    Eigen::Map<Eigen::Matrix<double, kR, 1>> r_block(r + kR * block);
    const double s = r_block.squaredNorm();
    double rho[3];
    block_loss(dense_.loss_scale(block), s, rho);
    if (!(s > 0.0) || rho[0] == s) return;  // inside the quadratic zone the loss changes nothing
    const double g = std::sqrt(rho[0] / s);
    if (J != nullptr) {
      const int m = dense_.rows();
      auto J_block = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, NUM_PARAMETERS>>(J, m, NUM_PARAMETERS)
                         .template middleRows<kR>(kR * block);
      const Eigen::Matrix<double, 1, NUM_PARAMETERS> rT_J = r_block.transpose() * J_block;
      const Eigen::Matrix<double, kR, 1> r_plain = r_block;
      J_block = g * J_block + ((rho[1] - rho[0] / s) / (g * s)) * r_plain * rT_J;
    }
    r_block *= g;
  }

  const DenseModel<Model>& dense_;
};

/// TinySolver stops when the step it would take next is below its tolerance, and does not take
/// it. Testing a thousandth of parameter_tolerance leaves the answer at the minimum to rounding;
/// at parameter_tolerance itself it stopped up to ~1e-9 (relative) short of it on stage 1's
/// offsets, for a few more rejected steps at the end (the cheap part of an iteration).
constexpr double kTinyStepFraction = 1e-3;

/// "ceres_tiny: <TinySolver's stop>": every stop but the iteration limit is at a minimum.
void describe_tiny_stop(int status, bool hit_iteration_limit, SolveSummary* summary);

template <class Model>
SolveSummary run_tiny(const DenseModel<Model>& dense, const SolverOptions& options, Eigen::VectorXd* x) {
  using Solver = ceres::TinySolver<TinyFunction<Model>>;
  Solver solver;
  solver.options.max_num_iterations = options.max_iterations + 1;  // TinySolver counts its start as one
  solver.options.gradient_tolerance = options.gradient_tolerance;
  solver.options.parameter_tolerance = options.parameter_tolerance * kTinyStepFraction;
  solver.options.function_tolerance = 0.0;  // absolute in TinySolver: off (see SolverOptions)
  solver.options.cost_threshold = 0.0;      // a small cost is no reason to stop: costs are in field units
  typename Solver::Parameters parameters = *x;
  const auto& tiny = solver.Solve(TinyFunction<Model>(dense), &parameters);
  *x = parameters;
  SolveSummary summary;
  summary.iterations = tiny.iterations;
  summary.initial_cost = tiny.initial_cost;
  summary.final_cost = tiny.final_cost;
  describe_tiny_stop(static_cast<int>(tiny.status), tiny.status == Solver::HIT_MAX_ITERATIONS, &summary);
  return summary;
}

/// The block cost functions and loss of ceres::Solver.
struct CostSet {
  std::vector<std::unique_ptr<ceres::CostFunction>> blocks;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;  ///< one per block; empty for plain squares
};

SolveSummary run_ceres(const CostSet& costs, const SolverOptions& options, Eigen::VectorXd* x);
SolveSummary run_nlopt(const Objective& objective, const SolverOptions& options, Eigen::VectorXd* x);
/// A failed solver stop counts as converged when it is at a minimum (see the .cpp).
void accept_stationary_stop(const Objective& objective, const SolverOptions& options, const Eigen::VectorXd& x,
                            SolveSummary* summary);

template <class Model>
struct AutoBlock {
  const Model* model;
  int block;
  template <class T>
  bool operator()(const T* x, T* r) const {
    return (*model)(block, x, r);
  }
};

template <class Model>
class AnalyticBlock final : public ceres::SizedCostFunction<Model::kBlockSize, Model::kParameters> {
 public:
  AnalyticBlock(const Model* model, int block) : model_(model), block_(block) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    return model_->jacobian(model_->point(x[0]), block_, r, J != nullptr ? J[0] : nullptr);
  }

 private:
  const Model* model_;
  int block_;
};

template <class Model>
CostSet make_costs(const Model& model, const SolverOptions& options) {
  constexpr int kR = Model::kBlockSize, kP = Model::kParameters;
  CostSet costs;
  for (int i = 0; i < model.num_blocks(); ++i) {
    if (options.huber_scale > 0.0)
      costs.losses.push_back(std::make_unique<ceres::HuberLoss>(options.huber_scale * model.residual_per_nT(i)));
    if constexpr (Model::kHasAnalyticJacobian) {
      if (options.backend == Backend::CeresAnalytic) {
        costs.blocks.push_back(std::make_unique<AnalyticBlock<Model>>(&model, i));
        continue;
      }
    }
    costs.blocks.push_back(
        std::make_unique<ceres::AutoDiffCostFunction<AutoBlock<Model>, kR, kP>>(new AutoBlock<Model>{&model, i}));
  }
  return costs;
}

/// Condition number and covariance sigma^2 (J^T J)^-1, sigma^2 = RSS / (m - n), from the SVD of
/// the Jacobian at the answer (leading_svd, tall_svd.hpp).
void add_quality(const Linearization& lin, SolveSummary* summary);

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
  if (options.backend == Backend::CeresAnalytic && !Model::kHasAnalyticJacobian) {
    summary.reason = "backend ceres_analytic needs a model with an analytic Jacobian";
    return summary;
  }
  const detail::DenseModel<Model> dense(model, options.huber_scale, false);
  switch (options.backend) {
    case Backend::CeresTiny:
      summary = detail::run_tiny(dense, options, x);
      break;
    case Backend::CeresAutoDiff:
    case Backend::CeresAnalytic:
      summary = detail::run_ceres(detail::make_costs(model, options), options, x);
      break;
    default:
      summary = detail::run_nlopt(dense, options, x);
  }
  if (summary.status != Status::BadInput) {
    detail::accept_stationary_stop(dense, options, *x, &summary);
    detail::add_quality(dense.linearize(x->data(), true), &summary);
  }
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

/// The cost, gradient and Jacobian of the model at x: automatic derivatives for the ceres
/// backend, the analytic ones (where the model has them) for every other.
template <class Model>
Linearization linearize(const Model& model, const Eigen::VectorXd& x, const SolverOptions& options = {}) {
  const bool automatic = options.backend == Backend::CeresAutoDiff;
  return detail::DenseModel<Model>(model, options.huber_scale, automatic).linearize(x.data(), true);
}

}  // namespace mgtcal
