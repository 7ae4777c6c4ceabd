#include "estimators/stage1/common.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace mgtcal::stage1 {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
}  // namespace

std::string format(double value) {
  // printf's "%.4g" text (the standard defines to_chars by it), without printf's cost: every
  // verdict formats its figures, some 5 % of a stage-1 solve through snprintf.
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, value, std::chars_format::general, 4);
  return std::string(text, end.ptr);
}

IntrinsicResult failure(Status status, std::string reason) {
  IntrinsicResult result;
  result.summary.status = status;
  result.summary.reason = std::move(reason);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Inputs

bool check_raw(const IntrinsicData& data, std::size_t min_samples, SolveSummary* summary) {
  for (std::size_t i = 0; i < data.raw_nT.size(); ++i) {
    if (!data.raw_nT[i].allFinite()) {
      summary->status = Status::BadInput;
      summary->reason = "raw reading " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  if (data.raw_nT.size() < min_samples) {
    summary->status = Status::TooFewSamples;
    summary->reason = std::to_string(data.raw_nT.size()) + " samples, the method needs at least " +
                      std::to_string(min_samples);
    return false;
  }
  return true;
}

bool check_scalars(const IntrinsicData& data, SolveSummary* summary) {
  if (data.scalar_nT.size() != data.raw_nT.size()) {
    summary->status = Status::BadInput;
    summary->reason = std::to_string(data.scalar_nT.size()) + " scalar readings for " +
                      std::to_string(data.raw_nT.size()) + " raw readings";
    return false;
  }
  for (std::size_t i = 0; i < data.scalar_nT.size(); ++i) {
    if (!(std::isfinite(data.scalar_nT[i]) && data.scalar_nT[i] > 0.0)) {
      summary->status = Status::BadInput;
      summary->reason = "scalar reading " + std::to_string(i) + " is missing, not finite or not positive (" +
                        format(data.scalar_nT[i]) + ")";
      return false;
    }
  }
  return true;
}

std::string to_string(FieldSource source) {
  switch (source) {
    case FieldSource::Scalar: return "scalar";
    case FieldSource::ScalarMean: return "scalar_mean";
    case FieldSource::Option: return "option";
  }
  return "unknown";
}

FieldSource field_source_from_string(const std::string& text) {
  for (auto s : {FieldSource::Scalar, FieldSource::ScalarMean, FieldSource::Option}) {
    if (to_string(s) == text) return s;
  }
  throw std::invalid_argument("unknown field source '" + text + "' (expected scalar, scalar_mean or option)");
}

void read_field_source(OptionReader& reader, const char* key, FieldSource* source) {
  std::string name = to_string(*source);
  reader.read(key, &name);
  try {
    *source = field_source_from_string(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(key) + ": " + e.what());
  }
}

bool reference_magnitudes(const IntrinsicData& data, FieldSource source, double field_magnitude_nT,
                          std::vector<double>* F_nT, SolveSummary* summary) {
  const std::size_t n = data.raw_nT.size();
  if (source == FieldSource::Option) {
    F_nT->assign(n, field_magnitude_nT);
    return true;
  }
  if (!check_scalars(data, summary)) return false;
  if (source == FieldSource::Scalar) {
    *F_nT = data.scalar_nT;
  } else {
    const double sum = std::accumulate(data.scalar_nT.begin(), data.scalar_nT.end(), 0.0);
    F_nT->assign(n, sum / static_cast<double>(n));
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Linear algebra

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
    M.row(static_cast<Eigen::Index>(i)) << b.x() * b.x(), b.y() * b.y(), b.z() * b.z(), b.x() * b.y(),
        b.x() * b.z(), b.y() * b.z(), b.x(), b.y(), b.z(), 1.0;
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
  const std::string figures = "condition number " + format(kappa) + " over " + std::to_string(directions) + " directions";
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

double noise_floor(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT) {
  return rms(magnitude_residuals(p, raw_nT, F_nT)) / rms(F_nT);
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

// ---------------------------------------------------------------------------------------------
// Parameters

Eigen::VectorXd to_vector(const IntrinsicParams& p, double unit_nT) {
  Eigen::VectorXd x(kParameters);
  x << p.Q(0, 0), p.Q(0, 2), p.Q(1, 0), p.Q(1, 1), p.Q(1, 2), p.Q(2, 2), p.h_nT / unit_nT;
  return x;
}

IntrinsicParams to_params(const Eigen::VectorXd& x, double unit_nT) {
  IntrinsicParams p;
  p.Q = pattern_matrix(x.data());
  p.h_nT = offsets_nT(x.data(), unit_nT);
  return p;
}

ParameterVector half_squared_norm_gradient(const Mat3& Q, const Vec3& u, const Vec3& v, double unit_nT) {
  ParameterVector g;
  g << v(0) * u(0), v(0) * u(2), v(1) * u(0), v(1) * u(1), v(1) * u(2), v(2) * u(2),
      -unit_nT * (Q.transpose() * v);
  return g;
}

void canonical_signs(Eigen::VectorXd* x, std::optional<Eigen::MatrixXd>* covariance) {
  // Parameters in each row of Q: row 0 (q11, q13), row 1 (q21, q22, q23), row 2 (q33).
  const int first[3] = {0, 2, 5}, count[3] = {2, 3, 1}, diagonal[3] = {0, 3, 5};
  Eigen::VectorXd sign = Eigen::VectorXd::Ones(kParameters);
  for (int row = 0; row < 3; ++row) {
    if ((*x)(diagonal[row]) < 0.0) sign.segment(first[row], count[row]).setConstant(-1.0);
  }
  *x = sign.asDiagonal() * *x;
  if (covariance->has_value()) **covariance = sign.asDiagonal() * **covariance * sign.asDiagonal();
}

bool params_from_quadric(const Mat3& A, const Vec3& h_nT, IntrinsicParams* params, SolveSummary* summary) {
  Mat3 Q;
  if (!A.allFinite() || !h_nT.allFinite() || !pattern_factor(A, &Q)) {
    summary->status = Status::NotPositiveDefinite;
    summary->reason = "the fitted quadric is not an ellipsoid (A = Q^T Q is not positive definite)";
    return false;
  }
  params->Q = Q;
  params->h_nT = h_nT;
  return true;
}

std::vector<double> magnitude_residuals(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT,
                                        const std::vector<double>& F_nT) {
  std::vector<double> e(raw_nT.size());
  for (std::size_t i = 0; i < raw_nT.size(); ++i) e[i] = p.apply(raw_nT[i]).norm() - F_nT[i];
  return e;
}

double rms(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

IntrinsicResult finish_refinement(Eigen::VectorXd x, SolveSummary summary, double unit_nT,
                                  const Eigen::MatrixXd& jacobian, const std::vector<Vec3>& raw_nT,
                                  const std::vector<double>& F_nT, const ConditioningLimits& limits,
                                  ModelOrder model) {
  IntrinsicResult result;
  canonical_signs(&x, &summary.covariance);
  result.params = to_params(x, unit_nT);
  summary.initial_cost *= unit_nT * unit_nT;
  summary.final_cost *= unit_nT * unit_nT;
  if (summary.covariance.has_value()) {
    ParameterVector to_nT = ParameterVector::Ones();
    to_nT.tail<3>().setConstant(unit_nT);
    *summary.covariance = to_nT.asDiagonal() * *summary.covariance * to_nT.asDiagonal();
  }
  const int directions = static_cast<int>(jacobian.cols());
  summary.condition_number = condition(scaled_singular_values(jacobian, directions), directions);
  if (summary.status != Status::Converged) {
    // An iteration limit or a stall leaves the last iterate, which is an estimate (judged, to say
    // what the data lack); a refused start is none.
    const Status stopped = summary.status;
    result.summary = std::move(summary);
    if (stopped == Status::NotConverged) {
      const FitVerdict v = judge(result.params, raw_nT, F_nT, model, limits, &result);
      result.summary.status = stopped;
      if (v.status == Status::Converged) result.advice = "raise max_iterations or start from another estimator";
    }
    return result;
  }
  result.summary = std::move(summary);
  judge(result.params, raw_nT, F_nT, model, limits, &result);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Robust fitting

std::string OutlierRejection::validate() const {
  if (outlier_rounds < 0) return "outlier_rounds must be zero (off) or positive";
  if (!(outlier_threshold > 0.0)) return "outlier_threshold must be positive";
  return {};
}

void OutlierRejection::read(OptionReader& reader) {
  reader.read("outlier_rounds", &outlier_rounds);
  reader.read("outlier_threshold", &outlier_threshold);
}

namespace {

double median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (values.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(values.begin(), mid));
}

IntrinsicData subset(const IntrinsicData& data, const std::vector<bool>& keep) {
  IntrinsicData out;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    out.raw_nT.push_back(data.raw_nT[i]);
    if (i < data.scalar_nT.size()) out.scalar_nT.push_back(data.scalar_nT[i]);
  }
  return out;
}

/// Inliers of the current fit: within threshold robust deviations of the inliers' median residual.
std::vector<bool> inliers(const std::vector<double>& residual, const std::vector<bool>& current,
                          const std::vector<double>& F_nT, double threshold, double* limit_nT) {
  std::vector<double> kept, deviation;
  for (std::size_t i = 0; i < residual.size(); ++i)
    if (current[i]) kept.push_back(residual[i]);
  const double centre = median(kept);
  for (double r : kept) deviation.push_back(std::abs(r - centre));
  const double F_mean = std::accumulate(F_nT.begin(), F_nT.end(), 0.0) / static_cast<double>(F_nT.size());
  const double limit = std::max(threshold * 1.4826 * median(deviation), std::sqrt(kEps) * F_mean);
  *limit_nT = limit;
  std::vector<bool> keep(residual.size());
  for (std::size_t i = 0; i < residual.size(); ++i) keep[i] = std::abs(residual[i] - centre) <= limit;
  return keep;
}

}  // namespace

IntrinsicResult fit_rejecting_outliers(const IntrinsicData& data, const std::vector<double>& F_nT,
                                       const OutlierRejection& rejection, std::size_t min_samples,
                                       const std::function<IntrinsicResult(const IntrinsicData&)>& fit) {
  IntrinsicResult result = fit(data);
  std::vector<bool> keep(data.raw_nT.size(), true);
  double limit_nT = kNaN;
  std::string stop;
  int refits = 0;
  for (; refits < rejection.outlier_rounds && result.estimated; ++refits) {
    double next_limit_nT = kNaN;
    const std::vector<bool> next = inliers(magnitude_residuals(result.params, data.raw_nT, F_nT), keep, F_nT,
                                           rejection.outlier_threshold, &next_limit_nT);
    if (next == keep) break;
    if (static_cast<std::size_t>(std::count(next.begin(), next.end(), true)) < min_samples) {
      stop = ", stopped: a refit would have too few samples";
      break;
    }
    IntrinsicResult refit = fit(subset(data, next));
    if (!refit.estimated || (result.summary.usable() && !refit.summary.usable())) {
      stop = ", stopped: a refit failed (" + refit.summary.reason + ")";
      break;
    }
    result = std::move(refit);
    keep = next;
    limit_nT = next_limit_nT;
  }
  result.summary.iterations += refits;
  if (!result.summary.usable() && result.advice.empty()) result.advice = advice_without_fit(data.raw_nT);
  if (rejection.outlier_rounds > 0) {
    for (std::size_t i = 0; i < keep.size(); ++i)
      if (!keep[i]) result.rejected.push_back(i);
    result.rejection_limit_nT = limit_nT;
    result.summary.reason += "; outlier rejection left out " + std::to_string(result.rejected.size()) + " of " +
                             std::to_string(keep.size()) + " samples" +
                             (result.rejected.empty() ? "" : " (residual farther than " + format(limit_nT) +
                                                                 " nT from the median)") + stop;
  }
  return result;
}

}  // namespace mgtcal::stage1
