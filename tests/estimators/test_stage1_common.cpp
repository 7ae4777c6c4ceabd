// The pieces the stage-1 estimators share.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/common.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

TEST(Stage1Common, ParameterVectorRoundTrip) {
  const IntrinsicParams p = to_params(typical_errors());
  for (double unit : {1.0, 5e4}) {
    const Eigen::VectorXd x = stage1::to_vector(p, unit);
    ASSERT_EQ(x.size(), stage1::kParameters);
    EXPECT_EQ(x(0), p.Q(0, 0));
    EXPECT_EQ(x(1), p.Q(0, 2));
    EXPECT_EQ(x(5), p.Q(2, 2));
    EXPECT_NEAR(x(6) * unit, p.h_nT.x(), 4 * kEps * p.h_nT.norm());
    const IntrinsicParams back = stage1::to_params(x, unit);
    EXPECT_EQ(back.Q, p.Q);
    EXPECT_LT((back.h_nT - p.h_nT).norm(), 4 * kEps * p.h_nT.norm());
  }
}

TEST(Stage1Common, CanonicalSignsKeepsTheMagnitudeAndFlipsTheCovariance) {
  const IntrinsicParams p = to_params(typical_errors());
  Eigen::VectorXd x = stage1::to_vector(p);
  x.segment<3>(2) *= -1.0;  // row 1 of Q negated: |Q u| is the same
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(9, 9);
  C(2, 6) = C(6, 2) = 0.5;  // q21 with hx: flips sign with row 1
  C(0, 6) = C(6, 0) = 0.25;  // q11 with hx: unchanged
  std::optional<Eigen::MatrixXd> covariance = C;
  stage1::canonical_signs(&x, &covariance);
  EXPECT_EQ(stage1::to_params(x).Q, p.Q);
  EXPECT_EQ((*covariance)(2, 6), -0.5);
  EXPECT_EQ((*covariance)(0, 6), 0.25);
  EXPECT_EQ(covariance->diagonal(), Eigen::VectorXd::Ones(9));
}

TEST(Stage1Common, ScaledLeastSquaresIsBlindToColumnUnits) {
  std::mt19937_64 rng(61);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(20, 3);
  for (int i = 0; i < 20; ++i) M.row(i) << 1e6 * normal(rng), normal(rng), 1e-3 * normal(rng);
  const Eigen::Vector3d x(2e-6, 3.0, -4e3);
  const stage1::ScaledLeastSquares ls(M, M * x);
  EXPECT_GT(ls.raw_condition(), 1e8);
  EXPECT_LT(ls.condition(3), 10.0);
  EXPECT_LT((ls.solve(3) - x).cwiseQuotient(x).cwiseAbs().maxCoeff(), 100 * ls.condition(3) * kEps);
}

TEST(Stage1Common, ConstrainedSolutionFixesTheNullDirection) {
  // Columns 0 and 1 equal: the data fix x0 + x1 = 3 only; the constraint x0 - x1 = 1 fixes the rest.
  std::mt19937_64 rng(62);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(10, 3);
  for (int i = 0; i < 10; ++i) {
    const double a = normal(rng);
    M.row(i) << a, a, normal(rng);
  }
  const Eigen::Vector3d truth(2.0, 1.0, 5.0);
  const stage1::ScaledLeastSquares ls(M, M * truth);
  ASSERT_TRUE(ls.rank_deficient(3));
  Eigen::VectorXd x;
  ASSERT_TRUE(stage1::constrained_solution(ls, [](const Eigen::VectorXd& v) { return v(0) - v(1) - 1.0; }, &x));
  EXPECT_LT((x - truth).norm(), 100 * ls.condition(2) * kEps * truth.norm());
}

TEST(Stage1Common, ConstrainedSolutionWithoutARootFails) {
  Eigen::MatrixXd M(4, 2);
  M << 1, 1, 2, 2, 3, 3, 4, 4;
  const stage1::ScaledLeastSquares ls(M, M * Eigen::Vector2d(1, 1));
  Eigen::VectorXd x;
  EXPECT_FALSE(stage1::constrained_solution(ls, [](const Eigen::VectorXd&) { return 1.0; }, &x));
}

TEST(Stage1Common, NoiseFloorOfAnExactCalibrationIsRounding) {
  std::mt19937_64 rng(63);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(20, rng), {}, rng);
  const double rho = stage1::noise_floor(to_params(typical_errors()), data.raw_nT, data.scalar_nT);
  EXPECT_LT(rho, 16 * kEps);
  EXPECT_GT(stage1::noise_floor(IntrinsicParams{}, data.raw_nT, data.scalar_nT), 1e-3);  // uncalibrated
}

