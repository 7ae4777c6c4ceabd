#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "estimators/stage3/dot_product.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

InsData turntable(double noise_nT, std::uint64_t seed, bool with_field, const Mat3& R = synthetic::true_R_ins_array(),
                  const Vec3& B_nav_nT = synthetic::field_nav_nT()) {
  std::mt19937_64 rng(seed);
  return synthetic::ins(synthetic::sweeps("zx", 10.0), R, noise_nT, 0.0, rng, with_field, B_nav_nT);
}

InsData rich_attitudes(double noise_nT, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return synthetic::ins(synthetic::random_poses(40, rng), synthetic::true_R_ins_array(), noise_nT, 0.0, rng);
}

// Closed form, then LM on zero residuals (see test_stage2_paper_lm.cpp): exact to the
// parameter tolerance plus round-off times the linear system's condition.
double noiseless_tolerance(const RotationResult& r) {
  return dot_product::Options{}.solver.parameter_tolerance + 100.0 * r.summary.condition_number * kEpsilon;
}

/// Mean of (u_i . R B_i - c)^2 at the best c, from its definition.
double invariant_spread(const InsData& data, const Mat3& R) {
  std::vector<double> d;
  for (std::size_t i = 0; i < data.B_array_nT.size(); ++i)
    d.push_back((C_nav_ins_from_attitude(data.ins_deg[i]).transpose() * Vec3::UnitZ()).dot(R * data.B_array_nT[i]));
  double mean = 0.0, spread = 0.0;
  for (double v : d) mean += v / static_cast<double>(d.size());
  for (double v : d) spread += (v - mean) * (v - mean) / static_cast<double>(d.size());
  return spread;
}

TEST(Stage3DotProduct, RecoversTruthFromNoiselessData) {
  const Mat3 R_true = synthetic::true_R_ins_array();
  for (const InsData& data : {turntable(0.0, 1, true), turntable(0.0, 1, false), rich_attitudes(0.0, 2)}) {
    for (bool refine : {true, false}) {
      dot_product::Options options;
      options.refine = refine;
      const RotationResult r = dot_product::estimate(data, options);
      ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
      EXPECT_LT(angle_between(r.R, R_true), noiseless_tolerance(r)) << r.summary.reason;
      EXPECT_EQ(r.summary.covariance.has_value(), refine);
    }
  }
}

// The header's claim: with unknowns vec(R) and c the homogeneous system has a four-dimensional
// null space on turntable data (so a linear solve cannot work there) and a one-dimensional one
// for rich attitudes.
TEST(Stage3DotProduct, FullLinearSystemIsRankDeficientOnTurntableData) {
  const auto null_dimension = [](const InsData& data) {
    Eigen::MatrixXd A(data.B_array_nT.size(), 10);
    for (std::size_t i = 0; i < data.B_array_nT.size(); ++i) {
      const Vec3 u = C_nav_ins_from_attitude(data.ins_deg[i]).transpose() * Vec3::UnitZ();
      const Vec3 b = data.B_array_nT[i] / synthetic::field_nav_nT().norm();
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) A(static_cast<Eigen::Index>(i), 3 * a + c) = u(a) * b(c);
      A(static_cast<Eigen::Index>(i), 9) = -1.0;
    }
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
    return static_cast<int>((s.array() < 1e3 * kEpsilon * s(0)).count());
  };
  EXPECT_EQ(null_dimension(turntable(0.0, 3, false)), 4);
  EXPECT_EQ(null_dimension(rich_attitudes(0.0, 4)), 1);
}

