#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "estimators/stage2/kabsch.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

// A closed-form SVD answer is exact to a few ulps of the condition number: the rotation is
// perturbed by ~ kappa eps per unit relative error in H (Wedin), with a modest constant.
double closed_form_tolerance(const SolveSummary& s) { return 100.0 * s.condition_number * kEpsilon; }

TEST(Stage2Kabsch, RecoversTruthFromNoiselessData) {
  std::mt19937_64 rng(1);
  const Mat3 R_true = synthetic::true_R_array_sensor();
  const InterSensorData data = synthetic::inter_sensor(synthetic::sweeps("xyz", 15.0), R_true, 0.0, rng);
  const RotationResult r = kabsch::estimate(data);
  ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, R_true), closed_form_tolerance(r.summary));
  EXPECT_LT(angle_between(r.R, R_true), 1e-8);
  EXPECT_LT(r.summary.final_cost, 1e-18 * r.summary.initial_cost);
  EXPECT_GT(r.summary.initial_cost, 0.0);
  EXPECT_GE(r.summary.condition_number, 1.0);
  EXPECT_LT(r.summary.condition_number, 10.0);  // three sweeps: the field turns in every direction
}

TEST(Stage2Kabsch, ShuffledSamplesGiveTheSameAnswer) {
  std::mt19937_64 rng(2);
  const InterSensorData data =
      synthetic::inter_sensor(synthetic::sweeps("xyz", 15.0), synthetic::true_R_array_sensor(), 5.0, rng);
  const RotationResult a = kabsch::estimate(data);
  const RotationResult b = kabsch::estimate(synthetic::shuffled(data, 99));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(angle_between(a.R, b.R), closed_form_tolerance(a.summary));
}

TEST(Stage2Kabsch, AlignedDataGivesTheIdentity) {
  std::mt19937_64 rng(3);
  const InterSensorData data = synthetic::inter_sensor(synthetic::sweeps("xz", 30.0), Mat3::Identity(), 0.0, rng);
  const RotationResult r = kabsch::estimate(data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, Mat3::Identity()), closed_form_tolerance(r.summary));
}

// The predicted covariance P of w = log(R_hat R_true^T) (first order, residual variance estimated
// from the data) against 200 seeded trials. Whiten each trial's w with its own prediction,
// z = L^-1 w (P = L L^T): if P is right, z ~ N(0, I), and the sample second moment
// S = 1/T sum z z^T has E[S] = I, sd(S_jj) = sqrt(2/T) = 0.1, sd(S_jk) = sqrt(1/T) = 0.071, and
// T tr(S) ~ chi^2(3T) with sd sqrt(6T). The bounds are 4 sd (a false alarm per entry ~ 6e-5);
// a covariance wrong by a factor of 2 moves S_jj by 0.5 or 1 and fails them. The estimated
// sigma^2 (3N - 3 = 69 degrees of freedom) inflates var(z) by ~ 1/69, well inside. A single
// z sweep makes P anisotropic (the field's vertical part does not turn), so the test also
// checks P's shape, not only its size.
TEST(Stage2Kabsch, PredictedCovarianceMatchesMonteCarlo) {
  const Mat3 R_true = synthetic::true_R_array_sensor();
  const std::vector<synthetic::Pose> poses = synthetic::sweeps("z", 15.0);
  constexpr int kTrials = 200;
  constexpr double kNoise_nT = 10.0;
  synthetic::WhitenedRotationErrors errors;
  Mat3 mean_P = Mat3::Zero();
  std::mt19937_64 rng(20240501);
  for (int t = 0; t < kTrials; ++t) {
    const RotationResult r = kabsch::estimate(synthetic::inter_sensor(poses, R_true, kNoise_nT, rng));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    ASSERT_TRUE(r.summary.covariance.has_value());
    errors.add(r.R, R_true, *r.summary.covariance);
    mean_P += *r.summary.covariance / kTrials;
  }
  errors.expect_standard();
  // The z axis is the weak one: the variance about it is 2.5 times that about x.
  EXPECT_GT(mean_P(2, 2), 2.0 * mean_P(0, 0));
}

