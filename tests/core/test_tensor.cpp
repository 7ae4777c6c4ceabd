#include "core/tensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace mgtcal {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A symmetric traceless gradient, nT/m: what a source-free field has (paper eqs. 2 to 4).
Mat3 physical_gradient() {
  Mat3 G;
  G << 120.0, -35.0, 60.0, -35.0, -80.0, 25.0, 60.0, 25.0, -40.0;
  return G;
}

const Vec3 kB0_nT(21000.0, -3500.0, 43000.0);

/// B(r) = B0 + G^T r: a field linear in position, sampled at the sensor positions.
std::vector<Vec3> linear_field(const Mat3& G, const std::vector<Vec3>& positions_m) {
  std::vector<Vec3> B;
  for (const Vec3& r : positions_m) B.push_back(kB0_nT + G.transpose() * r);
  return B;
}

/// Differences of readings ~|B0| over a baseline d: rounding is a few eps |B0| / d.
double tensor_tol(double baseline_m) { return 64 * kEps * kB0_nT.norm() / baseline_m; }

std::vector<Vec3> five_sensors_in_3d() {
  return {Vec3(0.3, 0.0, 0.0), Vec3(0.0, 0.25, 0.05), Vec3(-0.3, 0.02, 0.0), Vec3(0.01, -0.25, -0.1),
          Vec3(0.0, 0.0, 0.4)};
}

TEST(Tensor, Equation5ExactForLinearField) {
  const double d = 0.5;
  const ArrayGeometry cross = ArrayGeometry::cross(d);
  const Mat3 G = tensor_cross_nT_per_m(linear_field(physical_gradient(), cross.position_array_m), d);
  EXPECT_LT((G - physical_gradient()).cwiseAbs().maxCoeff(), tensor_tol(d)) << G;
}

TEST(Tensor, Equation5IsSymmetricAndTraceless) {
  // Whatever the readings, eq. (5) builds a symmetric traceless matrix.
  const std::vector<Vec3> B = {Vec3(1, 2, 3), Vec3(-4, 5, 6), Vec3(7, -8, 9), Vec3(10, 11, -12)};
  const Mat3 G = tensor_cross_nT_per_m(B, 0.4);
  EXPECT_EQ(G, G.transpose());
  EXPECT_NEAR(G.trace(), 0.0, 16 * kEps * G.norm());
}

TEST(Tensor, LeastSquaresMatchesEquation5OnCross) {
  const double d = 0.5;
  const ArrayGeometry cross = ArrayGeometry::cross(d);
  const std::vector<Vec3> B = linear_field(physical_gradient(), cross.position_array_m);
  const Mat3 G_ls = tensor_least_squares_nT_per_m(B, cross.position_array_m);
  const Mat3 G_eq5 = tensor_cross_nT_per_m(B, d);
  EXPECT_LT((G_ls - G_eq5).cwiseAbs().maxCoeff(), tensor_tol(d));
}

TEST(Tensor, LeastSquaresExactForFiveSensorsIn3D) {
  const std::vector<Vec3> positions = five_sensors_in_3d();
  const Mat3 G = tensor_least_squares_nT_per_m(linear_field(physical_gradient(), positions), positions);
  EXPECT_LT((G - physical_gradient()).cwiseAbs().maxCoeff(), tensor_tol(0.25)) << G;
}

TEST(Tensor, GradientTensorUsesEquation5ForCross) {
  // Readings that no linear field produces: eq. (5) and least squares then disagree, which
  // shows which one was used.
  const ArrayGeometry cross = ArrayGeometry::cross(0.5);
  const std::vector<Vec3> B = {Vec3(100, 20, 3), Vec3(-4, 50, 6), Vec3(7, -80, 9), Vec3(10, 11, -120)};
  const Mat3 G_eq5 = tensor_cross_nT_per_m(B, 0.5);
  const Mat3 G_ls = tensor_least_squares_nT_per_m(B, cross.position_array_m);
  ASSERT_GT((G_eq5 - G_ls).norm(), 1.0);
  EXPECT_EQ(gradient_tensor_nT_per_m(B, cross), G_eq5);
  EXPECT_EQ(GradientTensor(cross)(B), G_eq5);
}

TEST(Tensor, GradientTensorUsesLeastSquaresOtherwise) {
  const ArrayGeometry geometry{five_sensors_in_3d()};
  const std::vector<Vec3> B = {Vec3(100, 20, 3), Vec3(-4, 50, 6), Vec3(7, -80, 9), Vec3(10, 11, -120), Vec3(5, 5, 5)};
  EXPECT_EQ(gradient_tensor_nT_per_m(B, geometry), tensor_least_squares_nT_per_m(B, geometry.position_array_m));
  EXPECT_EQ(GradientTensor(geometry)(B), tensor_least_squares_nT_per_m(B, geometry.position_array_m));
  const Mat3 G = gradient_tensor_nT_per_m(linear_field(physical_gradient(), geometry.position_array_m), geometry);
  EXPECT_LT((G - physical_gradient()).cwiseAbs().maxCoeff(), tensor_tol(0.25));
}

TEST(Tensor, DegenerateGeometryGivesNaN) {
  // Collinear sensors see only the derivatives along their line.
  const std::vector<Vec3> line = {Vec3(-0.3, 0, 0), Vec3(-0.1, 0, 0), Vec3(0.1, 0, 0), Vec3(0.3, 0, 0)};
  EXPECT_TRUE(tensor_least_squares_nT_per_m(linear_field(physical_gradient(), line), line).array().isNaN().all());
  const ArrayGeometry line_geometry{line};
  EXPECT_TRUE(gradient_tensor_nT_per_m(linear_field(physical_gradient(), line), line_geometry).array().isNaN().all());
  // Two sensors give six equations for eight unknowns.
  const std::vector<Vec3> pair = {Vec3(0.2, 0, 0), Vec3(0, 0.2, 0)};
  EXPECT_TRUE(tensor_least_squares_nT_per_m(linear_field(physical_gradient(), pair), pair).array().isNaN().all());
}

}  // namespace
}  // namespace mgtcal