// The turntable ambiguity: R and its 180-degree turn about V_1 x V_2 fit the invariant exactly
// alike (with c and -c). The known field's sign of u . B_nav picks the truth; without it the
// estimator takes the candidate nearer the identity and says so.
TEST(Stage3DotProduct, TurntableSignAmbiguityNeedsTheField) {
  const Mat3 R = synthetic::true_R_ins_array();
  const Mat3 R_far = so3_exp(kPi * (R * Vec3::UnitY())) * R;  // V_1 x V_2 = R (e_z x e_x) = R e_y
  const RotationResult with_field = dot_product::estimate(turntable(0.0, 5, true, R_far));
  ASSERT_TRUE(with_field.summary.usable()) << with_field.summary.reason;
  EXPECT_LT(angle_between(with_field.R, R_far), noiseless_tolerance(with_field));

  const InsData data = turntable(0.0, 5, false, R_far);
  const RotationResult without = dot_product::estimate(data);
  ASSERT_TRUE(without.summary.usable()) << without.summary.reason;
  EXPECT_NE(without.summary.reason.find("nearer the identity"), std::string::npos) << without.summary.reason;
  EXPECT_GT(angle_between(without.R, R_far), 3.0);
  const double scale = invariant_spread(data, Mat3::Identity());
  EXPECT_LT(invariant_spread(data, without.R), 1e-20 * scale);
  EXPECT_LT(invariant_spread(data, R_far), 1e-20 * scale);
}

// INS attitude noise lifts turntable u_i a little out of their plane. The sign of the answer
// must still come from the field or the fit, not from det of a matrix whose third direction is
// noise (that chose the 180-degree mirror in most such trials), and the linear step alone must
// not fit that noise direction (it gave 9-degree errors). The error stays within a few
// attitude-noise standard deviations, with and without the refinement.
TEST(Stage3DotProduct, AttitudeNoiseNeitherFlipsNorSpoilsTheAnswer) {
  constexpr double kAttitudeNoiseDeg = 0.3;
  for (std::uint64_t seed = 20; seed < 40; ++seed) {
    for (bool with_field : {true, false}) {
      for (bool refine : {true, false}) {
        std::mt19937_64 rng(seed);
        const InsData data = synthetic::ins(synthetic::sweeps("zx", 10.0), synthetic::true_R_ins_array(), 0.5,
                                            kAttitudeNoiseDeg, rng, with_field);
        dot_product::Options options;
        options.refine = refine;
        const RotationResult r = dot_product::estimate(data, options);
        ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
        EXPECT_LT(angle_between(r.R, synthetic::true_R_ins_array()), 5.0 * kAttitudeNoiseDeg * kPi / 180.0)
            << "seed " << seed << ", field " << with_field << ", refine " << refine << ": " << r.summary.reason;
      }
    }
  }
}

// For u = up, u_i = C_i^T up does not depend on yaw: a heading error common to all samples
// leaves the answer exactly unchanged.
TEST(Stage3DotProduct, HeadingErrorsDoNotEnter) {
  InsData data = turntable(3.0, 6, true);
  const RotationResult reference = dot_product::estimate(data);
  for (InsAttitudeDeg& a : data.ins_deg) a.yaw_deg += 0.5;
  const RotationResult shifted = dot_product::estimate(data);
  ASSERT_TRUE(reference.summary.usable() && shifted.summary.usable());
  EXPECT_LT(synthetic::mahalanobis(shifted.R, reference.R, *reference.summary.covariance), synthetic::kSameMinimum);
}

// At the magnetic equator (u . B_nav = 0) each sweep's scale is free in the linear system, but
// the rotation-constrained problem is still determined: refine from the identity finds R.
TEST(Stage3DotProduct, HorizontalFieldNeedsTheRefinement) {
  const InsData data = turntable(0.0, 7, false, synthetic::true_R_ins_array(), Vec3(0.0, 30000.0, 0.0));
  dot_product::Options linear_only;
  linear_only.refine = false;
  const RotationResult linear = dot_product::estimate(data, linear_only);
  EXPECT_EQ(linear.summary.status, Status::Unobservable);
  EXPECT_NE(linear.summary.reason.find("null space"), std::string::npos) << linear.summary.reason;
  const RotationResult refined = dot_product::estimate(data);
  ASSERT_EQ(refined.summary.status, Status::Converged) << refined.summary.reason;
  EXPECT_LT(angle_between(refined.R, synthetic::true_R_ins_array()), noiseless_tolerance(refined));
}

