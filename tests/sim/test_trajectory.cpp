#include "sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ideal_world.hpp"

namespace mgtcal::sim {
namespace {

using test_world::moving_plan;

// A closed-form precession: C(t) = Rz(a t) Rx(b t), whose body rate is
//   w(t) = a Rx(b t)^T e_z + b e_x
// (dC/dt = C (Rx^T [e_z] Rx a + [e_x] b)): the rate turns in the body, so successive rates do not
// commute and the Magnus step's second term matters.
constexpr double kA_rad_s = 1.0, kB_rad_s = 0.7;
Mat3 precession(double t) { return Rz(kA_rad_s * t) * Rx(kB_rad_s * t); }
Vec3 precession_rate(double t) {
  return kA_rad_s * Rx(kB_rad_s * t).transpose() * Vec3::UnitZ() + kB_rad_s * Vec3::UnitX();
}

double integration_error_rad(double duration_s, std::size_t steps) {
  const double h = duration_s / static_cast<double>(steps);
  Mat3 C = precession(0.0);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t0 = static_cast<double>(k) * h;
    C = C * so3_exp(magnus4_step_rad(precession_rate(t0 + kGaussLow * h), precession_rate(t0 + kGaussHigh * h), h));
  }
  return rotation_angle_rad(precession(duration_s).transpose() * C);
}

TEST(Trajectory, MagnusStepIsFourthOrderAgainstAClosedFormPrecession) {
  // |w| = sqrt(a^2 + b^2) is constant; |dw/dt| = a b. At the tumble's grid, h W = kTumbleStepRad.
  const double W = std::hypot(kA_rad_s, kB_rad_s);
  const double duration_s = 100.0;
  const auto steps = static_cast<std::size_t>(std::ceil(duration_s * W / kTumbleStepRad));
  const double e1 = integration_error_rad(duration_s, steps);
  const double e2 = integration_error_rad(duration_s, 2 * steps);
  // Fourth order: halving h divides the error by 16 (12 to 20 allows the next order's share).
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  // The bound stated in sim/trajectory.hpp: 1e-9 rad per second of record.
  EXPECT_LT(e1, 1e-9 * duration_s) << e1;
}

TEST(Trajectory, MagnusStepIsExactForAConstantRate) {
  const Vec3 w(0.3, -0.2, 0.9);
  const double h = 0.37;
  EXPECT_LT((magnus4_step_rad(w, w, h) - w * h).norm(), 1e-16);
}

// The stated rate is the attitude's derivative: a central difference of the attitude over 2 eps
// agrees with it to eps^2 / 6 |d2w/dt2| plus rounding (1e-16 / eps).
void expect_rate_is_derivative(const Trajectory& trajectory, double max_second_derivative) {
  const double eps = 1e-4;
  const double tolerance = eps * eps / 6.0 * max_second_derivative + 1e-10;
  for (double t = 0.05; t < trajectory.duration_s(); t += trajectory.duration_s() / 97.0) {
    const Mat3 before = trajectory.at(t - eps).C_nav_ins, after = trajectory.at(t + eps).C_nav_ins;
    const Vec3 difference = so3_log(before.transpose() * after) / (2.0 * eps);
    EXPECT_LT((difference - trajectory.at(t).omega_ins_rad_s).norm(), tolerance) << "t = " << t;
  }
}

TEST(Trajectory, ContinuousTurnsEachAxisAtTheTableRate) {
  const double rate_deg_s = 20.0;
  RandomStream rng(StreamId{1, 0, 0}, 1);
  const Mat3 R_ins_array = Rx(0.1) * Rz(-0.2);
  const Trajectory t = realize_trajectory(moving_plan(ContinuousMotion{rate_deg_s}, 36.0, 100.0), R_ins_array, rng);
  // Axis z first, for 36 / 2 s (no mounting tilt by default): the array turns about nav up by rate * t.
  for (double time_s : {0.0, 1.0, 7.5, 17.9}) {
    const MotionState s = t.at(time_s);
    EXPECT_EQ(s.sweep, 0);
    const Mat3 C_nav_array = s.C_nav_ins * R_ins_array;
    EXPECT_LT(rotation_angle_rad(C_nav_array.transpose() * Rz(deg_to_rad(rate_deg_s * time_s))), 1e-12);
    EXPECT_NEAR(s.omega_ins_rad_s.norm(), deg_to_rad(rate_deg_s), 1e-15);
  }
  EXPECT_EQ(t.at(18.1).sweep, 1);
  expect_rate_is_derivative(t, 0.0);
}

// Alternate: the second axis turns the other way, nav up at -rate; the rates stay the derivative.
TEST(Trajectory, ContinuousAlternateTurnsEverySecondAxisBack) {
  const double rate_deg_s = 20.0;
  RandomStream rng(StreamId{1, 0, 0}, 1);
  const Trajectory t =
      realize_trajectory(moving_plan(ContinuousMotion{rate_deg_s, true}, 36.0, 100.0), Mat3::Identity(), rng);
  const auto nav_rate = [&](double time_s) {
    const MotionState s = t.at(time_s);
    return Vec3(s.C_nav_ins * s.omega_ins_rad_s);
  };
  EXPECT_LT((nav_rate(5.0) - Vec3::UnitZ() * deg_to_rad(rate_deg_s)).norm(), 1e-15);
  EXPECT_LT((nav_rate(25.0) + Vec3::UnitZ() * deg_to_rad(rate_deg_s)).norm(), 1e-15);
  expect_rate_is_derivative(t, 0.0);
}

TEST(Trajectory, TumbleHasItsRmsRateAndBandwidthAndIntegratesItsRates) {
  const TumbleMotion m{40.0, 0.5};
  const double duration_s = 4000.0;
  RandomStream rng(StreamId{2, 0, 0}, 1);
  const Trajectory t = realize_trajectory(moving_plan(m, duration_s, 100.0), Mat3::Identity(), rng);
  double sum_square = 0.0;
  const std::size_t n = 200000;
  for (std::size_t k = 0; k < n; ++k)
    sum_square += t.at(duration_s * static_cast<double>(k) / n).omega_ins_rad_s.squaredNorm();
  // Over many periods of the slowest likely tone the mean square is the tones' sum; what is left
  // is the cross terms, of order 1 / (bandwidth T) = 5e-4 of it, and the slow tones' part.
  EXPECT_NEAR(rad_to_deg(std::sqrt(sum_square / n)), m.rms_rate_deg_per_s, 0.05 * m.rms_rate_deg_per_s);
  // Each axis rate is a sum of kTumbleTones sinusoids below the bandwidth: |w| <= W = sqrt(3) M a,
  // |dw/dt| <= W 2 pi bandwidth, |d2w/dt2| <= W (2 pi bandwidth)^2; the difference's error also
  // has the commutator of the rates, |w| |dw/dt|: W (2 pi bandwidth + W)^2 bounds both.
  const double a = deg_to_rad(m.rms_rate_deg_per_s) * std::sqrt(2.0 / (3.0 * TumbleMotion::kTumbleTones));
  const double max_rate = std::sqrt(3.0) * TumbleMotion::kTumbleTones * a;
  expect_rate_is_derivative(t, max_rate * std::pow(2.0 * kPi * m.bandwidth_Hz + max_rate, 2));
}

TEST(Trajectory, TumbleAttitudeAgreesWithAFinerIntegration) {
  const TumbleMotion m{30.0, 1.0};
  const double duration_s = 100.0;
  RandomStream rng(StreamId{3, 0, 0}, 1);
  const Trajectory t = realize_trajectory(moving_plan(m, duration_s, 100.0), Mat3::Identity(), rng);
  // Integrate the trajectory's own rates with steps 16 times finer (an error 65536 times smaller).
  const std::size_t steps = 160000;
  const double h = duration_s / steps;
  Mat3 C = t.at(0.0).C_nav_ins;
  for (std::size_t k = 0; k < steps; ++k) {
    const double t0 = static_cast<double>(k) * h;
    C = C * so3_exp(magnus4_step_rad(t.at(t0 + kGaussLow * h).omega_ins_rad_s,
                                     t.at(t0 + kGaussHigh * h).omega_ins_rad_s, h));
  }
  EXPECT_LT(rotation_angle_rad(t.at(duration_s).C_nav_ins.transpose() * C), 1e-9 * duration_s);
}

TEST(Trajectory, ManoeuvresSwingOnFourHeadingsAlongTheTrack) {
  ManoeuvreMotion m;
  m.speed_m_per_s = 50.0;
  m.track_azimuth_deg = 90.0;  // east
  RandomStream rng(StreamId{4, 0, 0}, 1);
  const ExperimentPlan plan = moving_plan(m, 0.0, 100.0);
  const Trajectory t = realize_trajectory(plan, Mat3::Identity(), rng);
  EXPECT_DOUBLE_EQ(t.duration_s(), 4 * 2 * 18.0 + 3 * 20.0);
  // A quarter period into the first roll: roll at its amplitude, heading north (yaw 0).
  InsAttitudeDeg a = attitude_from_C_nav_ins(t.at(1.5).C_nav_ins);
  EXPECT_NEAR(a.roll_deg, 10.0, 1e-9);
  EXPECT_NEAR(a.yaw_deg, 0.0, 1e-9);
  // A quarter period into the first pitch, then into the first yaw swing.
  a = attitude_from_C_nav_ins(t.at(12.0 + 1.5).C_nav_ins);
  EXPECT_NEAR(a.pitch_deg, 5.0, 1e-9);
  a = attitude_from_C_nav_ins(t.at(24.0 + 1.5).C_nav_ins);
  EXPECT_NEAR(a.yaw_deg, 5.0, 1e-9);
  // After the first turn, heading east: yaw -90 (yaw = -heading); the third heading's sweep is 2.
  const double second_heading_s = 36.0 + 20.0;
  a = attitude_from_C_nav_ins(t.at(second_heading_s).C_nav_ins);
  EXPECT_NEAR(a.yaw_deg, -90.0, 1e-9);
  EXPECT_EQ(t.at(second_heading_s).sweep, 1);
  EXPECT_EQ(t.at(2 * second_heading_s + 1.0).sweep, 2);
  // Half-way through, the array passes its center; it moves east at the speed.
  EXPECT_LT((t.at(0.5 * t.duration_s()).center_nav_m - plan.center_nav_m).norm(), 1e-9);
  EXPECT_NEAR((t.at(10.0).center_nav_m - t.at(0.0).center_nav_m).x(), 500.0, 1e-9);
  // Rates: each Euler angle's rate peaks at A w (w = 2 pi / P, the roll's the largest), its
  // second derivative at A w^3; the body rate's frame turns at most at that peak, so
  // peak (w + peak)^2 per angle bounds the difference's error (the turns are slower).
  const double w = 2.0 * kPi / 6.0, peak = deg_to_rad(10.0) * w;
  expect_rate_is_derivative(t, 3.0 * peak * std::pow(w + peak, 2));
}

}  // namespace
}  // namespace mgtcal::sim
