#include "core/frames.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace mgtcal {

Mat3 Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Mat3 Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Mat3 Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

EulerZYX euler_zyx_angles(const Mat3& R) {
  // R(2,0) = -sin(beta), R(2,1) = sin(alpha) cos(beta), R(1,0) = cos(beta) sin(gamma).
  EulerZYX e;
  e.beta_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  e.alpha_rad = std::atan2(R(2, 1), R(2, 2));
  e.gamma_rad = std::atan2(R(1, 0), R(0, 0));
  return e;
}

Mat3 C_nav_ins_from_attitude(const InsAttitudeDeg& a) {
  return Rz(deg_to_rad(a.yaw_deg)) * Rx(deg_to_rad(a.pitch_deg)) * Ry(deg_to_rad(a.roll_deg));
}

InsAttitudeDeg attitude_from_C_nav_ins(const Mat3& C) {
  // C = Rz(y) Rx(p) Ry(r): C(2,1) = sin p, C(2,0) = -cos p sin r, C(2,2) = cos p cos r,
  // C(0,1) = -sin y cos p, C(1,1) = cos y cos p.
  InsAttitudeDeg a;
  a.pitch_deg = rad_to_deg(std::asin(std::clamp(C(2, 1), -1.0, 1.0)));
  a.roll_deg = rad_to_deg(std::atan2(-C(2, 0), C(2, 2)));
  a.yaw_deg = rad_to_deg(std::atan2(-C(0, 1), C(1, 1)));
  return a;
}

double magnetic_heading_rad(const Vec3& B_ins_nT, const InsAttitudeDeg& a) {
  const Vec3 b = Rx(deg_to_rad(a.pitch_deg)) * Ry(deg_to_rad(a.roll_deg)) * B_ins_nT;
  return std::atan2(-b.x(), b.y());
}

Mat3 skew(const Vec3& w) {
  Mat3 S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Mat3 so3_exp(const Vec3& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Vec3 so3_log(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

double rotation_angle_rad(const Mat3& R) {
  // atan2 of sine and cosine stays accurate for small angles, where acos of the trace does not.
  const Vec3 axis_sin(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * axis_sin.norm(), 0.5 * (R.trace() - 1.0));
}

Mat3 nearest_rotation(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace mgtcal
