#include <gtest/gtest.h>

#include "estimators/stage2/rotation_fit.hpp"
#include "estimators/stage3/dot_product.hpp"
#include "estimators/stage3/wahba.hpp"
#include "estimators/stage3/wahba_known_field.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using synthetic::angle_between;
using synthetic::kEpsilon;

InsData turntable(const std::string& axes, double noise_nT, std::uint64_t seed, bool with_field,
                  const Mat3& R = synthetic::true_R_ins_array(), const Vec3& B_nav_nT = synthetic::field_nav_nT()) {
  std::mt19937_64 rng(seed);
  return synthetic::ins(synthetic::sweeps(axes, 10.0), R, noise_nT, 0.0, rng, with_field, B_nav_nT);
}

// LM on zero residuals (see test_stage2_paper_lm.cpp); the closed form to kappa eps.
double lm_tolerance() { return wahba::Options{}.solver.parameter_tolerance + 100.0 * kEpsilon; }
double closed_form_tolerance(const RotationResult& r) { return 100.0 * r.summary.condition_number * kEpsilon; }

/// The free-field objective by its definition: the spread of C_i R B_i about their mean.
double nav_spread(const InsData& data, const Mat3& R) {
  std::vector<Vec3> B;
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < data.B_array_nT.size(); ++i) {
    B.push_back(C_nav_ins_from_attitude(data.ins_deg[i]) * R * data.B_array_nT[i]);
    mean += B.back() / static_cast<double>(data.B_array_nT.size());
  }
  double spread = 0.0;
  for (const Vec3& b : B) spread += (b - mean).squaredNorm() / static_cast<double>(B.size());
  return spread;
}

TEST(Stage3Wahba, RecoversTruthFromNoiselessData) {
  const InsData data = turntable("zx", 0.0, 1, false);
  for (bool from_dot_product : {false, true}) {
    wahba::Options options;
    options.start_from_dot_product = from_dot_product;
    const RotationResult r = wahba::estimate(data, options);
    ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
    EXPECT_LT(angle_between(r.R, synthetic::true_R_ins_array()), lm_tolerance()) << r.summary.reason;
  }
}

// Fluxgate noise only (exact INS attitudes): the predicted covariance of R, free field and
// all, agrees with the spread of the estimates over 200 trials; and so does dot_product's.
TEST(Stage3Wahba, PredictedCovarianceMatchesMonteCarlo) {
  constexpr int kTrials = 200;
  const Mat3 R_true = synthetic::true_R_ins_array();
  synthetic::WhitenedRotationErrors wahba_errors, dot_product_errors;
  for (int t = 0; t < kTrials; ++t) {
    const InsData data = turntable("zx", 20.0, 1000 + static_cast<std::uint64_t>(t), true);
    const RotationResult w = wahba::estimate(data), d = dot_product::estimate(data);
    ASSERT_TRUE(w.summary.usable() && w.summary.covariance) << w.summary.reason;
    ASSERT_TRUE(d.summary.usable() && d.summary.covariance) << d.summary.reason;
    wahba_errors.add(w.R, R_true, *w.summary.covariance);
    dot_product_errors.add(d.R, R_true, *d.summary.covariance);
  }
  wahba_errors.expect_standard();
  dot_product_errors.expect_standard();
}

