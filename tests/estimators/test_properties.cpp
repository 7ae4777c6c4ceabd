// The generic property harness, run over every estimator in the registry (Sophus style):
//   1. noiseless, well-conditioned data recovers the truth;
//   2. shuffling the samples changes nothing;
//   3. data that is already calibrated calibrates to the identity;
//   4. on the paper's own plans, an estimator either recovers the truth or says why it cannot:
//      a usable status with a wrong answer is the one outcome that is never acceptable.
// The estimators of a time offset (paper_lm_skew, wahba_latency) take a continuous record, not
// static poses: they see the same plans turned continuously (for_estimator), and law 2 does not apply
// to them (the order of a time series is part of its data).
// Data come from the simulator with every noise, drift and anomaly switched off, so the field
// is the same at every sensor and pose and the measurement model holds exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <variant>

#include "estimators/inputs.hpp"
#include "estimators/registry.hpp"
#include "exact_sim.hpp"
#include "joint_start.hpp"
#include "sim/generator.hpp"

namespace mgtcal {
namespace {

// The bar for exact recovery: angles and relative errors below 1e-8. The estimators'
// own round-off is about condition number x epsilon; 1e-8 leaves room for condition numbers up
// to ~1e7, far above those of the well-conditioned designs used here (checked in the tests of
// each stage).
constexpr double kExact = 1e-8;
// Shuffling reorders sums, which changes results by round-off only.
constexpr double kRoundOff = 1e-10;

sim::SimConfig noiseless_config(sim::PoseSource intrinsic_poses, sim::PoseSource inter_poses,
                                sim::PoseSource ins_poses) {
  sim::SimConfig c = test::exact_paper_config();
  c.experiments[0].poses = std::move(intrinsic_poses);
  c.experiments[1].poses = std::move(inter_poses);
  c.experiments[2].poses = std::move(ins_poses);
  return c;
}

/// Random attitudes for stages 1 and 2 (the best-conditioned designs); the paper's two
/// sweeps for stage 3, whose methods need sweeps.
sim::SimConfig well_conditioned() {
  return noiseless_config(sim::RandomAttitudePlan{60}, sim::RandomAttitudePlan{60},
                          sim::paper_ins_alignment_plan().poses);
}

sim::SimConfig paper_plans() {
  return noiseless_config(sim::paper_intrinsic_plan().poses, sim::paper_inter_sensor_plan().poses,
                          sim::paper_ins_alignment_plan().poses);
}

bool takes_a_record(const std::string& estimator) {
  return estimator == "paper_lm_skew" || estimator == "wahba_latency";
}

/// The stage-2 and stage-3 experiments turned continuously at 10 deg/s, one turn per sweep axis
/// (every second one back, which a latency needs: wahba_latency.hpp),
/// sampled at 10 Hz (random attitudes replaced by the paper's stage-2 sweeps), for an estimator
/// that takes a record; the config unchanged for any other.
sim::SimConfig for_estimator(sim::SimConfig c, const std::string& estimator) {
  if (!takes_a_record(estimator)) return c;
  if (!std::holds_alternative<sim::SweepPlan>(c.experiments[1].poses))
    c.experiments[1].poses = sim::paper_inter_sensor_plan().poses;
  for (std::size_t e : {1, 2}) {
    const auto& sweep = std::get<sim::SweepPlan>(c.experiments[e].poses);
    c.experiments[e].motion = sim::MotionPlan{sim::ContinuousMotion{10.0, true}, 10.0, 36.0 * sweep.axes.size()};
  }
  return c;
}

Dataset trial(const sim::SimConfig& config, std::uint64_t k) {
  return sim::TrialGenerator(config).generate(sim::StreamId{2025, 0, k});
}

const Experiment& experiment(const Dataset& d, ExperimentKind kind) {
  const Experiment* e = d.find(kind);
  EXPECT_NE(e, nullptr);
  return *e;
}

Experiment shuffled(Experiment e) {
  std::mt19937 rng(11);
  std::shuffle(e.samples.begin(), e.samples.end(), rng);
  return e;
}

double relative_error(const Mat3& estimate, const Mat3& truth) { return (estimate - truth).norm() / truth.norm(); }
double relative_error(const Vec3& estimate, const Vec3& truth, double scale) {
  return (estimate - truth).norm() / scale;
}

Calibration intrinsic_only(const Calibration& c) {
  Calibration out = Calibration::identity(c.sensor_count());
  out.intrinsic = c.intrinsic;
  return out;
}

/// The sensor-to-array map M_v = R_array_sensor[v] Q_v of an outcome (integrated replaces Q).
Mat3 sensor_to_array(const InterSensorOutcome& r, const IntrinsicParams& upstream) {
  const Mat3 Q = r.replaces_intrinsic ? r.replaces_intrinsic->Q : upstream.Q;
  return r.R_array_sensor * Q;
}

// ---- stage 1 ----------------------------------------------------------------------------

/// The gyro-aided methods (estimators/motion/) calibrate from a moving recording's rates.
bool needs_motion(const std::string& estimator) { return estimator.rfind("gyro_", 0) == 0; }

/// The simulated sensors made ones that the estimator's model describes: the lower-order models
/// take orthogonal axes (diagonal) and one scale (sphere, here the exact one); gyro_offsets a
/// sensor that is off by offsets alone in the gyro's frame. The gyro-aided methods get the
/// intrinsic experiment's sweeps (random attitudes: the paper's three axes) turned continuously
/// at 10 deg/s, sampled at 20 Hz with the INS at 100 Hz: the rate is constant within a sweep,
/// where their interval rotation (intervals.hpp) is exact.
sim::SimConfig described_by(sim::SimConfig c, const std::string& estimator) {
  if (estimator == "diagonal" || estimator == "sphere" || estimator == "gyro_offsets")
    c.fluxgates.non_orthogonality_deg = sim::Spread::fixed(0.0);
  if (estimator == "sphere" || estimator == "gyro_offsets") c.fluxgates.scale_error = sim::Spread::fixed(0.0);
  if (estimator == "gyro_offsets") c.fluxgates.misalignment_deg = c.ins.misalignment_deg = sim::Spread::fixed(0.0);
  if (needs_motion(estimator) && c.experiments[0].kind == ExperimentKind::Intrinsic &&
      std::holds_alternative<sim::RandomAttitudePlan>(c.experiments[0].poses)) {
    c.experiments[0].poses = sim::paper_intrinsic_plan().poses;
    sim::MotionPlan motion;
    motion.kind = sim::ContinuousMotion{10.0};
    motion.sample_rate_Hz = 20.0;
    motion.duration_s = 108.0;
    c.experiments[0].motion = motion;
  }
  return c;
}

class IntrinsicLaws : public ::testing::TestWithParam<std::string> {
 protected:
  IntrinsicEstimator estimator = make_intrinsic_estimator(GetParam());
  Dataset trial_for(const sim::SimConfig& config, std::uint64_t k) const {
    return trial(described_by(config, GetParam()), k);
  }
};

TEST_P(IntrinsicLaws, NoiselessDataRecoversTheTruth) {
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Dataset d = trial_for(well_conditioned(), k);
    const Experiment& e = experiment(d, ExperimentKind::Intrinsic);
    for (std::size_t v = 0; v < d.geometry.sensor_count(); ++v) {
      const IntrinsicResult r = estimator.estimate(intrinsic_data(e, v));
      const IntrinsicParams& truth = d.truth->calibration.intrinsic[v];
      ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
      EXPECT_LT(relative_error(r.params.Q, truth.Q), kExact) << "sensor " << v + 1;
      EXPECT_LT(relative_error(r.params.h_nT, truth.h_nT, d.truth->B_nav_background_nT.norm()), kExact);
    }
  }
}

TEST_P(IntrinsicLaws, ShuffledSamplesGiveTheSameAnswer) {
  const Dataset d = trial_for(well_conditioned(), 4);
  const Experiment& e = experiment(d, ExperimentKind::Intrinsic);
  const IntrinsicResult a = estimator.estimate(intrinsic_data(e, 2));
  const IntrinsicResult b = estimator.estimate(intrinsic_data(shuffled(e), 2));
  if (needs_motion(GetParam())) {  // a time series' order is its motion: shuffled, it is refused
    ASSERT_TRUE(a.summary.usable()) << a.summary.reason;
    EXPECT_EQ(b.summary.status, Status::BadInput);
    EXPECT_NE(b.summary.reason.find("does not increase"), std::string::npos) << b.summary.reason;
    return;
  }
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(relative_error(b.params.Q, a.params.Q), kRoundOff);
  EXPECT_LT(relative_error(b.params.h_nT, a.params.h_nT, d.truth->B_nav_background_nT.norm()), kRoundOff);
}

TEST_P(IntrinsicLaws, CalibratedDataCalibratesToIdentity) {
  Dataset d = trial_for(well_conditioned(), 5);
  Experiment e = experiment(d, ExperimentKind::Intrinsic);
  for (Sample& s : e.samples) s.raw_nT[1] = d.truth->calibration.intrinsic[1].apply(s.raw_nT[1]);
  const IntrinsicResult r = estimator.estimate(intrinsic_data(e, 1));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(relative_error(r.params.Q, Mat3::Identity()), kExact);
  EXPECT_LT(r.params.h_nT.norm() / d.truth->B_nav_background_nT.norm(), kExact);
}

TEST_P(IntrinsicLaws, OnThePaperPlanRecoversOrSaysWhyNot) {
  const Dataset d = trial_for(paper_plans(), 6);
  const Experiment& e = experiment(d, ExperimentKind::Intrinsic);
  for (std::size_t v = 0; v < d.geometry.sensor_count(); ++v) {
    const IntrinsicResult r = estimator.estimate(intrinsic_data(e, v));
    if (r.summary.usable()) {
      EXPECT_LT(relative_error(r.params.Q, d.truth->calibration.intrinsic[v].Q), kExact) << r.summary.reason;
    } else {
      EXPECT_FALSE(r.summary.reason.empty());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, IntrinsicLaws, ::testing::ValuesIn(intrinsic_estimator_names()));

// ---- stage 2 ----------------------------------------------------------------------------

class InterSensorLaws : public ::testing::TestWithParam<std::string> {
 protected:
  InterSensorEstimator estimator = make_inter_sensor_estimator(GetParam());
};

TEST_P(InterSensorLaws, NoiselessDataRecoversTheTruth) {
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), k);
    const Calibration& truth = d.truth->calibration;
    const Experiment& e = experiment(d, ExperimentKind::InterSensor);
    for (std::size_t v = 1; v < d.geometry.sensor_count(); ++v) {
      const InterSensorOutcome r = estimator.estimate(e, intrinsic_only(truth), v);
      ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
      const Mat3 M_true = truth.R_array_sensor[v] * truth.intrinsic[v].Q;
      EXPECT_LT(relative_error(sensor_to_array(r, truth.intrinsic[v]), M_true), kExact) << "sensor " << v + 1;
    }
  }
}