TEST(Stage2Kabsch, IdenticalPosesAreUnobservable) {
  std::mt19937_64 rng(4);
  const std::vector<synthetic::Pose> poses(20, synthetic::Pose{Mat3::Identity(), 0});
  const RotationResult clean =
      kabsch::estimate(synthetic::inter_sensor(poses, synthetic::true_R_array_sensor(), 0.0, rng));
  EXPECT_EQ(clean.summary.status, Status::Unobservable);
  EXPECT_NE(clean.summary.reason.find("one direction"), std::string::npos) << clean.summary.reason;
  // With noise the cross-covariance has full rank, its second singular value ~ sqrt(N) sigma^2
  // against N |B|^2, and the Jacobian's condition ~ |B| / sigma ~ 2400 at 20 nT: ill-conditioned.
  const RotationResult noisy =
      kabsch::estimate(synthetic::inter_sensor(poses, synthetic::true_R_array_sensor(), 20.0, rng));
  EXPECT_EQ(noisy.summary.status, Status::IllConditioned) << noisy.summary.reason;
  EXPECT_FALSE(noisy.summary.usable());
}

TEST(Stage2Kabsch, FieldAlongOneDirectionIsUnobservable) {
  InterSensorData data;
  for (double scale : {0.5, 1.0, 1.5, 2.0}) {
    data.B_reference_nT.push_back(scale * Vec3(1e4, 2e4, -4e4));
    data.B_sensor_nT.push_back(scale * Vec3(1e4, 2e4, -4e4));
  }
  const RotationResult r = kabsch::estimate(data);
  EXPECT_EQ(r.summary.status, Status::Unobservable) << r.summary.reason;
}

TEST(Stage2Kabsch, BadInputFailsWithAReason) {
  std::mt19937_64 rng(5);
  const InterSensorData good = synthetic::inter_sensor(synthetic::sweeps("xz", 30.0), Mat3::Identity(), 1.0, rng);

  InterSensorData one_sample{{good.B_reference_nT[0]}, {good.B_sensor_nT[0]}, {}, {}};
  EXPECT_EQ(kabsch::estimate(one_sample).summary.status, Status::TooFewSamples);

  InterSensorData with_nan = good;
  with_nan.B_sensor_nT[7].y() = kNaN;
  const RotationResult nan_result = kabsch::estimate(with_nan);
  EXPECT_EQ(nan_result.summary.status, Status::BadInput);
  EXPECT_NE(nan_result.summary.reason.find("B_sensor_nT[7]"), std::string::npos) << nan_result.summary.reason;
  EXPECT_TRUE(nan_result.R.allFinite());

  InterSensorData mismatched = good;
  mismatched.B_reference_nT.pop_back();
  EXPECT_EQ(kabsch::estimate(mismatched).summary.status, Status::BadInput);
}

TEST(Stage2Kabsch, BadOptionsNameTheField) {
  kabsch::Options options;
  EXPECT_EQ(options.validate(), "");
  options.rank_tolerance = 0.0;
  EXPECT_NE(options.validate().find("rank_tolerance"), std::string::npos);
  options = {};
  options.max_condition_number = 0.5;
  EXPECT_NE(options.validate().find("max_condition_number"), std::string::npos);
  std::mt19937_64 rng(6);
  const RotationResult r =
      kabsch::estimate(synthetic::inter_sensor(synthetic::sweeps("xz", 30.0), Mat3::Identity(), 0.0, rng), options);
  EXPECT_EQ(r.summary.status, Status::BadInput);
}

TEST(Stage2Kabsch, OptionsReadFromJson) {
  const auto options = options_from_json<kabsch::Options>({{"max_condition_number", 50.0}}, "kabsch");
  EXPECT_EQ(options.max_condition_number, 50.0);
  EXPECT_THROW(options_from_json<kabsch::Options>({{"no_such_option", 1}}, "kabsch"), std::invalid_argument);
  EXPECT_THROW(options_from_json<kabsch::Options>({{"rank_tolerance", 2.0}}, "kabsch"), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
