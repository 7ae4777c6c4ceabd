#include "sim/gyro.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mgtcal::sim {
namespace {

GyroSpec spec(double bias_deg_h, double scale, double noise_deg_rh, double walk) {
  GyroSpec g;
  g.bias_deg_per_h = Spread::fixed(bias_deg_h);
  g.scale_error = Spread::fixed(scale);
  g.noise_deg_per_sqrt_h = Spread::fixed(noise_deg_rh);
  g.bias_walk_deg_per_h_per_sqrt_h = Spread::fixed(walk);
  return g;
}

TEST(Gyro, NoiselessReadingIsScaledRatePlusBias) {
  RandomStream rng(StreamId{1, 0, 0}, 0);
  const GyroErrors e = draw_gyro_errors(spec(36.0, 2e-3, 0.0, 0.0), rng);
  // 36 deg/h = 0.01 deg/s.
  EXPECT_NEAR(e.bias_rad_s.x(), deg_to_rad(0.01), 1e-18);
  GyroTriad gyro(e, 0.01);
  const Vec3 w(0.5, -1.0, 2.0);
  EXPECT_LT((gyro.read(w, rng) - (1.002 * w + e.bias_rad_s)).norm(), 1e-15);
}

TEST(Gyro, WhiteNoiseHasTheAngleRandomWalksSd) {
  // N deg / sqrt(h) read every dt is N (pi / 180) / 60 / sqrt(dt) rad/s per reading.
  const double N_deg_rh = 0.5, dt_s = 0.01;
  RandomStream rng(StreamId{2, 0, 0}, 0);
  GyroTriad gyro(draw_gyro_errors(spec(0.0, 0.0, N_deg_rh, 0.0), rng), dt_s);
  const int n = 40000;
  double sum = 0.0, sum_square = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec3 r = gyro.read(Vec3::Zero(), rng);
    sum += r.sum();
    sum_square += r.squaredNorm();
  }
  const double sd_expected = deg_to_rad(N_deg_rh) / 60.0 / std::sqrt(dt_s);
  const double sd = std::sqrt(sum_square / (3.0 * n));
  // The sample sd of 3n normals is within 5 of its own sd, sd / sqrt(6 n), almost surely; the mean
  // within 5 sd / sqrt(3 n).
  EXPECT_NEAR(sd, sd_expected, 5.0 * sd_expected / std::sqrt(6.0 * n));
  EXPECT_NEAR(sum / (3.0 * n), 0.0, 5.0 * sd_expected / std::sqrt(3.0 * n));
}

TEST(Gyro, BiasWalksWithTheRandomWalksSd) {
  // After n readings dt apart, the bias has moved by K sqrt(n dt) (sd per axis).
  const double K = 10.0, dt_s = 0.1;
  const int n = 100, triads = 3000;
  double sum_square = 0.0;
  for (int i = 0; i < triads; ++i) {
    RandomStream rng(StreamId{3, 0, static_cast<std::uint64_t>(i)}, 0);
    GyroTriad gyro(draw_gyro_errors(spec(0.0, 0.0, 0.0, K), rng), dt_s);
    Vec3 last = Vec3::Zero();
    for (int k = 0; k <= n; ++k) last = gyro.read(Vec3::Zero(), rng);
    sum_square += last.squaredNorm();
  }
  const double sd_expected = deg_to_rad(K) / (3600.0 * 60.0) * std::sqrt(n * dt_s);
  const double sd = std::sqrt(sum_square / (3.0 * triads));
  EXPECT_NEAR(sd, sd_expected, 5.0 * sd_expected / std::sqrt(6.0 * triads));
}

TEST(Gyro, SpecRefusesNegativeNoise) {
  EXPECT_NE(spec(0.0, 0.0, -1.0, 0.0).validate().find("noise_deg_per_sqrt_h"), std::string::npos);
  EXPECT_NE(spec(0.0, 0.0, 0.0, -1.0).validate().find("bias_walk"), std::string::npos);
  EXPECT_EQ(spec(1.0, 1e-3, 0.1, 0.1).validate(), "");
}

}  // namespace
}  // namespace mgtcal::sim
