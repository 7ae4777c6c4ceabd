#include <gtest/gtest.h>

#include "estimators/stage3/plane_normal.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

// The paper's INS experiment: sweeps about array z and x, 10-degree steps (72 poses).
InsData paper_data(double noise_nT, double attitude_noise_deg, std::uint64_t seed,
                   const Mat3& R = synthetic::true_R_ins_array()) {
  std::mt19937_64 rng(seed);
  return synthetic::ins(synthetic::sweeps("zx", 10.0), R, noise_nT, attitude_noise_deg, rng);
}

// LM on zero-residual data: see test_stage2_paper_lm.cpp.
double noiseless_tolerance(const plane_normal::Options& options) {
  return options.solver.parameter_tolerance + 100.0 * kEpsilon;
}

/// Objective (34) by its definition, the mean over within-sweep pairs, with the sweep axes
/// (ins frame) given: for the "zx" sweeps they are R_true e_z and R_true e_x.
double objective_34(const InsData& data, const Mat3& R, const std::vector<Vec3>& axis_ins) {
  double sum = 0.0, pairs = 0.0;
  for (std::size_t i = 0; i < data.B_array_nT.size(); ++i) {
    for (std::size_t j = i + 1; j < data.B_array_nT.size(); ++j) {
      if (data.sweep[i] != data.sweep[j]) continue;
      sum += std::pow(axis_ins[data.sweep[i]].dot(R * (data.B_array_nT[i] - data.B_array_nT[j])), 2);
      pairs += 1.0;
    }
  }
  return sum / pairs;
}

std::vector<Vec3> true_axes(const Mat3& R) { return {R * Vec3::UnitZ(), R * Vec3::UnitX()}; }

TEST(Stage3PlaneNormal, RecoversTruthFromNoiselessData) {
  const InsData data = paper_data(0.0, 0.0, 1);
  for (bool from_normals : {false, true}) {
    plane_normal::Options options;
    options.start_from_normals = from_normals;
    const RotationResult r = plane_normal::estimate(data, options);
    ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
    EXPECT_LT(angle_between(r.R, synthetic::true_R_ins_array()), noiseless_tolerance(options));
  }
}

// With exact INS attitudes every W_0 with a component across the (vertical) table axis gives
// the same normals to round-off, hence the same minimum of the noisy objective.
TEST(Stage3PlaneNormal, AnswerDoesNotDependOnW0) {
  const InsData data = paper_data(5.0, 0.0, 2);
  const RotationResult reference = plane_normal::estimate(data);
  ASSERT_TRUE(reference.summary.usable()) << reference.summary.reason;
  for (const Vec3& W0 : {Vec3(1.0, 0.0, 0.0), Vec3(0.3, -0.5, 0.8), Vec3(0.0, 2.0, -7.0)}) {
    plane_normal::Options options;
    options.w0 = {W0.x(), W0.y(), W0.z()};
    const RotationResult r = plane_normal::estimate(data, options);
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_LT(synthetic::mahalanobis(r.R, reference.R, *reference.summary.covariance), synthetic::kSameMinimum)
        << W0.transpose();
  }
}

TEST(Stage3PlaneNormal, W0AlongTheTableAxisIsRejected) {
  plane_normal::Options options;
  options.w0 = {0.0, 0.0, 1.0};
  const RotationResult r = plane_normal::estimate(paper_data(0.0, 0.0, 3), options);
  EXPECT_EQ(r.summary.status, Status::Unobservable);
  EXPECT_NE(r.summary.reason.find("W_0 is parallel"), std::string::npos) << r.summary.reason;
}

// The analysis in plane_normal.hpp: with perpendicular sweep axes V_1, V_2 the objective
// vanishes at R and at its 180-degree turns about V_1, V_2 and V_1 x V_2, and not elsewhere
// (a turn about V_1 + V_2, say).
TEST(Stage3PlaneNormal, ObjectiveHasFourExactMinimaForPerpendicularSweeps) {
  const Mat3 R = synthetic::true_R_ins_array();
  const InsData data = paper_data(0.0, 0.0, 4);
  const std::vector<Vec3> V = true_axes(R);
  const double scale = objective_34(data, Mat3::Identity(), V);
  ASSERT_GT(scale, 0.0);
  for (const Vec3& axis : {V[0], V[1], Vec3(V[0].cross(V[1]))}) {
    const Mat3 mirror = so3_exp(kPi * axis.normalized()) * R;
    EXPECT_LT(objective_34(data, mirror, V), 1e-20 * scale);
    EXPECT_GT(angle_between(mirror, R), 3.0);
  }
  EXPECT_LT(objective_34(data, R, V), 1e-20 * scale);
  EXPECT_GT(objective_34(data, so3_exp(kPi * (V[0] + V[1]).normalized()) * R, V), scale);
}

