#include "core/tensor.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

namespace mgtcal {

Mat3 tensor_cross_nT_per_m(const std::vector<Vec3>& B, double d) {
  const Vec3 dx = (B[0] - B[2]) / d;  // dB/dx, from S1 - S3
  const Vec3 dy = (B[1] - B[3]) / d;  // dB/dy, from S2 - S4
  Mat3 G;
  G << dx.x(), dx.y(), dx.z(), dx.y(), dy.y(), dy.z(), dx.z(), dy.z(), -(dx.x() + dy.y());
  return G;
}

Mat3 tensor_least_squares_nT_per_m(const std::vector<Vec3>& B, const std::vector<Vec3>& r) {
  // Unknowns: B0 (3) and g = (Gxx, Gxy, Gxz, Gyy, Gyz), Gzz = -Gxx - Gyy.
  const Eigen::Index n = static_cast<Eigen::Index>(B.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n, 8);
  Eigen::VectorXd y(3 * n);
  for (Eigen::Index v = 0; v < n; ++v) {
    const Vec3& p = r[static_cast<std::size_t>(v)];
    const Eigen::Index row = 3 * v;
    A.block<3, 3>(row, 0).setIdentity();
    // B_x = B0x + Gxx x + Gxy y + Gxz z
    A(row, 3) = p.x();
    A(row, 4) = p.y();
    A(row, 5) = p.z();
    // B_y = B0y + Gxy x + Gyy y + Gyz z
    A(row + 1, 4) = p.x();
    A(row + 1, 6) = p.y();
    A(row + 1, 7) = p.z();
    // B_z = B0z + Gxz x + Gyz y - (Gxx + Gyy) z
    A(row + 2, 5) = p.x();
    A(row + 2, 7) = p.y();
    A(row + 2, 3) = -p.z();
    A(row + 2, 6) = -p.z();
    y.segment<3>(row) = B[static_cast<std::size_t>(v)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 8) return Mat3::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::VectorXd x = qr.solve(y);
  Mat3 G;
  G << x(3), x(4), x(5), x(4), x(6), x(7), x(5), x(7), -(x(3) + x(6));
  return G;
}

GradientTensor::GradientTensor(const ArrayGeometry& geometry)
    : geometry_(geometry), cross_baseline_m_(geometry.cross_baseline_m()) {}

Mat3 GradientTensor::operator()(const std::vector<Vec3>& B) const {
  if (std::isfinite(cross_baseline_m_)) return tensor_cross_nT_per_m(B, cross_baseline_m_);
  return tensor_least_squares_nT_per_m(B, geometry_.position_array_m);
}

Mat3 gradient_tensor_nT_per_m(const std::vector<Vec3>& B, const ArrayGeometry& geometry) {
  return GradientTensor(geometry)(B);
}

Vec3 dipole_offset_m(const Mat3& G, const Vec3& B_anomaly_nT) {
  const Eigen::FullPivLU<Mat3> lu(G);
  if (!lu.isInvertible()) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  return 3.0 * lu.solve(B_anomaly_nT);
}

}  // namespace mgtcal
