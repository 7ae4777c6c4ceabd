#include "estimators/stage2/integrated.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <sstream>

#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::integrated {
namespace {

IntegratedResult failure(Status status, std::string reason) {
  IntegratedResult result;
  result.summary.status = status;
  result.summary.reason = std::move(reason);
  return result;
}

/// Least squares B_1 = M Bm + c on the design [Bm^T 1], columns scaled to unit norm so that the
/// rank test and the solve see a well-scaled matrix. Returns x (M row-major, o / S) or a reason.
std::string linear_fit(const IntegratedData& data, double rank_tolerance, double scale_nT, Eigen::VectorXd* x) {
  const auto n = static_cast<Eigen::Index>(data.raw_sensor_nT.size());
  Eigen::MatrixXd X(n, 4), B(n, 3);
  for (Eigen::Index s = 0; s < n; ++s) {
    X.row(s) << data.raw_sensor_nT[s].transpose(), 1.0;
    B.row(s) = data.B_reference_nT[s].transpose();
  }
  const Eigen::Vector4d column_norm = X.colwise().norm().transpose();
  const Eigen::MatrixXd X_scaled = X * column_norm.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(X_scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector4d s = svd.singularValues();
  if (!(s(3) > rank_tolerance * s(0))) {
    std::ostringstream reason;
    reason << "the raw readings do not span three dimensions about their mean (singular values of the scaled "
              "design "
           << s.transpose() << "): M and the offset are not separable";
    return reason.str();
  }
  const Eigen::Matrix<double, 4, 3> theta = column_norm.cwiseInverse().asDiagonal() * svd.solve(B);
  const Mat3 M = theta.topRows<3>().transpose();
  const Eigen::FullPivLU<Mat3> lu(M);
  if (!lu.isInvertible()) return "the fitted linear map M is singular";
  const Vec3 o = -lu.solve(theta.row(3).transpose());
  x->resize(12);
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x->data()) = M;
  x->tail<3>() = o / scale_nT;
  return {};
}

}  // namespace

LinearModel::LinearModel(const IntegratedData& data)
    : data_(data),
      scale_nT_(rotation_fit::rms_norm(data.raw_sensor_nT)),
      weight_(std::sqrt(2.0 / static_cast<double>(data.raw_sensor_nT.size())) / scale_nT_) {}

LinearModel::Point LinearModel::point(const double* x) const {
  return {Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x), scale_nT_ * Vec3(x[9], x[10], x[11])};
}

bool LinearModel::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const Vec3 d = data_.raw_sensor_nT[block] - p.o_nT;
  Eigen::Map<Vec3> residual(r);
  residual = weight_ * (p.M * d - data_.B_reference_nT[block]);
  if (J_row_major == nullptr) return true;
  Eigen::Map<Eigen::Matrix<double, 3, 12, Eigen::RowMajor>> J(J_row_major);
  J.setZero();
  for (int j = 0; j < 3; ++j) J.block<1, 3>(j, 3 * j) = weight_ * d.transpose();
  J.rightCols<3>() = -weight_ * scale_nT_ * p.M;
  return true;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return rotation_fit::ProcrustesOptions{rank_tolerance, max_condition_number}.validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("rank_tolerance", &rank_tolerance);
  reader.read("max_condition_number", &max_condition_number);
}

IntegratedResult estimate(const IntegratedData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) return failure(Status::BadInput, problem);
  // Four samples give the twelve equations of the twelve parameters.
  if (const auto problem =
          rotation_fit::pair_problem(data.raw_sensor_nT, "raw_sensor_nT", data.B_reference_nT, "B_reference_nT", 4))
    return failure(problem->status, problem->reason);

  const LinearModel model(data);
  Eigen::VectorXd x;
  if (std::string problem = linear_fit(data, options.rank_tolerance, model.scale_nT(), &x); !problem.empty())
    return failure(Status::Unobservable, problem);

  IntegratedResult result;
  result.summary = minimize(model, options.solver, &x);
  result.params.Q = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x.data());
  result.params.h_nT = model.scale_nT() * x.tail<3>();
  SolveSummary& summary = result.summary;
  rotation_fit::scale_costs(model.scale_nT(), &summary);
  if (summary.covariance) {
    Eigen::VectorXd to_physical = Eigen::VectorXd::Ones(12);
    to_physical.tail<3>().setConstant(model.scale_nT());
    summary.covariance = Eigen::MatrixXd(to_physical.asDiagonal() * *summary.covariance * to_physical.asDiagonal());
  }
  summary.reason = "least squares, then " + summary.reason;
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::integrated
