#include <gtest/gtest.h>

#include <random>

#include "estimators/registry.hpp"
#include "estimators/stage3/wahba.hpp"
#include "estimators/stage3/wahba_latency.hpp"
#include "moving_record.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

InsData record(const moving_record::Motion& m, double latency_s, double noise_nT, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return moving_record::ins(m, synthetic::true_R_ins_array(), latency_s, noise_nT, rng);
}

/// The z and x sweeps turned opposite ways: a nav-frame rate that changes, which a latency needs.
moving_record::Motion back_and_forth(double rate_deg_s = 10.0) {
  moving_record::Motion m;
  m.rate_deg_s = rate_deg_s;
  m.alternate = true;
  return m;
}

// LM on zero residuals to its parameter tolerance (test_stage3_wahba.cpp); the latency in
// seconds is that angle over the rate. The interpolation is exact for a constant rate.
double angle_tolerance() { return 10.0 * (wahba_latency::Options{}.solver.parameter_tolerance + 100.0 * kEpsilon); }
double latency_tolerance_s(const moving_record::Motion& m) { return angle_tolerance() / deg_to_rad(m.rate_deg_s); }

TEST(Stage3WahbaLatency, RecoversRotationAndLatencyFromNoiselessData) {
  for (double rate_deg_s : {2.0, 10.0, 90.0}) {
    for (double latency_s : {0.0, 0.005, -0.02}) {
      const moving_record::Motion m = back_and_forth(rate_deg_s);
      const RotationResult r = wahba_latency::estimate(record(m, latency_s, 0.0, 1));
      ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
      ASSERT_TRUE(r.time_offset_s);
      EXPECT_LT(angle_between(r.R, synthetic::true_R_ins_array()), angle_tolerance()) << rate_deg_s;
      EXPECT_NEAR(*r.time_offset_s, latency_s, latency_tolerance_s(m)) << rate_deg_s;
      ASSERT_TRUE(r.summary.covariance);
      EXPECT_EQ(r.summary.covariance->rows(), 4);
    }
  }
}

// Turned back and forth, a latency rotates the nav field by +- rate x latency about nav up, which
// the static wahba can only split between R and B_n; the delay-aware fit removes it.
TEST(Stage3WahbaLatency, StaticWahbaIsBiasedByTheLatency) {
  const moving_record::Motion m = back_and_forth();
  const double latency_s = 0.005, turned_rad = deg_to_rad(m.rate_deg_s) * latency_s;
  const InsData data = record(m, latency_s, 0.0, 2);
  const RotationResult static_fit = wahba::estimate(data);
  ASSERT_TRUE(static_fit.summary.usable()) << static_fit.summary.reason;
  EXPECT_GT(angle_between(static_fit.R, synthetic::true_R_ins_array()), 0.3 * turned_rad);
  const RotationResult aware = wahba_latency::estimate(data);
  ASSERT_TRUE(aware.summary.usable()) << aware.summary.reason;
  EXPECT_LT(angle_between(aware.R, synthetic::true_R_ins_array()), angle_tolerance());
}

// Turned one way at one rate, the latency is a constant rotation of the nav field, which the free
// B_n absorbs: the static wahba is exact, and the latency is not determined (the Jacobian's
// condition number, noiseless, is that of a null direction).
TEST(Stage3WahbaLatency, OneWayAtOneRateLeavesTheLatencyFree) {
  const InsData data = record(moving_record::Motion{}, 0.005, 0.0, 9);
  const RotationResult static_fit = wahba::estimate(data);
  ASSERT_TRUE(static_fit.summary.usable()) << static_fit.summary.reason;
  EXPECT_LT(angle_between(static_fit.R, synthetic::true_R_ins_array()), angle_tolerance());
  const RotationResult r = wahba_latency::estimate(data);
  EXPECT_EQ(r.summary.status, Status::IllConditioned) << r.summary.reason;
  EXPECT_GT(r.summary.condition_number, 1e8);
}

// Fluxgate noise only (isotropic, as the covariance assumes): the spread of (R, latency) over 200
// records agrees with the covariance each reports.
TEST(Stage3WahbaLatency, PredictedCovarianceMatchesMonteCarlo) {
  constexpr int kTrials = 200;
  const moving_record::Motion m = back_and_forth();
  moving_record::WhitenedTimedErrors errors;
  for (int t = 0; t < kTrials; ++t) {
    const RotationResult r = wahba_latency::estimate(record(m, 0.005, 20.0, 100 + static_cast<std::uint64_t>(t)));
    ASSERT_TRUE(r.summary.usable() && r.summary.covariance && r.time_offset_s) << r.summary.reason;
    errors.add(r.R, synthetic::true_R_ins_array(), *r.time_offset_s, 0.005, *r.summary.covariance);
  }
  errors.expect_standard();
}

