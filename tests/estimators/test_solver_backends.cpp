// The fast back-end (ceres_tiny, the default) on the objectives of every iterative estimator of
// the registry, on noisy simulated trials of the paper's experiments:
//   1. it stops at the minimum: its answer agrees to the bar (1e-9 relative) with the
//      same solver run to rounding (a step tolerance of 1e-18);
//   2. it reaches ceres::Solver's minimum: never a higher cost (beyond rounding), and the same
//      estimate within the resolution of the cost. Ceres accepts a step only when the cost
//      falls by more than its rounding, ~eps per residual: a displacement of d standard errors
//      raises the cost by d^2 / (m - n) relative, so Ceres may stall up to
//      d ~ sqrt(eps (m - n)) ~ 1e-7 standard errors from the minimum (seen: 1e-8 relative on
//      an offset of 20 nT); the bound below is ten times that.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/registry.hpp"
#include "estimators/stage1/parameters.hpp"
#include "sim/generator.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

constexpr double kSameAnswer = 1e-9;
constexpr double kCostResolution_sd = 1e-6;
constexpr int kTrials = 8;

const nlohmann::json kToRounding = {{"solver", "ceres_tiny"}, {"parameter_tolerance", 1e-18}};
const nlohmann::json kCeresToItsEnd = {
    {"solver", "ceres"}, {"function_tolerance", 1e-30}, {"parameter_tolerance", 1e-30}};

Dataset noisy_trial(std::uint64_t k) {
  static const sim::TrialGenerator generator{sim::SimConfig{}};
  return generator.generate(sim::StreamId{77, 0, k});
}

/// The angle between two rotations over the angle of b: the misalignment (about a degree), not
/// the near-identity matrix, is what is estimated.
double relative_rotation_difference(const Mat3& a, const Mat3& b) {
  return rotation_angle_rad(a * b.transpose()) / rotation_angle_rad(b);
}

/// Cost no higher than the reference's beyond rounding. A residual is a difference of
/// field-sized values (5e4 nT) that leaves the noise (0.5 nT at least, the fluxgates'), so it
/// carries a relative error of eps times their ratio, and the cost twice that; a factor 10
/// covers the sum.
void expect_no_higher_cost(const SolveSummary& fast, const SolveSummary& reference, const std::string& what) {
  constexpr double kFieldOverNoise = 5e4 / 0.5;
  const double cost_rounding = 10 * 2 * synthetic::kEpsilon * kFieldOverNoise;
  EXPECT_LE(fast.final_cost, reference.final_cost * (1.0 + cost_rounding)) << what;
}

TEST(SolverBackends, StageOneStopsAtCeresMinimum) {
  for (const std::string name : {"ml", "twostep"}) {
    const IntrinsicEstimator fast = make_intrinsic_estimator(name),
                             rounding = make_intrinsic_estimator(name, kToRounding),
                             ceres = make_intrinsic_estimator(name, kCeresToItsEnd);
    for (int k = 0; k < kTrials; ++k) {
      const Dataset d = noisy_trial(k);
      const IntrinsicData data = intrinsic_data(*d.find(ExperimentKind::Intrinsic), 0);
      const IntrinsicResult a = fast.estimate(data), b = rounding.estimate(data), c = ceres.estimate(data);
      const std::string what = name + " trial " + std::to_string(k);
      ASSERT_TRUE(a.summary.usable() && b.summary.usable() && c.summary.usable()) << what;
      EXPECT_LT((a.params.Q - b.params.Q).norm() / b.params.Q.norm(), kSameAnswer) << what;
      EXPECT_LT((a.params.h_nT - b.params.h_nT).norm() / b.params.h_nT.norm(), kSameAnswer) << what;
      expect_no_higher_cost(a.summary, c.summary, what);
      const Eigen::VectorXd sd = a.summary.covariance->diagonal().cwiseSqrt();
      const Eigen::VectorXd difference = stage1::to_vector(a.params) - stage1::to_vector(c.params);
      EXPECT_LT(difference.cwiseQuotient(sd).cwiseAbs().maxCoeff(), kCostResolution_sd) << what;
    }
  }
}

