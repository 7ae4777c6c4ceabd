// ellipsoid: Li and Griffiths' ellipsoid-specific fit, with the field magnitude from outside.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/ellipsoid.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// N from "left out N of" in a reason, or -1.
int rejected(const std::string& reason) {
  const auto at = reason.find("left out ");
  return at == std::string::npos ? -1 : std::stoi(reason.substr(at + 9));
}

TEST(Ellipsoid, FieldMagnitudeFromOptionNeedsNoScalars) {
  expect_field_magnitude_option_replaces_scalars<ellipsoid::Options>(
      [](const IntrinsicData& d, const ellipsoid::Options& o) { return ellipsoid::estimate(d, o); }, 31);
}

// The trap of a magnitude from a model: a wrong F scales Q by F / F_true and leaves h alone.
TEST(Ellipsoid, WrongFieldMagnitudeScalesQ) {
  std::mt19937_64 rng(32);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(30, rng), {}, rng);
  ellipsoid::Options o;
  o.field_source = stage1::FieldSource::Option;
  o.field_magnitude_nT = 1.01 * field_nT().norm();
  const IntrinsicResult r = ellipsoid::estimate(data, o);
  ASSERT_TRUE(r.summary.usable());
  const IntrinsicParams truth = to_params(typical_errors());
  const double tolerance = 100 * r.summary.condition_number * kEps;
  EXPECT_LT((r.params.Q - 1.01 * truth.Q).norm() / truth.Q.norm(), tolerance);
  EXPECT_LT(relative_h_error(r.params, truth), tolerance * field_nT().norm() / truth.h_nT.norm());
}

TEST(Ellipsoid, ReadingsOffAnEllipsoidFail) {
  const IntrinsicResult result = ellipsoid::estimate(hyperboloid_data(33));
  EXPECT_FALSE(result.summary.usable()) << result.summary.reason;
  EXPECT_FALSE(result.summary.reason.empty());
  RecordProperty("fit_status", to_string(result.summary.status));
}

TEST(Ellipsoid, OutlierRejectionRemovesAGrossOutlier) {
  std::mt19937_64 rng(34);
  const double noise_nT = 0.5;
  IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {noise_nT, 0.2}, rng);
  data.raw_nT[11] += Vec3(300.0, 0.0, -300.0);
  const IntrinsicParams truth = to_params(typical_errors());
  ellipsoid::Options robust;
  robust.outliers.outlier_rounds = 3;
  const IntrinsicResult plain = ellipsoid::estimate(data), cleaned = ellipsoid::estimate(data, robust);
  ASSERT_TRUE(cleaned.summary.usable()) << cleaned.summary.reason;
  // The gross outlier, and at most two clean samples: beyond 3.5 robust standard deviations a
  // Gaussian sample falls with probability 4.7e-4, but the first fit, pulled by the outlier,
  // distorts the robust scale.
  EXPECT_GE(rejected(cleaned.summary.reason), 1) << cleaned.summary.reason;
  EXPECT_LE(rejected(cleaned.summary.reason), 3) << cleaned.summary.reason;
  EXPECT_LT((cleaned.params.h_nT - truth.h_nT).norm(), noise_nT);
  EXPECT_GT((plain.params.h_nT - truth.h_nT).norm(), 4 * (cleaned.params.h_nT - truth.h_nT).norm());
}

TEST(Ellipsoid, SmallCapOfTheSphereIsIllConditioned) {
  // +-18 degrees about each axis at 0.5 nT: the centre is fixed no better than the noise allows.
  std::mt19937_64 rng(35);
  const IntrinsicResult r = ellipsoid::estimate(generate(typical_errors(), paper_plan(3, 7, 6.0), {0.5, 0.2}, rng));
  EXPECT_EQ(r.summary.status, Status::IllConditioned) << r.summary.reason;
  EXPECT_TRUE(r.params.Q.allFinite());
}

TEST(Ellipsoid, ValidateNamesTheField) {
  ellipsoid::Options o;
  EXPECT_EQ(o.validate(), "");
  o.field_source = stage1::FieldSource::Scalar;
  EXPECT_TRUE(contains(o.validate(), "field_source"));
  o.field_source = stage1::FieldSource::Option;
  EXPECT_TRUE(contains(o.validate(), "field_magnitude_nT"));
  o.field_magnitude_nT = -1.0;
  EXPECT_TRUE(contains(o.validate(), "field_magnitude_nT"));
  o.field_magnitude_nT = 48000.0;
  EXPECT_EQ(o.validate(), "");
  o.conditioning.max_condition = kNaN;
  EXPECT_TRUE(contains(o.validate(), "max_condition"));
}

TEST(Ellipsoid, ReadsOptionsByName) {
  const auto o = options_from_json<ellipsoid::Options>(
      {{"field_source", "option"}, {"field_magnitude_nT", 48500.0}, {"outlier_rounds", 1}}, "ellipsoid");
  EXPECT_EQ(o.field_source, stage1::FieldSource::Option);
  EXPECT_EQ(o.field_magnitude_nT, 48500.0);
  EXPECT_EQ(o.outliers.outlier_rounds, 1);
  EXPECT_THROW(options_from_json<ellipsoid::Options>({{"field_source", "wmm"}}, "ellipsoid"), std::invalid_argument);
  EXPECT_THROW(options_from_json<ellipsoid::Options>({{"field_source", "option"}}, "ellipsoid"), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