TEST(Stage3Wahba, ReportedCostIsTheNavigationFrameSpread) {
  const InsData data = turntable("zx", 5.0, 2, false);
  const RotationResult r = wahba::estimate(data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_NEAR(r.summary.final_cost, nav_spread(data, r.R), 1e-10 * r.summary.final_cost);
  EXPECT_NEAR(r.summary.initial_cost, nav_spread(data, Mat3::Identity()), 1e-10 * r.summary.initial_cost);
}

// Unlike objective (34) and the dot product, the free-field objective has no exact mirror: the
// 180-degree turn about V_1 x V_2 spreads the navigation-frame field by about the field itself.
// LM from the identity towards a truth that far stops in a spurious minimum, which is reported.
TEST(Stage3Wahba, FarTruthIsFoundFromTheDotProductNotFromTheIdentity) {
  const Mat3 R = synthetic::true_R_ins_array();
  const Mat3 R_far = so3_exp(kPi * (R * Vec3::UnitY())) * R;
  const InsData data = turntable("zx", 0.0, 3, true, R_far);
  EXPECT_GT(nav_spread(data, R), 0.1 * synthetic::field_nav_nT().squaredNorm());

  const RotationResult from_identity = wahba::estimate(data);
  EXPECT_EQ(from_identity.summary.status, Status::NotConverged);
  EXPECT_NE(from_identity.summary.reason.find("spurious local minimum"), std::string::npos)
      << from_identity.summary.reason;

  wahba::Options options;
  options.start_from_dot_product = true;
  const RotationResult from_dot = wahba::estimate(data, options);
  ASSERT_EQ(from_dot.summary.status, Status::Converged) << from_dot.summary.reason;
  EXPECT_LT(angle_between(from_dot.R, R_far), lm_tolerance());
}

// A heading error common to all samples turns every C_i R B_i by the same Rz: B_n absorbs it.
TEST(Stage3Wahba, CommonHeadingErrorIsAbsorbedByTheFreeField) {
  InsData data = turntable("zx", 3.0, 4, true);
  const RotationResult reference = wahba::estimate(data);
  for (InsAttitudeDeg& a : data.ins_deg) a.yaw_deg += 0.5;
  const RotationResult shifted = wahba::estimate(data);
  ASSERT_TRUE(reference.summary.usable() && shifted.summary.usable());
  EXPECT_LT(synthetic::mahalanobis(shifted.R, reference.R, *reference.summary.covariance), synthetic::kSameMinimum);
}

TEST(Stage3Wahba, AnalyticJacobianMatchesNumericAndAutomatic) {
  const InsData data = turntable("zx", 5.0, 5, false);
  std::vector<Mat3> C;
  for (const auto& a : data.ins_deg) C.push_back(C_nav_ins_from_attitude(a));
  const wahba::FreeField model(C, data.B_array_nT);
  Eigen::VectorXd x(6);
  x << 0.2, -0.4, 1.3, 0.1, 0.5, -0.8;
  synthetic::expect_jacobians_agree(model, x);
}

TEST(Stage3Wahba, ShuffledAndAlignedData) {
  const InsData data = turntable("zx", 5.0, 6, false);
  const RotationResult a = wahba::estimate(data);
  const RotationResult b = wahba::estimate(synthetic::shuffled(data, 8));
  ASSERT_TRUE(a.summary.usable() && b.summary.usable());
  EXPECT_LT(synthetic::mahalanobis(b.R, a.R, *a.summary.covariance), synthetic::kSameMinimum);

  const RotationResult aligned = wahba::estimate(turntable("zx", 0.0, 7, false, Mat3::Identity()));
  ASSERT_TRUE(aligned.summary.usable()) << aligned.summary.reason;
  EXPECT_LT(angle_between(aligned.R, Mat3::Identity()), lm_tolerance());
}

TEST(Stage3Wahba, DegenerateDataFailsWithAReason) {
  const RotationResult single = wahba::estimate(turntable("z", 1.0, 8, false));
  EXPECT_EQ(single.summary.status, Status::Unobservable);
  EXPECT_NE(single.summary.reason.find("one axis"), std::string::npos) << single.summary.reason;

  InsData with_nan = turntable("zx", 1.0, 9, false);
  with_nan.B_array_nT[0].x() = kNaN;
  EXPECT_EQ(wahba::estimate(with_nan).summary.status, Status::BadInput);

  wahba::Options options;
  options.max_relative_residual = 0.0;
  EXPECT_NE(options.validate().find("max_relative_residual"), std::string::npos);
  options = {};
  options.solver.function_tolerance = 0.0;
  EXPECT_NE(options.validate().find("solver.function_tolerance"), std::string::npos);
}

// With the field given, one sweep is enough: the readings turn on a cone about the table axis.
TEST(Stage3WahbaKnownField, OneSweepSuffices) {
  const InsData data = turntable("z", 0.0, 10, true);
  const RotationResult r = wahba_known_field::estimate(data);
  ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
  EXPECT_LT(angle_between(r.R, synthetic::true_R_ins_array()), closed_form_tolerance(r));
  EXPECT_EQ(r.summary.iterations, 0);
}

// Free and known-field answers on the same noisy data agree within their combined uncertainty
// (4 sd in the Mahalanobis sense of P_free + P_known; the estimates are positively correlated,
// so the difference is, if anything, smaller).
TEST(Stage3WahbaKnownField, AgreesWithTheFreeFieldWithinUncertainty) {
  const InsData data = turntable("zx", 5.0, 11, true);
  const RotationResult known = wahba_known_field::estimate(data);
  const RotationResult free = wahba::estimate(data);
  ASSERT_TRUE(known.summary.usable() && free.summary.usable());
  const Eigen::MatrixXd P = *known.summary.covariance + *free.summary.covariance;
  EXPECT_LT(synthetic::mahalanobis(known.R, free.R, P), 4.0);
  EXPECT_GT(angle_between(known.R, free.R), 0.0);
}

// The price of the given field: the full attitude enters, so a heading error delta biases R
// (the dot product and the free field are immune to it). To first order the bias is the
// least-squares left rotation w that absorbs the target errors r_i = R B_i - C_i'^T B_nav:
// w = (J^T J)^-1 sum_i r_i x c_i with c_i = R B_i (rotation_fit.hpp); the neglected terms are
// O(delta |w|).
TEST(Stage3WahbaKnownField, HeadingErrorBiasesItAsPredicted) {
  const Mat3 R = synthetic::true_R_ins_array();
  const double delta_deg = 0.5;
  InsData data = turntable("zx", 0.0, 12, true);
  std::vector<Vec3> c;
  Vec3 rhs = Vec3::Zero();
  for (std::size_t i = 0; i < data.B_array_nT.size(); ++i) {
    data.ins_deg[i].yaw_deg += delta_deg;
    c.push_back(R * data.B_array_nT[i]);
    const Vec3 r = c.back() - C_nav_ins_from_attitude(data.ins_deg[i]).transpose() * *data.B_nav_nT;
    rhs += r.cross(c.back());
  }
  const Vec3 predicted = rotation_fit::left_information(c).inverse() * rhs;
  const RotationResult result = wahba_known_field::estimate(data);
  ASSERT_TRUE(result.summary.usable()) << result.summary.reason;
  const Vec3 bias = so3_log(result.R * R.transpose());
  EXPECT_GT(bias.norm(), 0.1 * deg_to_rad(delta_deg));
  EXPECT_LT((bias - predicted).norm(), deg_to_rad(delta_deg) * predicted.norm());
}

TEST(Stage3WahbaKnownField, DegenerateDataFailsWithAReason) {
  // A vertical field and a vertical table axis: every reading is the same vector.
  const RotationResult along = wahba_known_field::estimate(
      turntable("z", 0.0, 13, true, synthetic::true_R_ins_array(), Vec3(0.0, 0.0, -50000.0)));
  EXPECT_EQ(along.summary.status, Status::Unobservable);
  EXPECT_NE(along.summary.reason.find("parallel"), std::string::npos) << along.summary.reason;

  const RotationResult no_field = wahba_known_field::estimate(turntable("zx", 1.0, 14, false));
  EXPECT_EQ(no_field.summary.status, Status::BadInput);
  EXPECT_NE(no_field.summary.reason.find("B_nav_nT"), std::string::npos);

  InsData nan_field = turntable("zx", 1.0, 15, true);
  nan_field.B_nav_nT->y() = kNaN;
  EXPECT_EQ(wahba_known_field::estimate(nan_field).summary.status, Status::BadInput);

  wahba_known_field::Options options;
  options.rank_tolerance = -1.0;
  EXPECT_NE(options.validate().find("rank_tolerance"), std::string::npos);
}

}  // namespace
}  // namespace mgtcal
