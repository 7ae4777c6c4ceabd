#include "estimators/stage1/design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimators/stage1/parameters.hpp"

namespace mgtcal::stage1 {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
}  // namespace

NormalisedPoints::NormalisedPoints(const std::vector<Vec3>& raw_nT) {
  const double n = static_cast<double>(raw_nT.size());
  for (const Vec3& b : raw_nT) mean += b / n;
  double radius2 = 0.0;
  for (const Vec3& b : raw_nT) radius2 += (b - mean).squaredNorm() / n;
  if (radius2 > 0.0) scale = std::sqrt(radius2);
  for (const Vec3& b : raw_nT) points.push_back((b - mean) / scale);
}

Eigen::MatrixXd ten_term_design(const std::vector<Vec3>& points) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(points.size()), 10);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& b = points[i];
    M.row(static_cast<Eigen::Index>(i)) << b.x() * b.x(), b.y() * b.y(), b.z() * b.z(), b.x() * b.y(), b.x() * b.z(),
        b.y() * b.z(), b.x(), b.y(), b.z(), 1.0;
  }
  return M;
}

Mat3 quadratic_part(const Eigen::VectorXd& k) {
  Mat3 A;
  A << k(0), k(3) / 2, k(4) / 2, k(3) / 2, k(1), k(5) / 2, k(4) / 2, k(5) / 2, k(2);
  return A;
}

double condition(const Eigen::VectorXd& singular_values, int directions) {
  if (directions > singular_values.size()) return HUGE_VAL;
  const double weakest = singular_values(directions - 1);
  return weakest > 0.0 ? singular_values(0) / weakest : HUGE_VAL;
}

namespace {
bool numerically_zero(const Eigen::VectorXd& s, Eigen::Index rows, int directions) {
  if (directions > s.size()) return true;
  const double size = static_cast<double>(std::max<Eigen::Index>(rows, s.size()));
  return !(s(directions - 1) > size * kEps * s(0));
}
}  // namespace

Status rank_verdict(const Eigen::VectorXd& singular_values, Eigen::Index rows, int directions, double max_condition,
                    std::string* why) {
  const double kappa = condition(singular_values, directions);
  const std::string figures =
      "condition number " + format(kappa) + " over " + std::to_string(directions) + " directions";
  if (numerically_zero(singular_values, rows, directions)) {
    *why = "rank deficient (" + figures + "): the poses leave a direction of the parameters unconstrained";
    return Status::Unobservable;
  }
  if (kappa > max_condition) {
    *why = "ill-conditioned (" + figures + " > max_condition " + format(max_condition) + ")";
    return Status::IllConditioned;
  }
  *why = figures;
  return Status::Converged;
}

namespace {
/// Factors that scale each column to unit norm. A zero column (every point with x = 0, say)
/// stays zero: its direction is then rank deficient.
Eigen::VectorXd unit_column_scale(const Eigen::MatrixXd& M) {
  const Eigen::VectorXd norm = M.colwise().norm().transpose();
  return (norm.array() > 0.0).select(norm.cwiseInverse(), 1.0);
}
}  // namespace

Eigen::VectorXd scaled_singular_values(const Eigen::MatrixXd& J, int directions) {
  return leading_svd(J * unit_column_scale(J).asDiagonal(), directions, false).singular_values;
}

ScaledLeastSquares::ScaledLeastSquares(const Eigen::MatrixXd& M, const Eigen::VectorXd& rhs) : rows_(M.rows()) {
  const Eigen::VectorXd scale = unit_column_scale(M);
  column_norm_ = scale.cwiseInverse();
  svd_ = tall_svd(M * scale.asDiagonal(), true, &rhs);
  if (M.rows() < M.cols()) wide_raw_condition_ = stage1::condition(tall_svd(M, false).singular_values, columns());
}

/// M = U S V^T D (D = diag(column_norm_)) with U's columns orthonormal, so M's singular values are
/// those of the square S V^T D: no second factorisation of the tall M.
double ScaledLeastSquares::raw_condition() const {
  if (wide_raw_condition_) return *wide_raw_condition_;
  const Eigen::MatrixXd square = svd_.singular_values.asDiagonal() * svd_.V.transpose() * column_norm_.asDiagonal();
  return stage1::condition(tall_svd(square, false).singular_values, columns());
}

bool ScaledLeastSquares::rank_deficient(int directions) const {
  return numerically_zero(singular_values(), rows_, directions);
}

Eigen::VectorXd ScaledLeastSquares::solve(int directions) const {
  const auto d = static_cast<Eigen::Index>(directions);
  const Eigen::VectorXd coefficients = svd_.Ut_rhs.head(d).cwiseQuotient(svd_.singular_values.head(d));
  return column_norm_.cwiseInverse().asDiagonal() * (svd_.V.leftCols(d) * coefficients);
}

Eigen::VectorXd ScaledLeastSquares::direction(int j) const {
  return column_norm_.cwiseInverse().asDiagonal() * svd_.V.col(j);
}

namespace {

/// Root of f near 0 by the secant method, from the points 0 and `step`. The stopping test is
/// loose because the iteration converges superlinearly: the last step is far below it.
bool secant_root(const std::function<double(double)>& f, double step, double* root) {
  double s0 = 0.0, s1 = step, f0 = f(s0), f1 = f(s1);
  for (int i = 0; i < 100; ++i) {
    if (!std::isfinite(f0) || !std::isfinite(f1)) return false;
    if (f1 == 0.0 || std::abs(s1 - s0) <= 1e-10 * (std::abs(s1) + std::abs(step))) {
      *root = s1;
      return true;
    }
    if (f1 == f0) return false;
    const double s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
    s0 = s1, f0 = f1, s1 = s2, f1 = f(s2);
  }
  return false;
}

}  // namespace

bool constrained_solution(const ScaledLeastSquares& ls, const std::function<double(const Eigen::VectorXd&)>& constraint,
                          Eigen::VectorXd* x) {
  const int weakest = ls.columns() - 1;
  const Eigen::VectorXd x0 = ls.solve(weakest), v = ls.direction(weakest);
  // A first step of the solution's size, in the scaled variables where v has unit length.
  const double step = ls.scaled_norm(x0) > 0.0 ? ls.scaled_norm(x0) : 1.0;
  double s = 0.0;
  if (!secant_root([&](double t) { return constraint(x0 + t * v); }, step, &s)) return false;
  *x = x0 + s * v;
  return true;
}

}  // namespace mgtcal::stage1
