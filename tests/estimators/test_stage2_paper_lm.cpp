#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "estimators/stage2/kabsch.hpp"
#include "estimators/stage2/paper_lm.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

// On zero-residual data LM converges quadratically, so the error left after its last step is
// below that step, which the stopping rule bounds by parameter_tolerance |x| (the angles are
// below 1 rad here); round-off adds ~ kappa eps with kappa ~ 1 for three sweeps.
double noiseless_tolerance(const paper_lm::Options& options) {
  return options.solver.parameter_tolerance + 100.0 * kEpsilon;
}

InterSensorData noisy_data(std::uint64_t seed, double noise_nT = 5.0) {
  std::mt19937_64 rng(seed);
  return synthetic::inter_sensor(synthetic::sweeps("xyz", 15.0), synthetic::true_R_array_sensor(), noise_nT, rng);
}

TEST(Stage2PaperLm, AnalyticJacobianMatchesNumericAndAutomatic) {
  const InterSensorData data = noisy_data(1);
  const paper_lm::Objective17 objective(data);
  for (const Vec3& e : {Vec3(0.0, 0.0, 0.0), Vec3(0.3, -0.7, 1.9), Vec3(-2.5, 1.2, -0.4)})
    synthetic::expect_jacobians_agree(objective, Eigen::VectorXd(e));
}

TEST(Stage2PaperLm, RecoversTruthFromNoiselessData) {
  std::mt19937_64 rng(2);
  const Mat3 R_true = synthetic::true_R_array_sensor();
  const InterSensorData data = synthetic::inter_sensor(synthetic::sweeps("xyz", 15.0), R_true, 0.0, rng);
  for (bool from_kabsch : {false, true}) {
    paper_lm::Options options;
    options.start_from_kabsch = from_kabsch;
    const RotationResult r = paper_lm::estimate(data, options);
    ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
    EXPECT_LT(angle_between(r.R, R_true), noiseless_tolerance(options)) << "from_kabsch " << from_kabsch;
  }
}

// The objective's unique minimum is the Kabsch answer; every back-end must reach it from zero
// angles (see synthetic::kSameMinimum).
TEST(Stage2PaperLm, AllBackendsReachTheKabschMinimum) {
  const InterSensorData data = noisy_data(3);
  const RotationResult global = kabsch::estimate(data);
  ASSERT_TRUE(global.summary.usable());
  const double cost_tolerance = synthetic::same_minimum_cost_tolerance(3 * data.B_sensor_nT.size(), 3);
  // No back-end beats the closed form by more than the cost's rounding: each residual is a
  // difference of field-sized readings (|B| ~ 5e4 nT) that leaves ~1 nT, so it carries a relative
  // error of about eps |B| / rms(residual), and the cost twice that (a derivative-free method
  // finds the points where rounding lowers the cost). A factor 10 covers the sum's own rounding.
  double largest_nT = 0.0;
  for (const Vec3& b : data.B_reference_nT) largest_nT = std::max(largest_nT, b.norm());
  const double cost_rounding = 10 * 2 * kEpsilon * largest_nT / std::sqrt(global.summary.final_cost);
  for (Backend backend : {Backend::CeresTiny, Backend::CeresAutoDiff, Backend::CeresAnalytic, Backend::NloptSubplex,
                          Backend::NloptNelderMead, Backend::NloptLbfgs}) {
    paper_lm::Options options;
    options.solver.backend = backend;
    const RotationResult r = paper_lm::estimate(data, options);
    EXPECT_EQ(r.summary.status, Status::Converged) << to_string(backend) << ": " << r.summary.reason;
    EXPECT_LT(synthetic::mahalanobis(r.R, global.R, *global.summary.covariance), synthetic::kSameMinimum)
        << to_string(backend);
    EXPECT_NEAR(r.summary.final_cost, global.summary.final_cost, cost_tolerance * global.summary.final_cost)
        << to_string(backend);
    EXPECT_GE(r.summary.final_cost, global.summary.final_cost * (1.0 - cost_rounding)) << to_string(backend);
  }
}

