#include <gtest/gtest.h>

#include <random>

#include "estimators/registry.hpp"
#include "estimators/stage2/kabsch.hpp"
#include "estimators/stage2/paper_lm_skew.hpp"
#include "estimators/time_series.hpp"
#include "moving_record.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;

InterSensorData record(const moving_record::Motion& m, double skew_reference_s, double skew_sensor_s, double noise_nT,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return moving_record::inter_sensor(m, synthetic::true_R_array_sensor(), skew_reference_s, skew_sensor_s, noise_nT,
                                     rng);
}

// Noiseless, the model's two approximations bound the error: the central difference
// underestimates dB/dt by (w dt)^2 / 6 relative, which scales tau by as much, and the first-order
// shift leaves (w tau)^2 / 2 of the field, a rotation error of that order. Both are far below the
// noise of any fluxgate; the tolerances are 4 times them, and the solver's to its tolerance.
TEST(Stage2PaperLmSkew, RecoversRotationAndSkewFromNoiselessData) {
  for (double rate_deg_s : {2.0, 10.0, 90.0}) {
    for (double skew_s : {0.0, 0.0002, 0.002}) {
      moving_record::Motion m;
      m.axes = "xyz";
      m.rate_deg_s = rate_deg_s;
      const double w_rad_s = deg_to_rad(rate_deg_s), dt = 1.0 / m.sample_rate_Hz;
      const double derivative = (w_rad_s * dt) * (w_rad_s * dt) / 6.0;
      const double angle_tolerance = 4.0 * (w_rad_s * skew_s) * (w_rad_s * skew_s) / 2.0 + 1e-11;
      const RotationResult r = paper_lm_skew::estimate(record(m, 0.0001, 0.0001 + skew_s, 0.0, 1));
      ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
      ASSERT_TRUE(r.time_offset_s);
      EXPECT_LT(angle_between(r.R, synthetic::true_R_array_sensor()), angle_tolerance) << rate_deg_s << " " << skew_s;
      EXPECT_NEAR(*r.time_offset_s, skew_s, 4.0 * derivative * skew_s + 1e-11 / w_rad_s) << rate_deg_s;
    }
  }
}

// kabsch on the same record absorbs the skew into R (rate x skew about the sweep axes).
TEST(Stage2PaperLmSkew, StaticKabschIsBiasedByTheSkew) {
  moving_record::Motion m;
  m.axes = "xyz";
  const double skew_s = 0.001, turned_rad = deg_to_rad(m.rate_deg_s) * skew_s;
  const InterSensorData data = record(m, 0.0, skew_s, 0.0, 2);
  const RotationResult static_fit = kabsch::estimate(data);
  ASSERT_TRUE(static_fit.summary.usable());
  EXPECT_GT(angle_between(static_fit.R, synthetic::true_R_array_sensor()), 0.2 * turned_rad);
  const RotationResult aware = paper_lm_skew::estimate(data);
  ASSERT_TRUE(aware.summary.usable()) << aware.summary.reason;
  EXPECT_LT(angle_between(aware.R, synthetic::true_R_array_sensor()), 0.01 * turned_rad);
}

TEST(Stage2PaperLmSkew, PredictedCovarianceMatchesMonteCarlo) {
  constexpr int kTrials = 200;
  moving_record::Motion m;
  m.axes = "xyz";
  moving_record::WhitenedTimedErrors errors;
  for (int t = 0; t < kTrials; ++t) {
    const RotationResult r = paper_lm_skew::estimate(record(m, 0.0, 0.0002, 10.0, 100 + static_cast<std::uint64_t>(t)));
    ASSERT_TRUE(r.summary.usable() && r.summary.covariance && r.time_offset_s) << r.summary.reason;
    errors.add(r.R, synthetic::true_R_array_sensor(), *r.time_offset_s, 0.0002, *r.summary.covariance);
  }
  errors.expect_standard();
}

TEST(Stage2PaperLmSkew, AnalyticJacobianIsTheAutomaticOne) {
  moving_record::Motion m;
  m.axes = "xyz";
  const InterSensorData data = record(m, 0.0, 0.0004, 5.0, 3);
  const time_series::Segments segments = time_series::segments(data.sweep);
  const paper_lm_skew::SkewedObjective17 model(data,
                                               time_series::rate_of_change(data.B_sensor_nT, data.time_s, segments));
  Eigen::VectorXd x(4);
  x << 0.01, -0.02, 0.03, 0.2;
  SolverOptions automatic;
  automatic.backend = Backend::CeresAutoDiff;
  const Linearization a = linearize(model, x), b = linearize(model, x, automatic);
  ASSERT_TRUE(a.finite && b.finite);
  EXPECT_LT((a.jacobian - b.jacobian).norm(), 1e-12 * b.jacobian.norm());
}

TEST(Stage2PaperLmSkew, BadInputsSayWhy) {
  moving_record::Motion m;
  m.axes = "xyz";
  const InterSensorData good = record(m, 0.0, 0.0002, 0.0, 4);
  InterSensorData backwards = good;
  backwards.time_s[5] = backwards.time_s[3];
  RotationResult r = paper_lm_skew::estimate(backwards);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_NE(r.summary.reason.find("time_s[5] does not increase"), std::string::npos) << r.summary.reason;

  InterSensorData no_sweeps = good;
  no_sweeps.sweep.pop_back();
  EXPECT_EQ(paper_lm_skew::estimate(no_sweeps).summary.status, Status::BadInput);

  // Static poses 10 degrees apart: no continuous record.
  std::mt19937_64 rng(5);
  InterSensorData poses =
      synthetic::inter_sensor(synthetic::sweeps("xyz", 10.0), synthetic::true_R_array_sensor(), 0.0, rng);
  for (std::size_t i = 0; i < poses.B_sensor_nT.size(); ++i) {
    poses.time_s.push_back(static_cast<double>(i));
    poses.sweep.push_back(static_cast<int>(i / 36));
  }
  r = paper_lm_skew::estimate(poses);
  EXPECT_EQ(r.summary.status, Status::Unobservable);
  EXPECT_NE(r.summary.reason.find("static poses"), std::string::npos) << r.summary.reason;

  paper_lm_skew::Options options;
  options.max_step_deg = 0.0;
  EXPECT_EQ(paper_lm_skew::estimate(good, options).summary.status, Status::BadInput);
  EXPECT_THROW(make_inter_sensor_estimator("paper_lm_skew", {{"max_step_deg", -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
