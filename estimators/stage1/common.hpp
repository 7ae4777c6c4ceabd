#pragma once
// Pieces shared by the stage-1 estimators (intrinsic errors of one fluxgate, paper section 3.1):
// input checks, the ten-term design of eq. (12), a column-equilibrated least-squares solve with
// its conditioning verdict, the nine-parameter vector of eqs. (8, 9), the reference field
// magnitude and iterative outlier rejection.
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/intrinsic.hpp"
#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/solver/tall_svd.hpp"
#include "estimators/stage1/verdict.hpp"

namespace mgtcal::stage1 {

// ---------------------------------------------------------------------------------------------
// Inputs

/// BadInput if a raw reading is not finite, TooFewSamples if there are fewer than min_samples.
/// Returns true when the data pass; otherwise fills status and reason.
bool check_raw(const IntrinsicData& data, std::size_t min_samples, SolveSummary* summary);
/// BadInput unless every scalar reading is finite and positive and there is one per raw reading.
bool check_scalars(const IntrinsicData& data, SolveSummary* summary);

/// Where the total-field magnitude F that the calibration must reproduce comes from.
enum class FieldSource {
  Scalar,      ///< each sample's scalar reference reading
  ScalarMean,  ///< the mean of the scalar reference readings (a uniform field)
  Option,      ///< a value given by the caller (e.g. a geomagnetic model's), field_magnitude_nT
};
std::string to_string(FieldSource source);
/// "scalar", "scalar_mean", "option"; throws std::invalid_argument.
FieldSource field_source_from_string(const std::string& text);
/// Reads the key as a FieldSource name; throws std::invalid_argument naming the key.
void read_field_source(OptionReader& reader, const char* key, FieldSource* source);

/// F for every sample, or false (BadInput in summary) if the source's data are missing.
bool reference_magnitudes(const IntrinsicData& data, FieldSource source, double field_magnitude_nT,
                          std::vector<double>* F_nT, SolveSummary* summary);

// ---------------------------------------------------------------------------------------------
// Linear algebra

/// Readings centred at their mean and scaled to unit rms radius, where the algebraic fits'
/// matrices are well scaled (those fits are invariant to this similarity): raw = scale * point + mean.
struct NormalisedPoints {
  std::vector<Vec3> points;
  Vec3 mean = Vec3::Zero();
  double scale = 1.0;
  explicit NormalisedPoints(const std::vector<Vec3>& raw_nT);
};

/// Row of eq. (12): [Bx^2, By^2, Bz^2, Bx By, Bx Bz, By Bz, Bx, By, Bz, 1].
Eigen::MatrixXd ten_term_design(const std::vector<Vec3>& points);
/// The symmetric A of the quadratic form x^T A x whose ten-term coefficients (eq. 12 order) are k(0..5).
Mat3 quadratic_part(const Eigen::VectorXd& k);

/// Rank and rounding verdict on a least-squares problem from the singular values (descending)
/// of its design or Jacobian with `rows` rows, over its d strongest directions: Unobservable if
/// sigma_d <= max(rows, columns) * eps * sigma_1 (numerically rank deficient), IllConditioned if
/// sigma_1 / sigma_d > max_condition, else Converged. Explains in *why. Whether the data determine
/// a fitted calibration well enough is stage1::fit_verdict's (verdict.hpp).
Status rank_verdict(const Eigen::VectorXd& singular_values, Eigen::Index rows, int directions, double max_condition,
                    std::string* why);
/// sigma_1 / sigma_d.
double condition(const Eigen::VectorXd& singular_values, int directions);
/// Singular values of J with its columns scaled to unit norm, accurate over its d strongest
/// directions (leading_svd).
Eigen::VectorXd scaled_singular_values(const Eigen::MatrixXd& J, int directions);

/// The noise floor rho of a fitted calibration: rms(|Q (Bm - h)| - F) / rms(F).
double noise_floor(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT);

/// Linear least squares min |M x - rhs| after scaling each column of M to unit norm (van der
/// Sluis: within sqrt(n) of the best diagonal scaling), solved by SVD. Condition numbers are of
/// the scaled design; solutions and directions are returned in the unscaled variables.
class ScaledLeastSquares {
 public:
  ScaledLeastSquares(const Eigen::MatrixXd& M, const Eigen::VectorXd& rhs);