// Both covariances are sigma^2 (J^T J)^-1 of objective (17) at the same minimum, once in the
// rotation vector directly and once through the Euler angles and G: they must coincide.
TEST(Stage2PaperLm, CovarianceAgreesWithKabsch) {
  const InterSensorData data = noisy_data(4);
  const RotationResult lm = paper_lm::estimate(data);
  const RotationResult closed = kabsch::estimate(data);
  ASSERT_TRUE(lm.summary.covariance && closed.summary.covariance);
  const Eigen::MatrixXd difference = *lm.summary.covariance - *closed.summary.covariance;
  EXPECT_LT(difference.norm(), 1e-6 * closed.summary.covariance->norm());
}

// huber_scale is a misfit in nT whatever the objective's internal weighting: at twice the noise
// it keeps the fit of clean data (within its standard error) and resists gross outliers that
// pull the plain fit by many standard errors.
TEST(Stage2PaperLm, HuberScaleInNanoteslaResistsOutliers) {
  constexpr double kNoise_nT = 0.5;
  InterSensorData data = noisy_data(30, kNoise_nT);
  const RotationResult clean = paper_lm::estimate(data);
  ASSERT_TRUE(clean.summary.usable()) << clean.summary.reason;
  for (std::size_t i : {5u, 20u, 40u, 60u}) data.B_sensor_nT.at(i) += Vec3(900.0, -700.0, 500.0);
  paper_lm::Options robust;
  robust.solver.huber_scale = 2.0 * kNoise_nT;
  const RotationResult plain = paper_lm::estimate(data), huber = paper_lm::estimate(data, robust);
  ASSERT_TRUE(plain.summary.usable() && huber.summary.usable()) << huber.summary.reason;
  const double clean_sd = std::sqrt(clean.summary.covariance->trace());
  EXPECT_LT(angle_between(huber.R, clean.R), 3.0 * clean_sd);
  EXPECT_GT(angle_between(plain.R, clean.R), 10.0 * clean_sd);
}

TEST(Stage2PaperLm, ShuffledSamplesGiveTheSameAnswer) {
  const InterSensorData data = noisy_data(5);
  const RotationResult a = paper_lm::estimate(data);
  const RotationResult b = paper_lm::estimate(synthetic::shuffled(data, 7));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(synthetic::mahalanobis(b.R, a.R, *a.summary.covariance), synthetic::kSameMinimum);
}

TEST(Stage2PaperLm, AlignedDataGivesTheIdentity) {
  std::mt19937_64 rng(6);
  const InterSensorData data = synthetic::inter_sensor(synthetic::sweeps("xz", 30.0), Mat3::Identity(), 0.0, rng);
  const RotationResult r = paper_lm::estimate(data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, Mat3::Identity()), 1e3 * kEpsilon);
}

TEST(Stage2PaperLm, DegenerateDataFailsWithAReason) {
  std::mt19937_64 rng(7);
  const std::vector<synthetic::Pose> identical(10, synthetic::Pose{Mat3::Identity(), 0});
  const RotationResult same = paper_lm::estimate(synthetic::inter_sensor(identical, Mat3::Identity(), 0.0, rng));
  EXPECT_EQ(same.summary.status, Status::Unobservable) << same.summary.reason;

  InterSensorData with_nan = noisy_data(8);
  with_nan.B_reference_nT[3].x() = kNaN;
  const RotationResult nan_result = paper_lm::estimate(with_nan);
  EXPECT_EQ(nan_result.summary.status, Status::BadInput);
  EXPECT_NE(nan_result.summary.reason.find("B_reference_nT[3]"), std::string::npos);

  const InterSensorData full = noisy_data(9);
  const InterSensorData one{{full.B_reference_nT[0]}, {full.B_sensor_nT[0]}, {}, {}};
  EXPECT_EQ(paper_lm::estimate(one).summary.status, Status::TooFewSamples);
}

TEST(Stage2PaperLm, BadOptionsNameTheField) {
  paper_lm::Options options;
  EXPECT_EQ(options.validate(), "");
  options.solver.max_iterations = 0;
  EXPECT_NE(options.validate().find("solver.max_iterations"), std::string::npos);
  const RotationResult r = paper_lm::estimate(noisy_data(10), options);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  options = {};
  options.max_condition_number = -1.0;
  EXPECT_NE(options.validate().find("max_condition_number"), std::string::npos);

  const auto read =
      options_from_json<paper_lm::Options>({{"solver", "nlopt_sbplx"}, {"start_from_kabsch", true}}, "paper_lm");
  EXPECT_EQ(read.solver.backend, Backend::NloptSubplex);
  EXPECT_TRUE(read.start_from_kabsch);
}

}  // namespace
}  // namespace mgtcal