// A truth 180 deg from the identity about the z sweep's axis puts a mirror minimum next to
// the paper's zero start: it must be reported, and the start from the oriented normals avoids it.
TEST(Stage3PlaneNormal, MirrorMinimumIsReportedNotReturned) {
  const Mat3 R = synthetic::true_R_ins_array();
  const Mat3 R_far = so3_exp(kPi * (R * Vec3::UnitZ())) * R;
  const InsData data = paper_data(0.0, 0.0, 5, R_far);
  const RotationResult from_zero = plane_normal::estimate(data);
  EXPECT_EQ(from_zero.summary.status, Status::NotConverged);
  EXPECT_NE(from_zero.summary.reason.find("mirror minimum"), std::string::npos) << from_zero.summary.reason;

  plane_normal::Options options;
  options.start_from_normals = true;
  const RotationResult from_normals = plane_normal::estimate(data, options);
  ASSERT_EQ(from_normals.summary.status, Status::Converged) << from_normals.summary.reason;
  EXPECT_LT(angle_between(from_normals.R, R_far), noiseless_tolerance(options));
}

// The m-residual form of the pair sum reproduces the definition: the reported cost equals the
// brute-force mean over pairs at the answer (exact INS, so the estimated normals are exact).
TEST(Stage3PlaneNormal, ReportedCostIsTheMeanOverPairs) {
  const InsData data = paper_data(5.0, 0.0, 6);
  const RotationResult r = plane_normal::estimate(data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  const double brute_force = objective_34(data, r.R, true_axes(synthetic::true_R_ins_array()));
  EXPECT_NEAR(r.summary.final_cost, brute_force, 1e-10 * brute_force);
  EXPECT_NEAR(r.summary.initial_cost, objective_34(data, Mat3::Identity(), true_axes(synthetic::true_R_ins_array())),
              1e-10 * r.summary.initial_cost);
}

TEST(Stage3PlaneNormal, ShuffledAndRelabelledSamplesGiveTheSameAnswer) {
  const InsData data = paper_data(5.0, 0.01, 7);
  const RotationResult reference = plane_normal::estimate(data);
  ASSERT_TRUE(reference.summary.usable()) << reference.summary.reason;
  InsData relabelled = synthetic::shuffled(data, 3);
  for (int& k : relabelled.sweep) k = k == 0 ? 17 : 4;  // other indices, other order
  const RotationResult r = plane_normal::estimate(relabelled);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(synthetic::mahalanobis(r.R, reference.R, *reference.summary.covariance), synthetic::kSameMinimum);
}

TEST(Stage3PlaneNormal, AlignedDataGivesTheIdentity) {
  const RotationResult r = plane_normal::estimate(paper_data(0.0, 0.0, 8, Mat3::Identity()));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, Mat3::Identity()), 1e3 * kEpsilon);
}

TEST(Stage3PlaneNormal, AllBackendsReachTheSameMinimum) {
  const InsData data = paper_data(5.0, 0.01, 9);
  const RotationResult reference = plane_normal::estimate(data);
  ASSERT_TRUE(reference.summary.usable()) << reference.summary.reason;
  const double cost_tolerance = synthetic::same_minimum_cost_tolerance(data.B_array_nT.size(), 3);
  for (Backend backend : {Backend::CeresAutoDiff, Backend::CeresAnalytic, Backend::NloptSubplex,
                          Backend::NloptNelderMead, Backend::NloptLbfgs}) {
    plane_normal::Options options;
    options.solver.backend = backend;
    const RotationResult r = plane_normal::estimate(data, options);
    EXPECT_EQ(r.summary.status, Status::Converged) << to_string(backend) << ": " << r.summary.reason;
    EXPECT_LT(synthetic::mahalanobis(r.R, reference.R, *reference.summary.covariance), synthetic::kSameMinimum)
        << to_string(backend);
    EXPECT_NEAR(r.summary.final_cost, reference.summary.final_cost, cost_tolerance * reference.summary.final_cost)
        << to_string(backend);
  }
}