  int columns() const { return static_cast<int>(column_norm_.size()); }
  Eigen::Index rows() const { return rows_; }
  /// Of the scaled design, descending.
  const Eigen::VectorXd& singular_values() const { return svd_.singular_values; }
  /// sigma_1 / sigma_n of the unscaled design (reported only: it mostly measures units). Computed
  /// when asked (one small SVD): only paper_ls reports it.
  double raw_condition() const;
  /// sigma_1 / sigma_d of the scaled design, using its d strongest directions.
  double condition(int directions) const { return stage1::condition(singular_values(), directions); }
  /// The d-th direction is numerically zero (see verdict).
  bool rank_deficient(int directions) const;
  /// Least-squares solution restricted to the d strongest directions (truncated SVD).
  Eigen::VectorXd solve(int directions) const;
  /// Right singular vector j (0 = strongest) in the unscaled variables.
  Eigen::VectorXd direction(int j) const;
  /// |x| measured in the scaled variables.
  double scaled_norm(const Eigen::VectorXd& x) const { return column_norm_.cwiseProduct(x).norm(); }

 private:
  Eigen::VectorXd column_norm_;
  TallSvd svd_;  ///< of the scaled design, with V and U^T rhs
  /// Of a design with fewer rows than columns, which raw_condition cannot get from svd_.
  std::optional<double> wide_raw_condition_;
  Eigen::Index rows_ = 0;
};

/// In a uniform field the readings lie on a quadric, so a linear fit of them may have a null
/// direction (the quadric's scale) that a scalar relation dropped by the linear model fixes.
/// This is the least-squares solution over all but the weakest direction plus s times the weakest
/// direction v, with s the root of `constraint(x0 + s v) = 0` nearest the truncated solution x0,
/// found by the secant method (for noise-free data the constraint is linear in s and one secant
/// step is exact). False if there is no root.
bool constrained_solution(const ScaledLeastSquares& ls, const std::function<double(const Eigen::VectorXd&)>& constraint,
                          Eigen::VectorXd* x);

// ---------------------------------------------------------------------------------------------
// The nine calibration parameters

/// Parameter vector order of every stage-1 covariance: (q11, q13, q21, q22, q23, q33, hx, hy, hz),
/// Q dimensionless, h in nT.
constexpr int kParameters = 9;
using ParameterVector = Eigen::Matrix<double, kParameters, 1>;

/// The iterative solvers see the problem in units of the field: offsets and residuals divided by
/// unit_nT (the estimators use the rms field magnitude). Every parameter is then dimensionless
/// and moves the residual by about one per unit, which the back-ends' absolute tolerances need:
/// in nT the Hessian spans (5e4)^2 and NLopt's L-BFGS, whose gradient tolerance is an absolute
/// 1e-8, stalls or stops with a failure (measured on 40 data sets: 40 of 40 reach the minimum in
/// units of F, 6 of 40 in nT). Results, costs and covariances are given in nT.
template <class T>
Eigen::Matrix<T, 3, 3> pattern_matrix(const T* x) {
  Eigen::Matrix<T, 3, 3> Q;
  Q << x[0], T(0), x[1], x[2], x[3], x[4], T(0), T(0), x[5];
  return Q;
}
template <class T>
Eigen::Matrix<T, 3, 1> offsets_nT(const T* x, double unit_nT) {
  return Eigen::Matrix<T, 3, 1>(x[6], x[7], x[8]) * T(unit_nT);
}

/// What the stage-1 residual models (ml, twostep) share: one scalar residual per reading, the
/// nine parameters above, offsets and residuals in unit_nT.
struct ReadingsModel {
  static constexpr int kBlockSize = 1;
  static constexpr int kParameters = stage1::kParameters;
  static constexpr bool kHasAnalyticJacobian = true;

  const std::vector<Vec3>* raw_nT;
  const std::vector<double>* F_nT;
  double unit_nT = 1.0;  ///< unit of the offsets x[6..8] and of the residual

  int num_blocks() const { return static_cast<int>(raw_nT->size()); }
  double residual_per_nT(int) const { return 1.0 / unit_nT; }

