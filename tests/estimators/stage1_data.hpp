#pragma once
// A tiny generator of stage-1 data for the tests (independent of the sim library):
// raw_i = to_params(e).distort(R_i^T B) + fluxgate noise, scalar_i = |B| + scalar noise,
// R_i the sensor's attitude in a fixed field B (nav frame).
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/intrinsic.hpp"
#include "estimators/inputs.hpp"
#include "estimators/result.hpp"
#include "estimators/stage1/parameters.hpp"

namespace mgtcal::stage1_test {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A field of about 50000 nT (mid-latitude), nav frame.
inline Vec3 field_nT() { return Vec3(1500.0, 28000.0, -41000.0); }

/// Intrinsic errors from angles in degrees, scale factors and offsets (nT).
inline IntrinsicErrors errors_of(const Vec3& angles_deg, const Vec3& scale, const Vec3& offset_nT) {
  IntrinsicErrors e;
  e.alpha_rad = deg_to_rad(angles_deg.x());
  e.beta_rad = deg_to_rad(angles_deg.y());
  e.gamma_rad = deg_to_rad(angles_deg.z());
  e.scale = scale;
  e.offset_nT = offset_nT;
  return e;
}

/// A fluxgate with errors of the size the paper reports (about 1% scale, 1 degree, 100 nT).
inline IntrinsicErrors typical_errors() {
  return errors_of(Vec3(0.8, -1.1, 0.6), Vec3(1.012, 0.987, 1.021), Vec3(120.0, -85.0, 47.0));
}

/// The paper's plan (section 4.1): `steps` rotations of step_deg about each of the first `axes`
/// sensor axes (x, y, z); 3 axes x 12 x 30 degrees = 36 poses.
inline std::vector<Mat3> paper_plan(int axes = 3, int steps = 12, double step_deg = 30.0) {
  std::vector<Mat3> R;
  for (int axis = 0; axis < axes; ++axis) {
    for (int k = 0; k < steps; ++k) {
      const double a = deg_to_rad(step_deg * k);
      R.push_back(axis == 0 ? Rx(a) : axis == 1 ? Ry(a) : Rz(a));
    }
  }
  return R;
}

/// Attitudes uniform on SO(3) (normalised Gaussian quaternions).
inline std::vector<Mat3> random_attitudes(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::vector<Mat3> R;
  for (int i = 0; i < n; ++i) {
    // Drawn last component first, as GCC evaluated the constructor's arguments when the tests'
    // tolerances were set: C++ leaves that order unspecified, so it is spelled out.
    const double qz = normal(rng), qy = normal(rng), qx = normal(rng), qw = normal(rng);
    Eigen::Quaterniond q(qw, qx, qy, qz);
    R.push_back(q.normalized().toRotationMatrix());
  }
  return R;
}

/// Random attitudes whose field direction in the sensor frame, R^T B / |B|, lies within
/// half_angle_rad of the sensor's z axis: a recording that covers a cap of the sphere only.
inline std::vector<Mat3> cap_attitudes(int n, double half_angle_rad, std::mt19937_64& rng,
                                       const Vec3& B_nav_nT = field_nT()) {
  std::vector<Mat3> R;
  while (static_cast<int>(R.size()) < n) {
    const Mat3 candidate = random_attitudes(1, rng).front();
    if ((candidate.transpose() * B_nav_nT).normalized().z() >= std::cos(half_angle_rad)) R.push_back(candidate);
  }
  return R;
}

struct Noise {
  double fluxgate_nT = 0.0;  ///< per axis, Gaussian
  double scalar_nT = 0.0;
};

/// Data at the attitudes R (sensor to nav) in the field B_nav; field_scale[i], if given, scales
/// the field at pose i (a field of varying magnitude, as on an orbit).
inline IntrinsicData generate(const IntrinsicErrors& e, const std::vector<Mat3>& R, const Noise& noise,
                              std::mt19937_64& rng, const Vec3& B_nav_nT = field_nT(),
                              const std::vector<double>& field_scale = {}) {
  std::normal_distribution<double> normal;
  const IntrinsicParams p = to_params(e);
  IntrinsicData data;
  for (std::size_t i = 0; i < R.size(); ++i) {
    const Vec3 B = B_nav_nT * (field_scale.empty() ? 1.0 : field_scale[i]);
    // Drawn last component first, as GCC evaluated the constructor's arguments when the tests'
    // tolerances were set: C++ leaves that order unspecified, so it is spelled out.
    const double nz = normal(rng), ny = normal(rng), nx = normal(rng);
    const Vec3 n(nx, ny, nz);
    data.raw_nT.push_back(p.distort(R[i].transpose() * B) + noise.fluxgate_nT * n);
    data.scalar_nT.push_back(B.norm() + noise.scalar_nT * normal(rng));
  }
  return data;
}

/// Readings on the hyperboloid of one sheet x^2 + y^2 - z^2 = F^2, with matching scalar readings
/// F: a quadric of the right "magnitude" that no ellipsoid, hence no Q, fits.
inline IntrinsicData hyperboloid_data(std::uint64_t seed, int count = 40) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2 * kPi), height(-0.8, 0.8);
  const double F = field_nT().norm();
  IntrinsicData data;
  for (int i = 0; i < count; ++i) {
    const double t = angle(rng), z = height(rng) * F, r = std::sqrt(F * F + z * z);
    data.raw_nT.emplace_back(r * std::cos(t), r * std::sin(t), z);
    data.scalar_nT.push_back(F);
  }
  return data;
}

/// |Q - Q_true| / |Q_true| (Frobenius).
inline double relative_Q_error(const IntrinsicParams& estimate, const IntrinsicParams& truth) {
  return (estimate.Q - truth.Q).norm() / truth.Q.norm();
}

/// |h - h_true| / |h_true|.
inline double relative_h_error(const IntrinsicParams& estimate, const IntrinsicParams& truth) {
  return (estimate.h_nT - truth.h_nT).norm() / truth.h_nT.norm();
}

/// With no scalar readings an estimator must refuse (BadInput) by default and recover the truth
/// exactly from a field magnitude given as an option. Estimate: IntrinsicResult(data, Options).
template <class Options, class Estimate>
void expect_field_magnitude_option_replaces_scalars(Estimate estimate, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  IntrinsicData data = generate(typical_errors(), random_attitudes(30, rng), {}, rng);
  data.scalar_nT.assign(data.raw_nT.size(), std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(estimate(data, Options{}).summary.status, Status::BadInput);
  Options o;
  o.field_source = stage1::FieldSource::Option;
  o.field_magnitude_nT = field_nT().norm();
  const IntrinsicResult r = estimate(data, o);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(relative_Q_error(r.params, to_params(typical_errors())), 100 * r.summary.condition_number * kEps);
}

}  // namespace mgtcal::stage1_test
