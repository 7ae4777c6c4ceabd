#pragma once
// Synthetic stage-2 and stage-3 data from a known truth, for the estimator tests (independent of
// the sim library on purpose: the tests check the estimators against the model in its plainest
// form, B_array_i = C_nav_array_i^T B_nav with C_nav_array_i = C_nav_ins_i R_ins_array).
//
// Poses follow the turntable of sim/plans.hpp: the table axis is nav up, a sweep about array
// axis a mounts the array with a up (M_z = I, M_x = Ry(-90 deg), M_y = Rx(+90 deg)) and turns it
// through 360 deg. Stage-3 tests use the x and z sweeps only: with y up the INS pitch is 90 deg,
// the gimbal lock of C_nav_ins = Rz Rx Ry.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/frames.hpp"
#include "estimators/inputs.hpp"
#include "estimators/solver/least_squares.hpp"

namespace mgtcal::synthetic {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

/// A northern mid-latitude field, ENU: 28000 nT north, 40000 nT down.
inline Vec3 field_nav_nT() { return Vec3(0.0, 28000.0, -40000.0); }

inline Mat3 rotation_deg(double x_deg, double y_deg, double z_deg) {
  return so3_exp(Vec3(deg_to_rad(x_deg), deg_to_rad(y_deg), deg_to_rad(z_deg)));
}
/// Stage-3 truth: a few degrees.
inline Mat3 true_R_ins_array() { return rotation_deg(2.0, -3.0, 1.5); }
/// Stage-2 truth: about half a degree.
inline Mat3 true_R_array_sensor() { return rotation_deg(0.4, -0.3, 0.5); }

struct Pose {
  Mat3 C_nav_array;
  int sweep = 0;
};

inline Mat3 mounting(char axis) {
  switch (axis) {
    case 'x':
      return Ry(deg_to_rad(-90.0));
    case 'y':
      return Rx(deg_to_rad(90.0));
    default:
      return Mat3::Identity();
  }
}

/// One 360-degree sweep per character of `axes` ("zx", "xyz"), table step step_deg.
inline std::vector<Pose> sweeps(const std::string& axes, double step_deg) {
  std::vector<Pose> poses;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    for (double angle = 0.0; angle < 360.0 - 1e-9; angle += step_deg)
      poses.push_back({Rz(deg_to_rad(angle)) * mounting(axes[k]), static_cast<int>(k)});
  }
  return poses;
}

/// Haar-random attitudes (from normalised Gaussian quaternions), each its own sweep index -1.
inline std::vector<Pose> random_poses(std::size_t count, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::vector<Pose> poses;
  while (poses.size() < count) {
    // Drawn last component first, as GCC evaluated the constructor's arguments when the tests'
    // tolerances were set: C++ leaves that order unspecified, so it is spelled out.
    const double qz = normal(rng), qy = normal(rng), qx = normal(rng), qw = normal(rng);
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    const Mat3 C = q.normalized().toRotationMatrix();
    if (std::abs(attitude_from_C_nav_ins(C).pitch_deg) < 70.0) poses.push_back({C, -1});
  }
  return poses;
}

inline Vec3 gaussian(double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, sigma);
  // Drawn last component first, as GCC evaluated the constructor's arguments when the tests'
  // tolerances were set: C++ leaves that order unspecified, so it is spelled out.
  const double z = normal(rng), y = normal(rng), x = normal(rng);
  return Vec3(x, y, z);
}

/// Sensor 1 and sensor v see the same field: B_1 = C^T B_nav, B_v = R_array_sensor^T B_1, each
/// with independent Gaussian noise of noise_nT per component.
inline InterSensorData inter_sensor(const std::vector<Pose>& poses, const Mat3& R_array_sensor, double noise_nT,
                                    std::mt19937_64& rng) {
  InterSensorData data;
  for (const Pose& p : poses) {
    const Vec3 B_1 = p.C_nav_array.transpose() * field_nav_nT();
    data.B_reference_nT.push_back(B_1 + gaussian(noise_nT, rng));
    data.B_sensor_nT.push_back(R_array_sensor.transpose() * B_1 + gaussian(noise_nT, rng));
  }
  return data;
}

/// B_array_i = C_nav_array_i^T B_nav + noise; the INS reports C_nav_ins_i = C_nav_array_i R^T,
/// each angle with Gaussian noise of attitude_noise_deg. B_nav_nT is filled when with_field.
inline InsData ins(const std::vector<Pose>& poses, const Mat3& R_ins_array, double noise_nT, double attitude_noise_deg,
                   std::mt19937_64& rng, bool with_field = false, const Vec3& B_nav_nT = field_nav_nT()) {
  std::normal_distribution<double> attitude_noise(0.0, attitude_noise_deg);
  InsData data;
  for (const Pose& p : poses) {
    InsAttitudeDeg a = attitude_from_C_nav_ins(p.C_nav_array * R_ins_array.transpose());
    if (attitude_noise_deg > 0.0) {
      a.roll_deg += attitude_noise(rng);
      a.pitch_deg += attitude_noise(rng);
      a.yaw_deg += attitude_noise(rng);
    }
    data.ins_deg.push_back(a);
    data.B_array_nT.push_back(p.C_nav_array.transpose() * B_nav_nT + gaussian(noise_nT, rng));
    data.sweep.push_back(p.sweep);
  }
  if (with_field) data.B_nav_nT = B_nav_nT;
  return data;
}