// INS attitude noise of the paper's class (0.3 deg per angle): with the gyro's rates the latency
// stays unbiased, the mean error over 100 records within 4 standard errors of zero; with rates
// differenced from the noisy attitudes instead it shrinks (the header's errors-in-variables).
TEST(Stage3WahbaLatency, AttitudeNoiseBiasesNothingWithTheGyro) {
  constexpr int kTrials = 100;
  const moving_record::Motion m = back_and_forth();
  double sum = 0.0, sum2 = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    std::mt19937_64 rng(300 + static_cast<std::uint64_t>(t));
    const RotationResult r =
        wahba_latency::estimate(moving_record::ins(m, synthetic::true_R_ins_array(), 0.005, 1.0, rng, 0.3));
    ASSERT_TRUE(r.summary.usable() && r.time_offset_s) << r.summary.reason;
    sum += *r.time_offset_s - 0.005;
    sum2 += std::pow(*r.time_offset_s - 0.005, 2);
  }
  const double mean = sum / kTrials, sd = std::sqrt(sum2 / kTrials - mean * mean);
  EXPECT_LT(std::abs(mean), 4.0 * sd / std::sqrt(kTrials)) << "sd " << sd;
  EXPECT_LT(sd, 0.005);  // and the estimate means something: its spread below the latency

  std::mt19937_64 rng(400);
  const RotationResult differenced =
      wahba_latency::estimate(moving_record::ins(m, synthetic::true_R_ins_array(), 0.005, 1.0, rng, 0.3, false));
  ASSERT_TRUE(differenced.summary.usable() && differenced.time_offset_s) << differenced.summary.reason;
  // One record (the header measured the mean over records: 1.8 ms of 5): well below the latency.
  EXPECT_LT(*differenced.time_offset_s, 0.5 * 0.005);
  EXPECT_NE(differenced.summary.reason.find("no gyro"), std::string::npos);
}

// The start: where the rate changes (a wobble), the cross-correlation of the two field-direction
// rates finds the latency to a small fraction of the sample interval (50 ms here), as far out as
// 60 ms; at a constant rate both are flat and the start says so.
TEST(Stage3WahbaLatency, CrossCorrelationStartsNearTheLatency) {
  moving_record::Motion m;
  m.wobble_deg = 20.0;
  const double interval_s = 1.0 / m.sample_rate_Hz;
  for (double latency_s : {0.005, 0.06, -0.03}) {
    const InsData data = record(m, latency_s, 1.0, 3);
    const time_series::Segments segments = time_series::segments(data.sweep);
    const time_series::Correlation c =
        wahba_latency::latency_start(data, observability::ins_rotations(data), segments, 0.1);
    EXPECT_GT(c.peak, 0.9);
    EXPECT_NEAR(c.delay_s, latency_s, 0.1 * interval_s) << latency_s;
  }
  const InsData flat = record(back_and_forth(), 0.005, 1.0, 4);
  const RotationResult r = wahba_latency::estimate(flat);
  EXPECT_NE(r.summary.reason.find("start at latency 0"), std::string::npos) << r.summary.reason;
}

TEST(Stage3WahbaLatency, AnalyticJacobianIsTheAutomaticOne) {
  moving_record::Motion m;
  m.wobble_deg = 20.0;
  const InsData data = record(m, 0.01, 5.0, 5);
  const std::vector<Mat3> C = observability::ins_rotations(data);
  const wahba_latency::LatentField model(
      C, time_series::body_rate_rad_s(C, data.time_s, time_series::segments(data.sweep)), data.B_array_nT);
  Eigen::VectorXd x(7);
  x << 0.03, -0.05, 0.02, 0.1, 0.5, -0.8, 0.037 / model.seconds_per_unit();
  SolverOptions automatic;
  automatic.backend = Backend::CeresAutoDiff;
  const Linearization a = linearize(model, x), b = linearize(model, x, automatic);
  ASSERT_TRUE(a.finite && b.finite);
  EXPECT_LT((a.jacobian - b.jacobian).norm(), 1e-12 * b.jacobian.norm());
  EXPECT_LT((a.residuals - b.residuals).norm(), 1e-12 * b.residuals.norm());
}

TEST(Stage3WahbaLatency, BadInputsSayWhy) {
  const InsData good = record(back_and_forth(), 0.005, 0.0, 6);
  InsData backwards = good;
  std::swap(backwards.time_s[10], backwards.time_s[11]);
  RotationResult r = wahba_latency::estimate(backwards);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_NE(r.summary.reason.find("time_s[11] does not increase"), std::string::npos) << r.summary.reason;

  InsData no_stamps = good;
  no_stamps.time_s.clear();
  EXPECT_EQ(wahba_latency::estimate(no_stamps).summary.status, Status::BadInput);

  // Static poses 10 degrees apart (synthetic.hpp's turntable): no continuous record.
  std::mt19937_64 rng(7);
  InsData poses = synthetic::ins(synthetic::sweeps("zx", 10.0), synthetic::true_R_ins_array(), 0.0, 0.0, rng, false,
                                 synthetic::field_nav_nT());
  for (std::size_t i = 0; i < poses.B_array_nT.size(); ++i) poses.time_s.push_back(static_cast<double>(i));
  r = wahba_latency::estimate(poses);
  EXPECT_EQ(r.summary.status, Status::Unobservable);
  EXPECT_NE(r.summary.reason.find("static poses"), std::string::npos) << r.summary.reason;

  moving_record::Motion one_axis;
  one_axis.axes = "z";
  EXPECT_EQ(wahba_latency::estimate(record(one_axis, 0.005, 0.0, 8)).summary.status, Status::Unobservable);

  wahba_latency::Options options;
  options.max_latency_s = 0.0;
  r = wahba_latency::estimate(good, options);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_NE(r.summary.reason.find("max_latency_s"), std::string::npos);
  EXPECT_THROW(make_ins_estimator("wahba_latency", {{"min_correlation", 2.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