TEST(Stage3DotProduct, AnalyticJacobianMatchesNumericAndAutomatic) {
  std::mt19937_64 rng(8);
  std::vector<Vec3> u, B;
  for (int i = 0; i < 10; ++i) {
    u.push_back(synthetic::gaussian(1.0, rng).normalized());
    B.push_back(synthetic::gaussian(3e4, rng));
  }
  const dot_product::Invariant invariant(u, B);
  Eigen::VectorXd x(4);
  x << 0.3, -0.8, 2.1, -0.7;
  synthetic::expect_jacobians_agree(invariant, x);
}

TEST(Stage3DotProduct, ShuffledSamplesGiveTheSameAnswer) {
  const InsData data = turntable(5.0, 9, false);
  const RotationResult a = dot_product::estimate(data);
  const RotationResult b = dot_product::estimate(synthetic::shuffled(data, 5));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(synthetic::mahalanobis(b.R, a.R, *a.summary.covariance), synthetic::kSameMinimum);
}

TEST(Stage3DotProduct, AlignedDataGivesTheIdentity) {
  const RotationResult r = dot_product::estimate(turntable(0.0, 10, false, Mat3::Identity()));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, Mat3::Identity()), noiseless_tolerance(r));
}

TEST(Stage3DotProduct, DegenerateDataFailsWithAReason) {
  std::mt19937_64 rng(11);
  const InsData single =
      synthetic::ins(synthetic::sweeps("z", 10.0), synthetic::true_R_ins_array(), 1.0, 0.0, rng, true);
  EXPECT_EQ(dot_product::estimate(single).summary.status, Status::Unobservable);

  const std::vector<synthetic::Pose> identical(20, synthetic::Pose{Mat3::Identity(), 0});
  EXPECT_EQ(dot_product::estimate(synthetic::ins(identical, Mat3::Identity(), 1.0, 0.0, rng)).summary.status,
            Status::Unobservable);

  InsData few = rich_attitudes(1.0, 12);
  few.B_array_nT.resize(8);
  few.ins_deg.resize(8);
  few.sweep.resize(8);
  EXPECT_EQ(dot_product::estimate(few).summary.status, Status::TooFewSamples);

  InsData with_nan = turntable(1.0, 13, false);
  with_nan.ins_deg[40].pitch_deg = kNaN;
  const RotationResult nan_result = dot_product::estimate(with_nan);
  EXPECT_EQ(nan_result.summary.status, Status::BadInput);
  EXPECT_NE(nan_result.summary.reason.find("ins_deg[40]"), std::string::npos);
}

TEST(Stage3DotProduct, BadOptionsNameTheField) {
  dot_product::Options options;
  EXPECT_EQ(options.validate(), "");
  options.u.up = 0.0;
  EXPECT_NE(options.validate().find("u_east"), std::string::npos);
  options = {};
  options.subspace_tolerance = 0.0;
  EXPECT_NE(options.validate().find("subspace_tolerance"), std::string::npos);
  options = {};
  options.rank_tolerance = 1.0;
  EXPECT_NE(options.validate().find("rank_tolerance"), std::string::npos);
  options = {};
  options.mirror_cost_ratio = 1.0;
  EXPECT_NE(options.validate().find("mirror_cost_ratio"), std::string::npos);
  EXPECT_EQ(dot_product::estimate(turntable(1.0, 14, false), options).summary.status, Status::BadInput);
  const auto read = options_from_json<dot_product::Options>({{"refine", false}, {"u_north", 1.0}}, "dot_product");
  EXPECT_FALSE(read.refine);
  EXPECT_EQ(read.u.north, 1.0);
}

}  // namespace
}  // namespace mgtcal
