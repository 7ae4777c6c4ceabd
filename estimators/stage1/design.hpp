#pragma once
// The linear algebra of the algebraic stage-1 fits: the ten-term design of eq. (12) of readings
// normalised to unit radius, its rank and conditioning verdict, a column-equilibrated
// least-squares solve and the solution whose weakest direction a scalar constraint fixes.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/intrinsic.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/tall_svd.hpp"

namespace mgtcal::stage1 {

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

}  // namespace mgtcal::stage1
