#include <gtest/gtest.h>

#include "estimators/stage2/integrated.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::kEpsilon;

struct Truth {
  Mat3 M;
  Vec3 o_nT;
};

/// Sensor v with intrinsic errors (raw = Q^-1 B_v + h) and misalignment (B_1 = R B_v): then
/// B_1 = M (raw - o) with M = R Q and o = h.
IntrinsicParams sensor_errors() {
  IntrinsicErrors e;
  e.alpha_rad = deg_to_rad(0.3);
  e.beta_rad = deg_to_rad(-0.2);
  e.gamma_rad = deg_to_rad(0.4);
  e.scale = Vec3(1.01, 0.985, 1.02);
  e.offset_nT = Vec3(120.0, -80.0, 45.0);
  return to_params(e);
}

IntegratedData make_data(const std::vector<synthetic::Pose>& poses, double noise_nT, std::uint64_t seed, Truth* truth) {
  std::mt19937_64 rng(seed);
  const IntrinsicParams p = sensor_errors();
  const Mat3 R = synthetic::true_R_array_sensor();
  const InterSensorData clean = synthetic::inter_sensor(poses, R, 0.0, rng);
  IntegratedData data;
  for (std::size_t s = 0; s < poses.size(); ++s) {
    data.B_reference_nT.push_back(clean.B_reference_nT[s] + synthetic::gaussian(noise_nT, rng));
    data.raw_sensor_nT.push_back(p.distort(clean.B_sensor_nT[s]) + synthetic::gaussian(noise_nT, rng));
  }
  if (truth != nullptr) *truth = {R * p.Q, p.h_nT};
  return data;
}

// Noiseless: the least-squares answer is exact to the design's condition times eps (relative,
// in M; times |Bm| in o), and LM only polishes it.
TEST(Stage2Integrated, RecoversTruthFromNoiselessData) {
  Truth truth;
  const IntegratedData data = make_data(synthetic::sweeps("xyz", 15.0), 0.0, 1, &truth);
  const IntegratedResult r = integrated::estimate(data);
  ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
  const double tolerance = 100.0 * r.summary.condition_number * kEpsilon;
  EXPECT_LT((r.params.Q - truth.M).norm(), tolerance * truth.M.norm());
  EXPECT_LT((r.params.h_nT - truth.o_nT).norm(), tolerance * synthetic::field_nav_nT().norm());
  ASSERT_TRUE(r.summary.covariance.has_value());
  EXPECT_EQ(r.summary.covariance->rows(), 12);
}

TEST(Stage2Integrated, AnalyticJacobianMatchesNumericAndAutomatic) {
  const IntegratedData data = make_data(synthetic::sweeps("xyz", 30.0), 5.0, 2, nullptr);
  const integrated::LinearModel model(data);
  Eigen::VectorXd x(12);
  x << 1.01, 0.02, -0.03, 0.01, 0.98, 0.04, -0.02, 0.03, 1.02, 0.003, -0.002, 0.001;
  synthetic::expect_jacobians_agree(model, x);
}

TEST(Stage2Integrated, ShuffledSamplesGiveTheSameAnswer) {
  const IntegratedData data = make_data(synthetic::sweeps("xyz", 15.0), 5.0, 3, nullptr);
  const auto order = synthetic::permutation(data.raw_sensor_nT.size(), 11);
  const IntegratedData shuffled{synthetic::permuted(data.B_reference_nT, order),
                                synthetic::permuted(data.raw_sensor_nT, order)};
  const IntegratedResult a = integrated::estimate(data), b = integrated::estimate(shuffled);
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  // Within kSameMinimum standard deviations, entry by entry.
  const Eigen::VectorXd sd = a.summary.covariance->diagonal().cwiseSqrt();
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a.params.Q(j, k), b.params.Q(j, k), synthetic::kSameMinimum * sd(3 * j + k));
    EXPECT_NEAR(a.params.h_nT(j), b.params.h_nT(j), synthetic::kSameMinimum * sd(9 + j));
  }
}

