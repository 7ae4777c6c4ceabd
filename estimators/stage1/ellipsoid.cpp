#include "estimators/stage1/ellipsoid.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "estimators/stage1/design.hpp"

namespace mgtcal::ellipsoid {

namespace {

constexpr std::size_t kMinSamples = 9;  // a quadric has nine degrees of freedom
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec10 = Eigen::Matrix<double, 10, 1>;
using stage1::format;

/// v1^T C1 v1 = 4 J - I^2 for v1 = (A11, A22, A33, 2 A12, 2 A13, 2 A23) in the order of eq. (12).
Mat6 constraint_matrix() {
  Mat6 C = Mat6::Zero();
  C.topLeftCorner<3, 3>() << -1, 1, 1, 1, -1, 1, 1, 1, -1;
  C.bottomRightCorner<3, 3>() = -Mat3::Identity();
  return C;
}

double constraint(const Vec6& v1) { return v1.dot(constraint_matrix() * v1); }

/// Li and Griffiths' eigenproblem on the rows D of the normalised readings; false if no
/// eigenvector has a positive constraint.
bool fit_quadric(const Eigen::MatrixXd& D, Vec10* v) {
  const Eigen::MatrixXd D1 = D.leftCols<6>(), D2 = D.rightCols<4>();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr2(D2);
  const Eigen::MatrixXd Q2 = qr2.householderQ() * Eigen::MatrixXd::Identity(D.rows(), 4);
  const Eigen::MatrixXd D1_perp = D1 - Q2 * (Q2.transpose() * D1);  // (I - P_D2) D1
  const Mat6 schur = D1_perp.transpose() * D1_perp;                 // S11 - S12 S22^-1 S12^T
  const Eigen::EigenSolver<Mat6> eigen(constraint_matrix().inverse() * schur);
  if (eigen.info() != Eigen::Success) return false;
  // The eigenvalues are real in exact arithmetic (a semidefinite matrix times a symmetric one).
  const double tiny = std::sqrt(std::numeric_limits<double>::epsilon()) * eigen.eigenvalues().cwiseAbs().maxCoeff();
  int best = -1;
  for (int j = 0; j < 6; ++j) {
    const Vec6 v1 = eigen.eigenvectors().col(j).real();
    if (std::abs(eigen.eigenvalues()(j).imag()) > tiny) continue;
    if (constraint(v1) > 0.0 && (best < 0 || eigen.eigenvalues()(j).real() < eigen.eigenvalues()(best).real()))
      best = j;
  }
  if (best < 0) return false;
  const Vec6 v1 = eigen.eigenvectors().col(best).real();
  v->head<6>() = v1;
  v->tail<4>() = -qr2.solve(Eigen::VectorXd(D1 * v1));
  return true;
}

/// 1/2 |D v|^2 / (4 J - I^2): Li and Griffiths' objective without its normalisation.
double cost(const Eigen::MatrixXd& D, const Vec10& v) { return 0.5 * (D * v).squaredNorm() / constraint(v.head<6>()); }

/// The coefficients, in coordinates y = (Bm - mean) / scale, of the sphere |Bm| = F.
Vec10 sphere(const Vec3& mean, double scale, double F) {
  Vec10 v;  // |scale y + mean|^2 - F^2 = scale^2 |y|^2 + 2 scale mean.y + |mean|^2 - F^2
  v << scale * scale, scale * scale, scale * scale, 0, 0, 0, 2 * scale * mean, mean.squaredNorm() - F * F;
  return v;
}

IntrinsicResult fit(const IntrinsicData& data, double F, const Options& options) {
  IntrinsicResult result;
  SolveSummary& summary = result.summary;
  const Eigen::Index n = static_cast<Eigen::Index>(data.raw_nT.size());
  const stage1::NormalisedPoints normalised(data.raw_nT);
  const Vec3& mean = normalised.mean;
  const double scale = normalised.scale;
  const Eigen::MatrixXd D = stage1::ten_term_design(normalised.points);

  // Rank does not change with the normalisation; the conditioning verdict comes after the fit.
  const Eigen::VectorXd s = stage1::scaled_singular_values(D, 9);
  summary.condition_number = stage1::condition(s, 9);
  std::string why;
  if (stage1::rank_verdict(s, n, 9, options.conditioning.max_condition, &why) == Status::Unobservable) {
    summary.status = Status::Unobservable;
    summary.reason = "ten-term design of the normalised readings " + why;
    return result;
  }
  Vec10 v;
  if (!fit_quadric(D, &v)) {
    summary.status = Status::NotPositiveDefinite;
    summary.reason = "no eigenvector satisfies 4 J - I^2 > 0: the readings are not on an ellipsoid";
    return result;
  }
  // (y - c)^T A_y (y - c) = rho_y, then Bm = scale y + mean.
  const Mat3 A_y = stage1::quadratic_part(v);
  const Vec3 c = -0.5 * A_y.fullPivLu().solve(Vec3(v.segment<3>(6)));
  const double rho_y = c.dot(A_y * c) - v(9);
  const Mat3 A = A_y * (F * F / (rho_y * scale * scale));
  IntrinsicParams params;
  if (!stage1::params_from_quadric(A, scale * c + mean, &params, &summary)) return result;
  summary.iterations = 1;
  summary.initial_cost = cost(D, sphere(mean, scale, F));
  summary.final_cost = cost(D, v);
  summary.reason = "field magnitude " + format(F) + " nT (" + to_string(options.field_source) + ")";
  const std::vector<double> F_all(data.raw_nT.size(), F);
  summary.condition_number =
      stage1::judge(params, data.raw_nT, F_all, stage1::ModelOrder::Full, options.conditioning, &result).condition;
  return result;
}

}  // namespace

std::string Options::validate() const {
  if (field_source == stage1::FieldSource::Scalar)
    return "field_source must be scalar_mean or option: the ellipsoid fit takes one field magnitude";
  if (field_source == stage1::FieldSource::Option && !(std::isfinite(field_magnitude_nT) && field_magnitude_nT > 0.0))
    return "field_magnitude_nT must be positive when field_source is option";
  if (std::string problem = conditioning.validate(); !problem.empty()) return problem;
  return outliers.validate();
}

void Options::read(OptionReader& reader) {
  stage1::read_field_source(reader, "field_source", &field_source);
  reader.read("field_magnitude_nT", &field_magnitude_nT);
  conditioning.read(reader);
  outliers.read(reader);
}

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return stage1::estimate("ellipsoid", data, options.validate(), options.field_source, options.field_magnitude_nT,
                          options.outliers, kMinSamples, [&](const IntrinsicData& d, const std::vector<double>& F) {
                            return fit(d, F.front(), options);  // one magnitude for every sample
                          });
}

}  // namespace mgtcal::ellipsoid