TEST_P(InterSensorLaws, ShuffledSamplesGiveTheSameAnswer) {
  if (takes_a_record(GetParam())) GTEST_SKIP() << "a time series: the order of its samples is data";
  const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), 4);
  const Calibration upstream = intrinsic_only(d.truth->calibration);
  const Experiment& e = experiment(d, ExperimentKind::InterSensor);
  const InterSensorOutcome a = estimator.estimate(e, upstream, 3);
  const InterSensorOutcome b = estimator.estimate(shuffled(e), upstream, 3);
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(relative_error(sensor_to_array(b, upstream.intrinsic[3]), sensor_to_array(a, upstream.intrinsic[3])),
            kRoundOff);
}

TEST_P(InterSensorLaws, CalibratedDataCalibratesToIdentity) {
  const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), 5);
  const Calibration& truth = d.truth->calibration;
  Experiment e = experiment(d, ExperimentKind::InterSensor);
  for (Sample& s : e.samples) {
    for (std::size_t v = 0; v < s.raw_nT.size(); ++v) s.raw_nT[v] = truth.to_array(v, s.raw_nT[v]);
  }
  const InterSensorOutcome r = estimator.estimate(e, Calibration::identity(d.geometry.sensor_count()), 2);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(relative_error(sensor_to_array(r, IntrinsicParams{}), Mat3::Identity()), kExact);
  if (r.replaces_intrinsic) {
    EXPECT_LT(r.replaces_intrinsic->h_nT.norm() / d.truth->B_nav_background_nT.norm(), kExact);
  }
}