TEST(Stage2Integrated, IdealSensorGivesTheIdentity) {
  std::mt19937_64 rng(4);
  const InterSensorData same = synthetic::inter_sensor(synthetic::sweeps("xz", 30.0), Mat3::Identity(), 0.0, rng);
  const IntegratedResult r = integrated::estimate({same.B_reference_nT, same.B_sensor_nT});
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  const double tolerance = 100.0 * r.summary.condition_number * kEpsilon;
  EXPECT_LT((r.params.Q - Mat3::Identity()).norm(), tolerance);
  EXPECT_LT(r.params.h_nT.norm(), tolerance * synthetic::field_nav_nT().norm());
}

// A single sweep keeps the readings on a plane: M's action along its normal and the offset
// cannot be told apart.
TEST(Stage2Integrated, DegenerateDataFailsWithAReason) {
  const IntegratedResult single = integrated::estimate(make_data(synthetic::sweeps("z", 15.0), 0.0, 5, nullptr));
  EXPECT_EQ(single.summary.status, Status::Unobservable);
  EXPECT_NE(single.summary.reason.find("three dimensions"), std::string::npos) << single.summary.reason;

  const std::vector<synthetic::Pose> identical(12, synthetic::Pose{Mat3::Identity(), 0});
  EXPECT_EQ(integrated::estimate(make_data(identical, 0.0, 6, nullptr)).summary.status, Status::Unobservable);
  // Noise alone spreads the readings: full rank, but at the noise level.
  EXPECT_EQ(integrated::estimate(make_data(identical, 1.0, 6, nullptr)).summary.status, Status::IllConditioned);

  IntegratedData with_nan = make_data(synthetic::sweeps("xyz", 30.0), 1.0, 7, nullptr);
  with_nan.raw_sensor_nT[2].z() = kNaN;
  const IntegratedResult nan_result = integrated::estimate(with_nan);
  EXPECT_EQ(nan_result.summary.status, Status::BadInput);
  EXPECT_NE(nan_result.summary.reason.find("raw_sensor_nT[2]"), std::string::npos);

  IntegratedData three = make_data(synthetic::sweeps("xyz", 30.0), 1.0, 8, nullptr);
  three.raw_sensor_nT.resize(3);
  three.B_reference_nT.resize(3);
  EXPECT_EQ(integrated::estimate(three).summary.status, Status::TooFewSamples);
}

TEST(Stage2Integrated, BadOptionsNameTheField) {
  integrated::Options options;
  EXPECT_EQ(options.validate(), "");
  options.rank_tolerance = 1.5;
  EXPECT_NE(options.validate().find("rank_tolerance"), std::string::npos);
  options = {};
  options.solver.huber_scale = -1.0;
  EXPECT_NE(options.validate().find("solver.huber_scale"), std::string::npos);
}

// integrated_data pairs sensor 1 with stage 1 applied and sensor v raw.
TEST(Stage2Integrated, ExtractsItsInputFromAnExperiment) {
  Experiment experiment;
  experiment.kind = ExperimentKind::InterSensor;
  Sample sample;
  sample.raw_nT = {Vec3(1.0, 2.0, 3.0), Vec3(4.0, 5.0, 6.0), Vec3(7.0, 8.0, 9.0)};
  experiment.samples = {sample, sample};
  Calibration calibration = Calibration::identity(3);
  calibration.intrinsic[0].h_nT = Vec3(1.0, 1.0, 1.0);
  calibration.intrinsic[2].h_nT = Vec3(100.0, 100.0, 100.0);  // must not be applied
  const IntegratedData data = integrated_data(experiment, calibration, 2);
  ASSERT_EQ(data.raw_sensor_nT.size(), 2u);
  EXPECT_EQ(data.B_reference_nT[1], Vec3(0.0, 1.0, 2.0));
  EXPECT_EQ(data.raw_sensor_nT[1], Vec3(7.0, 8.0, 9.0));
}

}  // namespace
}  // namespace mgtcal