inline std::vector<std::size_t> permutation(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

template <class T>
std::vector<T> permuted(const std::vector<T>& values, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  for (std::size_t i : order) out.push_back(values[i]);
  return out;
}

inline InterSensorData shuffled(const InterSensorData& d, std::uint64_t seed) {
  const auto order = permutation(d.B_sensor_nT.size(), seed);
  InterSensorData out;
  out.B_reference_nT = permuted(d.B_reference_nT, order);
  out.B_sensor_nT = permuted(d.B_sensor_nT, order);
  return out;
}

inline InsData shuffled(const InsData& d, std::uint64_t seed) {
  const auto order = permutation(d.B_array_nT.size(), seed);
  InsData out = d;
  out.B_array_nT = permuted(d.B_array_nT, order);
  out.ins_deg = permuted(d.ins_deg, order);
  out.sweep = permuted(d.sweep, order);
  return out;
}

inline double angle_between(const Mat3& A, const Mat3& B) { return rotation_angle_rad(A * B.transpose()); }

/// Distance of R from R_ref in standard deviations, w^T P^-1 w with w = log(R R_ref^T) and P the
/// predicted covariance of the left rotation vector. Two answers "at the same minimum" are within
/// kSameMinimum of each other: far below the statistical spread (1), far above what the
/// solvers' tolerances leave.
constexpr double kSameMinimum = 1e-3;
inline double mahalanobis(const Mat3& R, const Mat3& R_ref, const Eigen::MatrixXd& P) {
  const Vec3 w = so3_log(R * R_ref.transpose());
  return std::sqrt(w.dot(Eigen::Matrix3d(P).ldlt().solve(w)));
}
/// An answer d standard deviations from the least-squares minimum raises the residual sum of
/// squares by sigma^2 d^2, against sigma^2 (m - n) at the minimum: the cost's relative excess is
/// d^2 / (m - n).
inline double same_minimum_cost_tolerance(std::size_t residuals, std::size_t parameters) {
  return kSameMinimum * kSameMinimum / static_cast<double>(residuals - parameters);
}

/// Checks a model's analytic Jacobian against central differences and against Ceres' automatic
/// derivatives at x. Central differences with step h have truncation error ~ h^2 |f'''| / 6 and
/// round-off ~ eps |f| / h; h = eps^(1/3) (scaled) balances them at ~ eps^(2/3) relative.
template <class Model>
void expect_jacobians_agree(const Model& model, const Eigen::VectorXd& x) {
  SolverOptions automatic_options;
  automatic_options.backend = Backend::CeresAutoDiff;
  const Linearization analytic = linearize(model, x);
  const Linearization automatic = linearize(model, x, automatic_options);
  ASSERT_TRUE(analytic.finite);
  ASSERT_TRUE(automatic.finite);
  const double J_scale = automatic.jacobian.cwiseAbs().maxCoeff();
  // Automatic and analytic derivatives are the same formula up to rounding, row by row.
  for (Eigen::Index i = 0; i < automatic.jacobian.rows(); ++i) {
    const double row_norm = automatic.jacobian.row(i).norm();
    EXPECT_LE((analytic.jacobian.row(i) - automatic.jacobian.row(i)).norm(), 16 * kEpsilon * row_norm) << "row " << i;
  }
  EXPECT_LE((analytic.residuals - automatic.residuals).cwiseAbs().maxCoeff(),
            1e3 * kEpsilon * automatic.residuals.cwiseAbs().maxCoeff());

  const double h_relative = std::cbrt(kEpsilon);
  Eigen::MatrixXd numeric(analytic.jacobian.rows(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = h_relative * std::max(1.0, std::abs(x(k)));
    Eigen::VectorXd plus = x, minus = x;
    plus(k) += h;
    minus(k) -= h;
    numeric.col(k) = (linearize(model, plus).residuals - linearize(model, minus).residuals) / (2.0 * h);
  }
  const double residual_scale = std::max(automatic.residuals.cwiseAbs().maxCoeff(), J_scale);
  EXPECT_LE((analytic.jacobian - numeric).cwiseAbs().maxCoeff(), 1e2 * std::pow(kEpsilon, 2.0 / 3.0) * residual_scale);
}

/// Monte-Carlo check of a predicted rotation covariance. With P = L L^T the whitened error
/// z = L^-1 w of the left rotation vector w = log(R_est R_true^T) has E[z z^T] = I when the
/// estimator is unbiased and P right; over n trials each diagonal entry of the mean of z z^T
/// has sampling sd sqrt(2 / n), each off-diagonal one sqrt(1 / n) (z Gaussian).
class WhitenedRotationErrors {
 public:
  void add(const Mat3& R_estimate, const Mat3& R_true, const Mat3& predicted_covariance) {
    const Vec3 z = predicted_covariance.llt().matrixL().solve(so3_log(R_estimate * R_true.transpose()));
    sum_ += z * z.transpose();
    ++count_;
  }
  /// Each entry, and the trace (sum |z|^2, chi-squared with 3 n degrees of freedom, sd
  /// sqrt(6 n)), within 4 sampling standard deviations of the identity's.
  void expect_standard() const {
    ASSERT_GT(count_, 0);
    const Mat3 S = sum_ / count_;
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) {
        const double sd = std::sqrt((j == k ? 2.0 : 1.0) / count_);
        EXPECT_NEAR(S(j, k), j == k ? 1.0 : 0.0, 4.0 * sd) << "entry " << j << "," << k;
      }
    }
    EXPECT_NEAR(sum_.trace(), 3.0 * count_, 4.0 * std::sqrt(6.0 * count_));
  }

 private:
  Mat3 sum_ = Mat3::Zero();
  int count_ = 0;
};

}  // namespace mgtcal::synthetic