TEST(Stage1Common, FitVerdictSeesASingleAxis) {
  std::mt19937_64 rng(64);
  const IntrinsicParams p = to_params(typical_errors());
  const auto full = stage1::ModelOrder::Full;
  const IntrinsicData one_axis = generate(typical_errors(), paper_plan(1, 36, 10.0), {}, rng);
  EXPECT_EQ(stage1::fit_verdict(p, one_axis.raw_nT, one_axis.scalar_nT, full, {}).status, Status::Unobservable);
  const IntrinsicData three_axes = generate(typical_errors(), paper_plan(), {0.5, 0.0}, rng);
  const stage1::FitVerdict v = stage1::fit_verdict(p, three_axes.raw_nT, three_axes.scalar_nT, full, {});
  EXPECT_EQ(v.status, Status::Converged) << v.reason;
  // At the paper's 0.5 nT the parameters' sd is of order noise / (F sqrt(36 / 9)) = 5e-6 times a
  // geometry factor of a few: two orders below the limit.
  EXPECT_LT(v.max_relative_sd, stage1::ConditioningLimits{}.max_parameter_sd / 100.0) << v.reason;
}

// With noise, one sweep's readings lie on an ellipse up to the noise. A solver can run off along
// the free direction until its centre lies in the ellipse's plane (a 37,000 nT offset error seen
// in the coverage sweep); about that centre the readings' offset across the plane is noise, which
// column scaling of the design would blow up to look like a determined direction.
TEST(Stage1Common, FitVerdictSeesASingleAxisAboutACentreInItsPlane) {
  std::mt19937_64 rng(65);
  // An ideal sensor: its readings lie on a circle, and a centre at the circle's centre with a
  // uniform scale up to the field fits them to the noise (a small noise floor).
  const IntrinsicData one_axis = generate(IntrinsicErrors{}, paper_plan(1, 36, 10.0), {0.5, 0.05}, rng);
  IntrinsicParams p;
  p.h_nT = Vec3::Zero();
  for (const Vec3& b : one_axis.raw_nT) p.h_nT += b / static_cast<double>(one_axis.raw_nT.size());
  double radius_nT = 0.0;
  for (const Vec3& b : one_axis.raw_nT) radius_nT += (b - p.h_nT).norm() / static_cast<double>(one_axis.raw_nT.size());
  p.Q = Mat3::Identity() * (field_nT().norm() / radius_nT);
  ASSERT_LT(stage1::noise_floor(p, one_axis.raw_nT, one_axis.scalar_nT), 1e-4);
  const stage1::FitVerdict v = stage1::fit_verdict(p, one_axis.raw_nT, one_axis.scalar_nT, stage1::ModelOrder::Full, {});
  EXPECT_NE(v.status, Status::Converged) << v.reason;
  EXPECT_GT(v.max_relative_sd, 10 * stage1::ConditioningLimits{}.max_parameter_sd) << v.reason;
}

TEST(Stage1Common, FieldSourceNames) {
  for (auto s : {stage1::FieldSource::Scalar, stage1::FieldSource::ScalarMean, stage1::FieldSource::Option})
    EXPECT_EQ(stage1::field_source_from_string(stage1::to_string(s)), s);
  EXPECT_THROW(stage1::field_source_from_string("igrf"), std::invalid_argument);
}

TEST(Stage1Common, ReferenceMagnitudes) {
  IntrinsicData data;
  data.raw_nT = {Vec3::UnitX(), Vec3::UnitY()};
  data.scalar_nT = {100.0, 300.0};
  std::vector<double> F;
  SolveSummary summary;
  ASSERT_TRUE(stage1::reference_magnitudes(data, stage1::FieldSource::ScalarMean, 0.0, &F, &summary));
  EXPECT_EQ(F, std::vector<double>({200.0, 200.0}));
  ASSERT_TRUE(stage1::reference_magnitudes(data, stage1::FieldSource::Option, 150.0, &F, &summary));
  EXPECT_EQ(F, std::vector<double>({150.0, 150.0}));
  data.scalar_nT[1] = -1.0;
  EXPECT_FALSE(stage1::reference_magnitudes(data, stage1::FieldSource::Scalar, 0.0, &F, &summary));
  EXPECT_EQ(summary.status, Status::BadInput);
}

}  // namespace
}  // namespace mgtcal