template <class Estimate>
void expect_rotation_agrees(const Estimate& fast, const Estimate& rounding, const Estimate& ceres, const Mat3& R_fast,
                            const Mat3& R_rounding, const Mat3& R_ceres, const std::string& what) {
  ASSERT_TRUE(fast.summary.usable() && rounding.summary.usable() && ceres.summary.usable()) << what;
  EXPECT_LT(relative_rotation_difference(R_fast, R_rounding), kSameAnswer) << what;
  expect_no_higher_cost(fast.summary, ceres.summary, what);
  EXPECT_LT(synthetic::mahalanobis(R_fast, R_ceres, *fast.summary.covariance), kCostResolution_sd) << what;
}

/// Runs the inter-sensor estimator `name` with the default, to-rounding and Ceres settings on
/// sensor 2 of every trial, and hands the three outcomes to check.
template <class Check>
void on_inter_sensor_trials(const std::string& name, const Check& check) {
  const InterSensorEstimator fast = make_inter_sensor_estimator(name),
                             rounding = make_inter_sensor_estimator(name, kToRounding),
                             ceres = make_inter_sensor_estimator(name, kCeresToItsEnd);
  for (int k = 0; k < kTrials; ++k) {
    const Dataset d = noisy_trial(k);
    const Experiment& e = *d.find(ExperimentKind::InterSensor);
    Calibration intrinsic_only = Calibration::identity(d.geometry.sensor_count());
    intrinsic_only.intrinsic = d.truth->calibration.intrinsic;
    check(fast.estimate(e, intrinsic_only, 1), rounding.estimate(e, intrinsic_only, 1),
          ceres.estimate(e, intrinsic_only, 1), name + " trial " + std::to_string(k));
  }
}

TEST(SolverBackends, StageTwoStopsAtCeresMinimum) {
  on_inter_sensor_trials("paper_lm", [](const InterSensorOutcome& a, const InterSensorOutcome& b,
                                        const InterSensorOutcome& c, const std::string& what) {
    expect_rotation_agrees(a, b, c, a.R_array_sensor, b.R_array_sensor, c.R_array_sensor, what);
  });
}

TEST(SolverBackends, StageTwoIntegratedStopsAtCeresMinimum) {
  on_inter_sensor_trials("integrated", [](const InterSensorOutcome& a, const InterSensorOutcome& b,
                                          const InterSensorOutcome& c, const std::string& what) {
    ASSERT_TRUE(a.summary.usable() && b.summary.usable() && c.summary.usable()) << what;
    const IntrinsicParams &pa = *a.replaces_intrinsic, &pb = *b.replaces_intrinsic;
    EXPECT_LT((pa.Q - pb.Q).norm() / pb.Q.norm(), kSameAnswer) << what;
    EXPECT_LT((pa.h_nT - pb.h_nT).norm() / pb.h_nT.norm(), kSameAnswer) << what;
    expect_no_higher_cost(a.summary, c.summary, what);
  });
}

TEST(SolverBackends, StageThreeStopsAtCeresMinimum) {
  for (const std::string name : {"plane_normal", "dot_product", "wahba"}) {
    const InsEstimator fast = make_ins_estimator(name), rounding = make_ins_estimator(name, kToRounding),
                       ceres = make_ins_estimator(name, kCeresToItsEnd);
    for (int k = 0; k < kTrials; ++k) {
      const Dataset d = noisy_trial(k);
      Calibration stages_1_2 = d.truth->calibration;
      stages_1_2.R_ins_array = Mat3::Identity();
      InsData data = ins_data(*d.find(ExperimentKind::InsAlignment), stages_1_2);
      data.B_nav_nT = d.truth->B_nav_background_nT;
      const RotationResult a = fast.estimate(data), b = rounding.estimate(data), c = ceres.estimate(data);
      expect_rotation_agrees(a, b, c, a.R, b.R, c.R, name + " trial " + std::to_string(k));
    }
  }
}

}  // namespace
}  // namespace mgtcal