TEST_P(InterSensorLaws, OnThePaperPlanRecoversOrSaysWhyNot) {
  const Dataset d = trial(for_estimator(paper_plans(), GetParam()), 6);
  const Calibration& truth = d.truth->calibration;
  const Experiment& e = experiment(d, ExperimentKind::InterSensor);
  for (std::size_t v = 1; v < d.geometry.sensor_count(); ++v) {
    const InterSensorOutcome r = estimator.estimate(e, intrinsic_only(truth), v);
    if (r.summary.usable()) {
      EXPECT_LT(relative_error(sensor_to_array(r, truth.intrinsic[v]), truth.R_array_sensor[v] * truth.intrinsic[v].Q),
                kExact);
    } else {
      EXPECT_FALSE(r.summary.reason.empty());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, InterSensorLaws, ::testing::ValuesIn(inter_sensor_estimator_names()));

// ---- stage 3 ----------------------------------------------------------------------------

class InsLaws : public ::testing::TestWithParam<std::string> {
 protected:
  InsEstimator estimator = make_ins_estimator(GetParam());

  InsData data_of(const Dataset& d, const Experiment& e, const Calibration& upstream) const {
    InsData data = ins_data(e, upstream);
    data.B_nav_nT = d.truth->B_nav_background_nT;  // wahba_known_field's model value, exact here
    return data;
  }
};

TEST_P(InsLaws, NoiselessDataRecoversTheTruth) {
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), k);
    const RotationResult r =
        estimator.estimate(data_of(d, experiment(d, ExperimentKind::InsAlignment), d.truth->calibration));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT(rotation_angle_rad(r.R * d.truth->calibration.R_ins_array.transpose()), kExact);
  }
}

