// The joint estimator (estimators/joint/joint.hpp): exact on noiseless data from a staged-like
// start, its predicted covariance against Monte-Carlo runs, and clear errors for bad input.
// The registry laws (noiseless, shuffled, calibrated data, the paper's plans) are in
// test_properties.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/joint/joint.hpp"
#include "estimators/pipeline.hpp"
#include "exact_sim.hpp"
#include "joint_start.hpp"
#include "sim/generator.hpp"

namespace mgtcal {
namespace {

// Exact recovery: the bar of 1e-8 relative (test_properties.cpp explains it).
constexpr double kExact = 1e-8;

/// The paper's calibration experiments without drift or anomaly; noiseless, or with the
/// paper's noise levels (the joint options' defaults).
sim::SimConfig config(bool noisy) {
  sim::SimConfig c = test::exact_paper_config();
  if (noisy) {
    const sim::SimConfig paper;
    c.fluxgates.noise_nT = paper.fluxgates.noise_nT;
    c.ins = paper.ins;
    c.scalar = paper.scalar;
  }
  return c;
}

/// Estimate minus truth in the covariance's layout (model.hpp): Q entries, h, then left
/// rotation vectors.
Eigen::VectorXd error(const Calibration& est, const Calibration& truth) {
  const joint::Layout layout{truth.sensor_count(), 0};
  Eigen::VectorXd e(layout.calibration_size());
  for (std::size_t v = 0; v < truth.sensor_count(); ++v) {
    const std::array<double, 6> a = joint::q_entries(est.intrinsic[v].Q), b = joint::q_entries(truth.intrinsic[v].Q);
    for (int k = 0; k < 6; ++k)
      e(layout.intrinsic(v) + k) = a[static_cast<std::size_t>(k)] - b[static_cast<std::size_t>(k)];
    e.segment<3>(layout.intrinsic(v) + 6) = est.intrinsic[v].h_nT - truth.intrinsic[v].h_nT;
    if (v > 0)
      e.segment<3>(layout.inter_sensor(v)) = so3_log(est.R_array_sensor[v] * truth.R_array_sensor[v].transpose());
  }
  e.segment<3>(layout.ins()) = so3_log(est.R_ins_array * truth.R_ins_array.transpose());
  return e;
}

double max_relative(const Calibration& est, const Calibration& truth) {
  double worst = 0.0;
  for (std::size_t v = 0; v < truth.sensor_count(); ++v) {
    worst = std::max(worst, (est.intrinsic[v].Q - truth.intrinsic[v].Q).norm() / truth.intrinsic[v].Q.norm());
    worst = std::max(worst, (est.intrinsic[v].h_nT - truth.intrinsic[v].h_nT).norm() / 5e4);  // |B| scale
    worst = std::max(worst, rotation_angle_rad(est.R_array_sensor[v] * truth.R_array_sensor[v].transpose()));
  }
  return std::max(worst, rotation_angle_rad(est.R_ins_array * truth.R_ins_array.transpose()));
}

TEST(Joint, NoiselessDataRecoversTheTruthFromAPerturbedStart) {
  for (std::uint64_t k = 0; k < 2; ++k) {
    const Dataset d = sim::TrialGenerator(config(false)).generate(sim::StreamId{31, 0, k});
    const joint::Result r = joint::estimate(joint::data(d, joint_start::perturbed(d.truth->calibration)));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT(max_relative(r.calibration, d.truth->calibration), kExact);
    EXPECT_LT(r.summary.final_cost, r.summary.initial_cost);
    EXPECT_GT(r.summary.iterations, 0);
    ASSERT_TRUE(r.summary.covariance.has_value());
    EXPECT_EQ(r.summary.covariance->rows(), 48);
    const Vec3 u = d.truth->B_nav_background_nT.normalized();
    for (const Vec3& direction : r.B_nav_direction) EXPECT_LT((direction - u).norm(), kExact);
  }
}

TEST(Joint, EveryLinearSolverGivesTheSameAnswer) {
  const Dataset d = sim::TrialGenerator(config(true)).generate(sim::StreamId{31, 1, 0});
  const joint::Data data = joint::data(d, joint_start::perturbed(d.truth->calibration));
  const joint::Result dense = joint::estimate(data);
  joint::Options options;
  options.linear_solver = "sparse_schur";
  const joint::Result sparse = joint::estimate(data, options);
  ASSERT_TRUE(dense.summary.usable() && sparse.summary.usable()) << dense.summary.reason << sparse.summary.reason;
  // Both stop at the minimum to the tolerances (1e-12 relative); compare in predicted sd's.
  const Eigen::VectorXd diff = error(sparse.calibration, dense.calibration);
  const Eigen::VectorXd sd = dense.summary.covariance->diagonal().cwiseSqrt();
  EXPECT_LT(diff.cwiseQuotient(sd).cwiseAbs().maxCoeff(), 1e-3);
}

// The whitened error z = L^-1 e (P = L L^T the predicted covariance) of an efficient, unbiased
// estimator has E|z|^2 = 48 (chi-squared, sd sqrt(2 * 48) per trial): the mean over the trials
// must be within 4 of its standard errors. A covariance wrong by 20 % in any large subspace
// fails it.
TEST(Joint, PredictedCovarianceMatchesMonteCarlo) {
  constexpr int kTrials = 24;
  const sim::TrialGenerator generator(config(true));
  const sim::TrialErrors errors = generator.draw_errors(sim::StreamId{32, 0, 0});
  const Calibration truth = errors.calibration();
  double sum = 0.0;
  for (int k = 0; k < kTrials; ++k) {
    const Dataset d = generator.simulate(errors, sim::StreamId{32, 0, static_cast<std::uint64_t>(k + 1)});
    // The paper's noise levels are the options' defaults, and the config's.
    const joint::Result r = joint::estimate(joint::data(d, truth));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    const Eigen::VectorXd z = r.summary.covariance->llt().matrixL().solve(error(r.calibration, truth));
    sum += z.squaredNorm();
  }
  const double dof = 48.0;
  EXPECT_NEAR(sum / kTrials, dof, 4.0 * std::sqrt(2.0 * dof / kTrials));
}

TEST(Joint, BadInputIsAClearError) {
  const Dataset d = sim::TrialGenerator(config(false)).generate(sim::StreamId{33, 0, 0});
  const Calibration& truth = d.truth->calibration;
  joint::Options bad_noise;
  bad_noise.fluxgate_noise_nT = 0.0;
  const joint::Result a = joint::estimate(joint::data(d, truth), bad_noise);
  EXPECT_EQ(a.summary.status, Status::BadInput);
  EXPECT_NE(a.summary.reason.find("noise"), std::string::npos) << a.summary.reason;

  joint::Options bad_solver;
  bad_solver.linear_solver = "cholesky";
  EXPECT_NE(bad_solver.validate().find("linear_solver"), std::string::npos);

  const joint::Result b = joint::estimate(joint::data(d, Calibration::identity(3)));
  EXPECT_EQ(b.summary.status, Status::BadInput);
  EXPECT_NE(b.summary.reason.find("sensors"), std::string::npos) << b.summary.reason;

  Dataset broken = d;
  broken.experiments[1].samples[3].raw_nT[2].x() = kNaN;
  const joint::Result c = joint::estimate(joint::data(broken, truth));
  EXPECT_EQ(c.summary.status, Status::BadInput);
  EXPECT_NE(c.summary.reason.find("non-finite reading"), std::string::npos) << c.summary.reason;

  Dataset only_validation = d;
  for (Experiment& e : only_validation.experiments) e.kind = ExperimentKind::Validation;
  const joint::Result e = joint::estimate(joint::data(only_validation, truth));
  EXPECT_EQ(e.summary.status, Status::BadInput);
  EXPECT_NE(e.summary.reason.find("no calibration experiment"), std::string::npos) << e.summary.reason;
}

TEST(Joint, AsAPipelineItStartsFromTheStagedAnswerAndReplacesIt) {
  const Dataset d = sim::TrialGenerator(config(true)).generate(sim::StreamId{34, 0, 0});
  PipelineChoice choice{make_intrinsic_estimator("ml"), make_inter_sensor_estimator("kabsch"),
                        make_ins_estimator("wahba"), std::nullopt};
  const PipelineResult staged = run_pipeline(d, choice);
  choice.joint = make_joint_estimator("joint");
  const PipelineResult joint = run_pipeline(d, choice);
  ASSERT_TRUE(staged.usable());
  ASSERT_TRUE(joint.joint.has_value());
  ASSERT_TRUE(joint.usable()) << joint.joint->reason;
  // The staged solves are the start: the same as without the joint step.
  EXPECT_EQ(joint.ins.R, staged.ins.R);
  EXPECT_GT(max_relative(joint.calibration, staged.calibration), 0.0);
}

// The staged competitor on the joint estimate's data (StageOneData::Pooled): stage 1 gets every
// calibration experiment's samples in dataset order, the intrinsic one's first, and none of the
// validation ones; on noiseless data its fit is still the truth (the pooled readings and scalar
// readings belong together), and the default stays the intrinsic experiment alone.
TEST(Joint, PooledStageOneFitsEveryCalibrationExperiment) {
  const Dataset d = sim::TrialGenerator(config(false)).generate(sim::StreamId{35, 0, 0});
  std::size_t calibration_samples = 0;
  for (const Experiment& e : d.experiments) {
    if (e.kind != ExperimentKind::Validation) calibration_samples += e.samples.size();
  }
  const Experiment& own = *d.find(ExperimentKind::Intrinsic);
  ASSERT_GT(calibration_samples, own.samples.size());
  const IntrinsicEstimator ml = make_intrinsic_estimator("ml");
  for (std::size_t v = 0; v < d.geometry.sensor_count(); ++v) {
    const IntrinsicData pooled = stage_one_data(d, v, {}, StageOneData::Pooled);
    const IntrinsicData alone = stage_one_data(d, v, {}, StageOneData::Intrinsic);
    EXPECT_EQ(pooled.raw_nT.size(), calibration_samples);
    EXPECT_EQ(pooled.scalar_nT.size(), calibration_samples);
    EXPECT_EQ(alone.raw_nT, intrinsic_data(own, v).raw_nT);
    EXPECT_TRUE(std::equal(alone.raw_nT.begin(), alone.raw_nT.end(), pooled.raw_nT.begin()));
    const IntrinsicResult r = ml.estimate(pooled);
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT((r.params.h_nT - d.truth->calibration.intrinsic[v].h_nT).norm() / 5e4, kExact) << v;  // |B| scale
  }
}

}  // namespace
}  // namespace mgtcal
