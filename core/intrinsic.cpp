#include "core/intrinsic.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

namespace mgtcal {

Vec3 IntrinsicParams::distort(const Vec3& B_sensor_nT) const { return Q.inverse() * B_sensor_nT + h_nT; }

Mat3 sensing_axes(const IntrinsicErrors& e) {
  Mat3 T;
  T << std::cos(e.alpha_rad), 0.0, std::sin(e.alpha_rad), std::sin(e.gamma_rad) * std::cos(e.beta_rad),
      std::cos(e.gamma_rad) * std::cos(e.beta_rad), std::sin(e.beta_rad), 0.0, 0.0, 1.0;
  return T;
}

IntrinsicParams to_params(const IntrinsicErrors& e) {
  IntrinsicParams p;
  p.Q = (e.scale.asDiagonal() * sensing_axes(e)).inverse();
  // The inverse keeps the pattern exactly in theory; clear rounding noise in the zero slots.
  p.Q(0, 1) = p.Q(2, 0) = p.Q(2, 1) = 0.0;
  p.h_nT = e.offset_nT;
  return p;
}

IntrinsicErrors to_errors(const IntrinsicParams& p) {
  const Mat3 KT = p.Q.inverse();
  IntrinsicErrors e;
  e.scale = KT.rowwise().norm();
  const Vec3 x_m = KT.row(0).transpose() / e.scale(0);
  const Vec3 y_m = KT.row(1).transpose() / e.scale(1);
  e.alpha_rad = std::atan2(x_m.z(), x_m.x());
  e.beta_rad = std::asin(y_m.z());
  e.gamma_rad = std::atan2(y_m.x(), y_m.y());
  e.offset_nT = p.h_nT;
  return e;
}

double pattern_violation(const Mat3& Q) {
  const double off = std::max({std::abs(Q(0, 1)), std::abs(Q(2, 0)), std::abs(Q(2, 1))});
  return off / Q.norm();
}

bool pattern_factor(const Mat3& A, Mat3* Q) {
  // P reorders (x, y, z) to (y, x, z); with A' = P A P^T = U^T U (U upper triangular),
  // Q = P^T U P has the pattern of eq. (8).
  Mat3 P;
  P << 0, 1, 0, 1, 0, 0, 0, 0, 1;
  const Mat3 A_perm = P * A * P.transpose();
  Eigen::LLT<Mat3> llt(0.5 * (A_perm + A_perm.transpose()));
  if (llt.info() != Eigen::Success) return false;
  const Mat3 U = llt.matrixU();
  if (!(U.diagonal().array() > 0.0).all() || !U.allFinite()) return false;
  *Q = P.transpose() * U * P;
  return true;
}

}  // namespace mgtcal
