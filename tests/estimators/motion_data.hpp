#pragma once
// A generator of moving single-sensor data for the gyro-aided estimators' tests (independent of
// the sim library): the body turns with smooth rates omega(t) (three tones per axis), its attitude
// stepped by the rotation of estimators/motion/intervals.hpp from the rates at both ends of each
// interval, so that noiseless data satisfy the estimators' model to rounding; the reading is
// raw_i = M^-1 C_i^T B_nav + h + noise, M = R_ins_sensor Q, and the gyro reads omega + w + noise.
#include <cmath>
#include <random>
#include <vector>

#include "core/intrinsic.hpp"
#include "estimators/inputs.hpp"
#include "estimators/motion/intervals.hpp"
#include "stage1_data.hpp"

namespace mgtcal::motion_test {

struct Truth {
  IntrinsicParams params;
  Mat3 R_ins_sensor = Mat3::Identity();
  Vec3 w_rad_s = Vec3::Zero();
};

/// The soft iron of MAGYC's simulation as one fluxgate's calibration: Q and R_ins_sensor from
/// A^-1 = R Q with A the symmetric soft iron, offsets [20, 120, 90] mG, bias [4, -5, 2] mrad/s.
inline Truth magyc_truth() {
  Mat3 A;
  A << 1.10, 0.10, 0.04, 0.10, 0.88, 0.02, 0.04, 0.02, 1.22;
  const Mat3 M = A.inverse();
  Truth t;
  pattern_factor(M.transpose() * M, &t.params.Q);
  t.R_ins_sensor = M * t.params.Q.inverse();
  t.params.h_nT = Vec3(2000.0, 12000.0, 9000.0);
  t.w_rad_s = Vec3(4e-3, -5e-3, 2e-3);
  return t;
}

/// The paper-sized errors of stage1_data.hpp, a 5-degree rotation to the gyro and a tactical bias.
inline Truth typical_truth() {
  Truth t;
  t.params = to_params(stage1_test::typical_errors());
  t.R_ins_sensor = so3_exp(Vec3(0.05, -0.07, 0.04));
  t.w_rad_s = Vec3(5e-5, -3e-5, 2e-5);
  return t;
}

struct Motion {
  int samples = 2000;
  double rate_Hz = 10.0;
  Vec3 rms_rate_rad_s = Vec3::Constant(0.5);  ///< per body axis (0 for no rotation about it)
  double fluxgate_noise_nT = 0.0;             ///< per axis
  double gyro_noise_rad_s = 0.0;              ///< per axis, per sample
};

inline IntrinsicData generate(const Truth& truth, const Motion& motion, std::mt19937_64& rng,
                              const Vec3& B_nav_nT = stage1_test::field_nT()) {
  std::uniform_real_distribution<double> frequency(0.01, 0.1), phase(0.0, 2.0 * M_PI);
  std::normal_distribution<double> normal;
  double f[3][3], p[3][3];
  for (auto& axis : f)
    for (double& v : axis) v = frequency(rng);
  for (auto& axis : p)
    for (double& v : axis) v = phase(rng);
  const auto omega = [&](double t) {
    Vec3 w;
    for (int a = 0; a < 3; ++a) {
      w[a] = 0.0;
      for (int k = 0; k < 3; ++k) w[a] += std::sin(2.0 * M_PI * f[a][k] * t + p[a][k]);
      w[a] *= motion.rms_rate_rad_s[a] * std::sqrt(2.0 / 3.0);
    }
    return w;
  };
  const Mat3 M = truth.R_ins_sensor * truth.params.Q;
  IntrinsicData data;
  IntrinsicData exact;  // true rates, for the attitude steps
  Mat3 C = stage1_test::random_attitudes(1, rng).front();
  for (int i = 0; i < motion.samples; ++i) {
    const double t = i / motion.rate_Hz;
    exact.time_s.push_back(t);
    exact.gyro_rad_s.push_back(omega(t));
    if (i > 0) C = C * motion::interval(exact, i - 1, Vec3::Zero()).R;
    Vec3 noise(normal(rng), normal(rng), normal(rng));
    data.raw_nT.push_back(M.inverse() * (C.transpose() * B_nav_nT) + truth.params.h_nT +
                          motion.fluxgate_noise_nT * noise);
    data.scalar_nT.push_back(B_nav_nT.norm());
    data.time_s.push_back(t);
    noise = Vec3(normal(rng), normal(rng), normal(rng));
    data.gyro_rad_s.push_back(exact.gyro_rad_s.back() + truth.w_rad_s + motion.gyro_noise_rad_s * noise);
  }
  return data;
}

}  // namespace mgtcal::motion_test
