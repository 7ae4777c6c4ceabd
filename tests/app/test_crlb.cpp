// The Cramer-Rao bounds against Monte-Carlo runs of estimators that are efficient for the same
// models: maximum likelihood for stage 1, Procrustes for stage 2. Their mean squared error must
// match the bound to within the Monte-Carlo error of a variance (sqrt(2 / trials) relative).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "app/crlb.hpp"
#include "estimators/stage1/ml.hpp"
#include "estimators/stage2/kabsch.hpp"
#include "sim/random.hpp"

namespace mgtcal::app {
namespace {

constexpr int kTrials = 300;
// Four standard errors of a variance estimated from kTrials values (chi-square, relative sd
// sqrt(2 / n)), for a check repeated over a handful of parameters.
const double kTolerance = 4.0 * std::sqrt(2.0 / kTrials);

/// Field directions of three 360-degree sweeps (about x, y, z) in 30-degree steps, |B| = 50 uT.
std::vector<Vec3> sweep_fields() {
  const Vec3 B_nav(0.0, 30000.0, -40000.0);
  std::vector<Vec3> out;
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < 12; ++k) {
      const double a = deg_to_rad(30.0 * k);
      const Mat3 C = axis == 0 ? Rx(a) : axis == 1 ? Ry(a) : Rz(a);
      out.push_back(C.transpose() * B_nav);
    }
  }
  return out;
}

Vec3 normal3(sim::RandomStream& rng) {
  Vec3 v;
  rng.fill_normal(v.data(), 3);
  return v;
}

TEST(Crlb, IntrinsicBoundMatchesMaximumLikelihood) {
  IntrinsicErrors e;
  e.alpha_rad = deg_to_rad(0.1);
  e.beta_rad = deg_to_rad(-0.05);
  e.gamma_rad = deg_to_rad(0.08);
  e.scale = Vec3(1.002, 0.998, 1.001);
  e.offset_nT = Vec3(40.0, -25.0, 60.0);
  const IntrinsicParams truth = to_params(e);
  const double fluxgate_nT = 2.0, scalar_nT = 1.0;
  const std::vector<Vec3> fields = sweep_fields();

  sim::RandomStream rng(sim::StreamId{11, 0, 0}, 0);
  Eigen::Matrix<double, 9, 1> squared = Eigen::Matrix<double, 9, 1>::Zero();
  std::optional<IntrinsicBound> bound;
  int converged = 0;
  for (int t = 0; t < kTrials; ++t) {
    IntrinsicData data;
    for (const Vec3& b : fields) {
      data.raw_nT.push_back(truth.distort(b) + fluxgate_nT * normal3(rng));
      data.scalar_nT.push_back(b.norm() + scalar_nT * rng.normal());
    }
    if (t == 0) bound = intrinsic_bound(data, truth, fluxgate_nT, scalar_nT);
    const IntrinsicResult r = ml::estimate(data);
    if (!r.summary.usable()) continue;
    ++converged;
    const IntrinsicErrors x = to_errors(r.params);
    Eigen::Matrix<double, 9, 1> d;
    d << x.offset_nT - e.offset_nT, x.scale - e.scale, x.alpha_rad - e.alpha_rad, x.beta_rad - e.beta_rad,
        x.gamma_rad - e.gamma_rad;
    squared += d.cwiseAbs2();
  }
  ASSERT_TRUE(bound.has_value());
  ASSERT_EQ(converged, kTrials);
  Eigen::Matrix<double, 9, 1> b;
  b << bound->offset_var_nT2, bound->scale_var, bound->angle_var_rad2;
  for (int j = 0; j < 9; ++j) {
    const double ratio = squared(j) / kTrials / b(j);
    EXPECT_NEAR(ratio, 1.0, kTolerance) << "parameter " << j;
  }
}

TEST(Crlb, InterSensorBoundMatchesProcrustes) {
  const Mat3 R_true = so3_exp(deg_to_rad(1.0) * Vec3(0.3, -0.8, 0.5).normalized());
  const double noise_nT = 3.0;
  const std::vector<Vec3> fields = sweep_fields();
  sim::RandomStream rng(sim::StreamId{12, 0, 0}, 0);
  double squared = 0.0;
  double bound = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    InterSensorData data;
    for (const Vec3& b : fields) {
      data.B_reference_nT.push_back(b + noise_nT * normal3(rng));
      data.B_sensor_nT.push_back(R_true.transpose() * b + noise_nT * normal3(rng));
    }
    if (t == 0) bound = inter_sensor_bound(data, R_true, Mat3::Identity(), Mat3::Identity(), noise_nT, noise_nT);
    const RotationResult r = kabsch::estimate(data);
    ASSERT_TRUE(r.summary.usable());
    squared += std::pow(rotation_angle_rad(r.R * R_true.transpose()), 2);
  }
  EXPECT_NEAR(squared / kTrials / bound, 1.0, kTolerance);
}

TEST(Crlb, InsBoundFallsWithAttitudeNoiseAndNeedsTwoAxes) {
  std::vector<InsAttitudeDeg> two_axes, one_axis;
  InsData data, flat;
  for (int k = 0; k < 36; ++k) {
    const InsAttitudeDeg yaw{0.0, 0.0, 10.0 * k}, roll{10.0 * k, 0.0, 0.0};
    for (const auto& a : {yaw, roll}) {
      two_axes.push_back(a);
      data.B_array_nT.push_back(C_nav_ins_from_attitude(a).transpose() * Vec3(0, 3e4, -4e4));
    }
    one_axis.push_back(yaw);
    flat.B_array_nT.push_back(C_nav_ins_from_attitude(yaw).transpose() * Vec3(0, 3e4, -4e4));
  }
  const Vec3 B_nav(0, 3e4, -4e4);
  const Mat3 cov = Mat3::Identity();
  const double coarse = ins_bound(data, two_axes, Mat3::Identity(), B_nav, cov, {0.2, 0.2, 0.2});
  const double fine = ins_bound(data, two_axes, Mat3::Identity(), B_nav, cov, {0.02, 0.02, 0.02});
  ASSERT_TRUE(std::isfinite(coarse));
  // Attitude noise dominates the fluxgate's (|B| 0.2 deg = 175 nT against 1 nT): the variance
  // bound scales nearly with the attitude variance.
  EXPECT_NEAR(coarse / fine, 100.0, 10.0);
  // One rotation axis leaves the rotation about it unconstrained: no bound.
  EXPECT_TRUE(std::isnan(ins_bound(flat, one_axis, Mat3::Identity(), B_nav, cov, {0.2, 0.2, 0.2})));
}

}  // namespace
}  // namespace mgtcal::app