TEST(Stage3PlaneNormal, AnalyticJacobianMatchesNumericAndAutomatic) {
  std::mt19937_64 rng(10);
  std::vector<plane_normal::Objective34::Term> terms;
  for (int i = 0; i < 8; ++i)
    terms.push_back({synthetic::gaussian(1.0, rng).normalized(), synthetic::gaussian(3e4, rng), 0.1 * (i + 1)});
  const plane_normal::Objective34 objective(terms);
  for (const Vec3& e : {Vec3(0.0, 0.0, 0.0), Vec3(0.4, -1.1, 2.3)})
    synthetic::expect_jacobians_agree(objective, Eigen::VectorXd(e));
}

TEST(Stage3PlaneNormal, DegenerateDataFailsWithAReason) {
  std::mt19937_64 rng(11);
  const Mat3 R = synthetic::true_R_ins_array();
  const RotationResult single = plane_normal::estimate(synthetic::ins(synthetic::sweeps("z", 10.0), R, 1.0, 0.0, rng));
  EXPECT_EQ(single.summary.status, Status::Unobservable) << single.summary.reason;

  const std::vector<synthetic::Pose> identical(20, synthetic::Pose{Mat3::Identity(), 0});
  EXPECT_EQ(plane_normal::estimate(synthetic::ins(identical, R, 1.0, 0.0, rng)).summary.status, Status::Unobservable);

  // Two sweeps that turn about the same ins axis (the same mounting twice).
  std::vector<synthetic::Pose> same_axis = synthetic::sweeps("zz", 20.0);
  const RotationResult parallel = plane_normal::estimate(synthetic::ins(same_axis, R, 1.0, 0.0, rng));
  EXPECT_EQ(parallel.summary.status, Status::Unobservable) << parallel.summary.reason;

  // Random attitudes: the INS turns about many axes, but there is no sweep to take a plane from.
  const RotationResult no_sweeps =
      plane_normal::estimate(synthetic::ins(synthetic::random_poses(30, rng), R, 1.0, 0.0, rng));
  EXPECT_EQ(no_sweeps.summary.status, Status::Unobservable);
  EXPECT_NE(no_sweeps.summary.reason.find("found 0 sweep"), std::string::npos) << no_sweeps.summary.reason;

  // Random attitudes labelled as one sweep: not a single-axis rotation.
  InsData not_a_sweep = synthetic::ins(synthetic::random_poses(30, rng), R, 1.0, 0.0, rng);
  for (std::size_t i = 0; i < not_a_sweep.sweep.size(); ++i) not_a_sweep.sweep[i] = i < 15 ? 0 : 1;
  const RotationResult bad_sweep = plane_normal::estimate(not_a_sweep);
  EXPECT_EQ(bad_sweep.summary.status, Status::BadInput);
  EXPECT_NE(bad_sweep.summary.reason.find("not a single-axis rotation"), std::string::npos) << bad_sweep.summary.reason;

  InsData short_sweep = paper_data(1.0, 0.0, 12);
  short_sweep.sweep[0] = 5;
  short_sweep.sweep[1] = 5;
  EXPECT_EQ(plane_normal::estimate(short_sweep).summary.status, Status::TooFewSamples);

  InsData with_nan = paper_data(1.0, 0.0, 13);
  with_nan.B_array_nT[30].z() = kNaN;
  const RotationResult nan_result = plane_normal::estimate(with_nan);
  EXPECT_EQ(nan_result.summary.status, Status::BadInput);
  EXPECT_NE(nan_result.summary.reason.find("B_array_nT[30]"), std::string::npos);
}

TEST(Stage3PlaneNormal, BadOptionsNameTheField) {
  plane_normal::Options options;
  EXPECT_EQ(options.validate(), "");
  options.w0 = {0.0, 0.0, 0.0};
  EXPECT_NE(options.validate().find("w0_east"), std::string::npos);
  options = {};
  options.max_nonplanarity = 0.0;
  EXPECT_NE(options.validate().find("max_nonplanarity"), std::string::npos);
  options = {};
  options.observability.min_rotation_deg = -1.0;
  EXPECT_NE(options.validate().find("min_rotation_deg"), std::string::npos);
  EXPECT_EQ(plane_normal::estimate(paper_data(1.0, 0.0, 14), options).summary.status, Status::BadInput);

  const auto read = options_from_json<plane_normal::Options>(
      {{"w0_up", 0.0}, {"solver", "ceres_analytic"}, {"min_axis_separation_deg", 10.0}}, "plane_normal");
  EXPECT_EQ(read.w0.up, 0.0);
  EXPECT_EQ(read.solver.backend, Backend::CeresAnalytic);
  EXPECT_EQ(read.observability.min_axis_separation_deg, 10.0);
}

}  // namespace
}  // namespace mgtcal