  /// What the analytic Jacobians of every reading share: Q and h (nT) at x.
  struct Point {
    Mat3 Q;
    Vec3 h_nT;
  };
  Point point(const double* x) const { return {pattern_matrix(x), offsets_nT(x, unit_nT)}; }
};

Eigen::VectorXd to_vector(const IntrinsicParams& p, double unit_nT = 1.0);
IntrinsicParams to_params(const Eigen::VectorXd& x, double unit_nT = 1.0);

/// d(|v|^2 / 2)/dx for v = Q (Bm - h), in the parameter order above, offsets in unit_nT.
ParameterVector half_squared_norm_gradient(const Mat3& Q, const Vec3& u, const Vec3& v, double unit_nT);

/// Every row of Q with a negative diagonal negated (|Q u| does not change), and the covariance's
/// signs with it, so that an iterative solver's answer is in the gauge of pattern_factor.
void canonical_signs(Eigen::VectorXd* x, std::optional<Eigen::MatrixXd>* covariance);

/// IntrinsicParams for the quadric (Bm - h)^T A (Bm - h) = F^2 already scaled to F, or false
/// with NotPositiveDefinite in summary if A has no factor of the pattern of eq. (8).
bool params_from_quadric(const Mat3& A, const Vec3& h_nT, IntrinsicParams* params, SolveSummary* summary);

/// |Q (Bm_i - h)| - F_i, nT.
std::vector<double> magnitude_residuals(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT,
                                        const std::vector<double>& F_nT);
double rms(const std::vector<double>& values);

/// The answer of an iterative solve of a stage-1 model from x (in units of unit_nT), converted to
/// nT (parameters, costs, covariance): signs made canonical, the status of the back-end unless it
/// converged (the last iterate is still stored as the estimate), then stage1::judge on the full
/// `model` (x, covariance: the nine parameters, those the model fixes included).
/// summary.condition_number: that of the column-scaled Jacobian at the answer (its columns are
/// the model's own parameters).
IntrinsicResult finish_refinement(Eigen::VectorXd x, SolveSummary summary, double unit_nT,
                                  const Eigen::MatrixXd& jacobian, const std::vector<Vec3>& raw_nT,
                                  const std::vector<double>& F_nT, const ConditioningLimits& limits,
                                  ModelOrder model);

/// Minimises a nine-parameter stage-1 model (offsets and residuals in model.unit_nT) from start
/// through the shared back-end.
template <class Model>
IntrinsicResult refine(const Model& model, const IntrinsicParams& start, const SolverOptions& solver,
                       const ConditioningLimits& limits, const std::vector<Vec3>& raw_nT,
                       const std::vector<double>& F_nT) {
  Eigen::VectorXd x = to_vector(start, model.unit_nT);
  SolveSummary summary = minimize(model, solver, &x);
  return finish_refinement(x, std::move(summary), model.unit_nT, linearize(model, x, solver).jacobian, raw_nT, F_nT,
                           limits, ModelOrder::Full);
}

// ---------------------------------------------------------------------------------------------
// Robust fitting

/// Iterative outlier rejection for every stage-1 estimator: after each fit, a sample whose total-field
/// residual |Q (Bm - h)| - F lies farther than `outlier_threshold` robust standard deviations
/// (1.4826 * median absolute deviation) from the median is left out of the next fit; every
/// sample is re-tested each round, so one wrongly rejected can return. It stops after
/// `outlier_rounds` refits, when the set stops changing, or when a refit would have too few
/// samples. Residuals below sqrt(eps) * F are treated as rounding, never as outliers. A refit
/// replaces the fit when it is usable or the fit was not (spikes can make the first fit fail).
struct OutlierRejection {
  int outlier_rounds = 0;          ///< refits; 0 (default) turns rejection off
  /// In robust standard deviations. 3.5: a Gaussian sample exceeds it with probability 4.7e-4,
  /// so a clean 36-pose set loses a sample in under 2% of rounds.
  double outlier_threshold = 3.5;
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys "outlier_rounds", "outlier_threshold"
};

/// Runs fit on all samples, then refits without the outliers as configured. F_nT: the field
/// magnitude of every sample of data. min_samples: fewest samples fit accepts. The result's
/// iterations is the number of fits kept (1 + accepted refits); its `rejected` lists the samples
/// the kept fit left out and `rejection_limit_nT` the residual distance from the median beyond
/// which they were.
IntrinsicResult fit_rejecting_outliers(const IntrinsicData& data, const std::vector<double>& F_nT,
                                       const OutlierRejection& rejection, std::size_t min_samples,
                                       const std::function<IntrinsicResult(const IntrinsicData&)>& fit);

// ---------------------------------------------------------------------------------------------

/// Wall-clock time since construction, for SolveSummary::wall_time_s.
class Stopwatch {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// A failed result with that status and reason.
IntrinsicResult failure(Status status, std::string reason);

/// A number with four significant digits, for reasons ("1.234e+05", "0.41").
std::string format(double value);

}  // namespace mgtcal::stage1