TEST_P(InsLaws, ShuffledSamplesGiveTheSameAnswer) {
  if (takes_a_record(GetParam())) GTEST_SKIP() << "a time series: the order of its samples is data";
  const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), 4);
  const Experiment& e = experiment(d, ExperimentKind::InsAlignment);
  const RotationResult a = estimator.estimate(data_of(d, e, d.truth->calibration));
  const RotationResult b = estimator.estimate(data_of(d, shuffled(e), d.truth->calibration));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(rotation_angle_rad(b.R * a.R.transpose()), kRoundOff);
}

TEST_P(InsLaws, CalibratedDataCalibratesToIdentity) {
  const Dataset d = trial(for_estimator(well_conditioned(), GetParam()), 5);
  Calibration aligned = d.truth->calibration;
  Experiment e = experiment(d, ExperimentKind::InsAlignment);
  for (Sample& s : e.samples) {
    for (std::size_t v = 0; v < s.raw_nT.size(); ++v) s.raw_nT[v] = aligned.to_ins(v, s.raw_nT[v]);
  }
  const RotationResult r = estimator.estimate(data_of(d, e, Calibration::identity(d.geometry.sensor_count())));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(rotation_angle_rad(r.R), kExact);
}

TEST_P(InsLaws, OneSweepAxisIsReportedUnobservable) {
  sim::SimConfig c = well_conditioned();
  sim::SweepPlan one_axis;
  one_axis.axes = {sim::ArrayAxis::Z};
  one_axis.step_deg = 10.0;
  c.experiments[2].poses = one_axis;
  const Dataset d = trial(for_estimator(c, GetParam()), 7);
  const RotationResult r =
      estimator.estimate(data_of(d, experiment(d, ExperimentKind::InsAlignment), d.truth->calibration));
  if (GetParam() == "wahba_known_field") {
    // With the nav field known, one axis still fixes R: the readings span the plane normal to
    // the axis and the known field adds the third direction.
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT(rotation_angle_rad(r.R * d.truth->calibration.R_ins_array.transpose()), kExact);
  } else {
    EXPECT_EQ(r.summary.status, Status::Unobservable) << to_string(r.summary.status) << ": " << r.summary.reason;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, InsLaws, ::testing::ValuesIn(ins_estimator_names()));

// ---- the whole system at once ----------------------------------------------------------

class JointLaws : public ::testing::TestWithParam<std::string> {
 protected:
  JointEstimator estimator = make_joint_estimator(GetParam());

  /// Largest error: Q relative, h over |B|, rotation angles.
  static double worst_error(const Calibration& est, const Calibration& truth, double field_nT) {
    double worst = rotation_angle_rad(est.R_ins_array * truth.R_ins_array.transpose());
    for (std::size_t v = 0; v < truth.sensor_count(); ++v) {
      worst = std::max({worst, relative_error(est.intrinsic[v].Q, truth.intrinsic[v].Q),
                        relative_error(est.intrinsic[v].h_nT, truth.intrinsic[v].h_nT, field_nT),
                        rotation_angle_rad(est.R_array_sensor[v] * truth.R_array_sensor[v].transpose())});
    }
    return worst;
  }
};

TEST_P(JointLaws, NoiselessDataRecoversTheTruth) {
  for (std::uint64_t k = 0; k < 2; ++k) {
    const Dataset d = trial(well_conditioned(), k);
    const joint::Result r = estimator.estimate(joint::data(d, joint_start::perturbed(d.truth->calibration)));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT(worst_error(r.calibration, d.truth->calibration, d.truth->B_nav_background_nT.norm()), kExact);
  }
}

TEST_P(JointLaws, ShuffledSamplesGiveTheSameAnswer) {
  const Dataset d = trial(well_conditioned(), 4);
  Dataset reordered = d;
  for (Experiment& e : reordered.experiments) e = shuffled(e);
  const Calibration start = joint_start::perturbed(d.truth->calibration);
  const joint::Result a = estimator.estimate(joint::data(d, start));
  const joint::Result b = estimator.estimate(joint::data(reordered, start));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(worst_error(b.calibration, a.calibration, d.truth->B_nav_background_nT.norm()), kRoundOff);
}

TEST_P(JointLaws, CalibratedDataCalibratesToIdentity) {
  Dataset d = trial(well_conditioned(), 5);
  const Calibration& truth = d.truth->calibration;
  for (Experiment& e : d.experiments) {
    for (Sample& s : e.samples) {
      for (std::size_t v = 0; v < s.raw_nT.size(); ++v) s.raw_nT[v] = truth.to_array(v, s.raw_nT[v]);
    }
  }
  // What remains to calibrate is R_ins_array alone.
  Calibration aligned = Calibration::identity(d.geometry.sensor_count());
  aligned.R_ins_array = truth.R_ins_array;
  const joint::Result r = estimator.estimate(joint::data(d, joint_start::perturbed(aligned)));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(worst_error(r.calibration, aligned, d.truth->B_nav_background_nT.norm()), kExact);
}

TEST_P(JointLaws, OnThePaperPlanRecoversOrSaysWhyNot) {
  const Dataset d = trial(paper_plans(), 6);
  const joint::Result r = estimator.estimate(joint::data(d, joint_start::perturbed(d.truth->calibration)));
  if (r.summary.usable()) {
    EXPECT_LT(worst_error(r.calibration, d.truth->calibration, d.truth->B_nav_background_nT.norm()), kExact);
  } else {
    EXPECT_FALSE(r.summary.reason.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, JointLaws, ::testing::ValuesIn(joint_estimator_names()));

TEST(Registry, UnknownNamesAndOptionsAreClearErrors) {
  EXPECT_THROW(make_intrinsic_estimator("ellipse"), std::invalid_argument);
  try {
    make_inter_sensor_estimator("paper_lm", nlohmann::json{{"solvr", "ceres"}});
    FAIL() << "an unknown option was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("solvr"), std::string::npos) << e.what();
  }
  try {
    make_ins_estimator("plane_normal", nlohmann::json{{"solver", "gauss"}});
    FAIL() << "an unknown solver was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gauss"), std::string::npos) << e.what();
  }
  try {
    make_joint_estimator("joint", nlohmann::json{{"linear_solver", "qr"}});
    FAIL() << "an unknown linear solver was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("linear_solver"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mgtcal
