// The stage-1 parameter vector, its sign gauge, the residuals, the field magnitudes.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/parameters.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

TEST(Stage1Parameters, ParameterVectorRoundTrip) {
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

TEST(Stage1Parameters, CanonicalSignsKeepsTheMagnitudeAndFlipsTheCovariance) {
  const IntrinsicParams p = to_params(typical_errors());
  Eigen::VectorXd x = stage1::to_vector(p);
  x.segment<3>(2) *= -1.0;  // row 1 of Q negated: |Q u| is the same
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(9, 9);
  C(2, 6) = C(6, 2) = 0.5;   // q21 with hx: flips sign with row 1
  C(0, 6) = C(6, 0) = 0.25;  // q11 with hx: unchanged
  std::optional<Eigen::MatrixXd> covariance = C;
  stage1::canonical_signs(&x, &covariance);
  EXPECT_EQ(stage1::to_params(x).Q, p.Q);
  EXPECT_EQ((*covariance)(2, 6), -0.5);
  EXPECT_EQ((*covariance)(0, 6), 0.25);
  EXPECT_EQ(covariance->diagonal(), Eigen::VectorXd::Ones(9));
}

TEST(Stage1Parameters, NoiseFloorOfAnExactCalibrationIsRounding) {
  std::mt19937_64 rng(63);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(20, rng), {}, rng);
  const double rho = stage1::noise_floor(to_params(typical_errors()), data.raw_nT, data.scalar_nT);
  EXPECT_LT(rho, 16 * kEps);
  EXPECT_GT(stage1::noise_floor(IntrinsicParams{}, data.raw_nT, data.scalar_nT), 1e-3);  // uncalibrated
}

TEST(Stage1Parameters, FieldSourceNames) {
  for (auto s : {stage1::FieldSource::Scalar, stage1::FieldSource::ScalarMean, stage1::FieldSource::Option})
    EXPECT_EQ(stage1::field_source_from_string(stage1::to_string(s)), s);
  EXPECT_THROW(stage1::field_source_from_string("igrf"), std::invalid_argument);
}

TEST(Stage1Parameters, ReferenceMagnitudes) {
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
