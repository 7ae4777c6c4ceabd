// paper_ls: eq. (14) of the paper, its uniform-field degeneracy and the k10 relation.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/paper_ls.hpp"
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

/// Field magnitudes varying over +-40% from pose to pose, as along an orbit.
std::vector<double> varying_field(std::size_t n) {
  std::vector<double> scale;
  for (std::size_t i = 0; i < n; ++i) scale.push_back(0.6 + 0.8 * static_cast<double>(i % 7) / 6.0);
  return scale;
}

// The question of the brief: is eq. (14) well conditioned on the paper's 36-pose plan? In a
// uniform field no: the readings lie on a quadric, so the ten-term design is singular to
// rounding; its other nine directions are well conditioned.
TEST(PaperLs, PaperPlanDesignIsSingularInAUniformField) {
  std::mt19937_64 rng(11);
  const paper_ls::DesignConditioning c =
      paper_ls::design_conditioning(generate(typical_errors(), paper_plan(), {}, rng));
  RecordProperty("raw", std::to_string(c.raw));
  RecordProperty("scaled", std::to_string(c.scaled));
  RecordProperty("scaled_nine", std::to_string(c.scaled_nine));
  const double rank_tolerance = 36 * kEps;  // the rank rule of the verdict, relative to sigma_1
  EXPECT_GT(c.scaled, 1.0 / rank_tolerance);
  EXPECT_LT(c.scaled_nine, 10.0);
  EXPECT_GT(c.raw, 1e20);  // nT^4 columns next to a column of ones: units, not information
}

TEST(PaperLs, VaryingFieldMakesTheDesignRegular) {
  std::mt19937_64 rng(12);
  const auto plan = paper_plan();
  const paper_ls::DesignConditioning c =
      paper_ls::design_conditioning(generate(typical_errors(), plan, {}, rng, field_nT(), varying_field(plan.size())));
  EXPECT_LT(c.scaled, 100.0);
}

TEST(PaperLs, UniformFieldImposesK10) {
  std::mt19937_64 rng(13);
  const IntrinsicResult r = paper_ls::estimate(generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_TRUE(contains(r.summary.reason, "with the weakest direction from k10")) << r.summary.reason;
  // Nine directions, condition of the paper's plan: well below any limit.
  EXPECT_LT(r.summary.condition_number, 10.0);
  // 0.5 nT over 36 poses: the scale errors are of order noise / F; 1e-4 is 20 times that.
  EXPECT_LT(relative_Q_error(r.params, to_params(typical_errors())), 1e-4);
}

TEST(PaperLs, EquationFourteenAloneFailsInAUniformField) {
  std::mt19937_64 rng(14);
  paper_ls::Options plain;
  plain.impose_k10 = false;
  const IntrinsicResult noise_free = paper_ls::estimate(generate(typical_errors(), paper_plan(), {}, rng), plain);
  EXPECT_EQ(noise_free.summary.status, Status::Unobservable) << noise_free.summary.reason;
  const IntrinsicResult noisy = paper_ls::estimate(generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng), plain);
  EXPECT_FALSE(noisy.summary.usable()) << noisy.summary.reason;
  EXPECT_FALSE(noisy.summary.reason.empty());
}

// The plain fit that impose_k10 replaces is not explained: a usable answer's reason says nothing
// of missing motion, which the plain fit's verdict used to claim on three axes (on 8 to 12 of 20
// recordings of each size: "the readings lie on two circles").
TEST(PaperLs, UsableAnswerNamesNoMissingMotion) {
  for (int steps : {12, 120}) {
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      std::mt19937_64 rng(seed);
      const IntrinsicData data = generate(typical_errors(), paper_plan(3, steps, 360.0 / steps), {0.5, 0.0}, rng);
      const IntrinsicResult r = paper_ls::estimate(data);
      ASSERT_TRUE(r.summary.usable()) << steps << " steps, seed " << seed << ": " << r.summary.reason;
      EXPECT_TRUE(contains(r.summary.reason, "with the weakest direction")) << r.summary.reason;
      for (const char* claim : {"covered", "two circles", "one axis"})
        EXPECT_FALSE(contains(r.summary.reason, claim)) << steps << " steps, seed " << seed << ": " << r.summary.reason;
    }
  }
}

TEST(PaperLs, EquationFourteenAloneWorksInAVaryingField) {
  std::mt19937_64 rng(15);
  const auto plan = paper_plan();
  const IntrinsicData data = generate(typical_errors(), plan, {}, rng, field_nT(), varying_field(plan.size()));
  paper_ls::Options plain;
  plain.impose_k10 = false;
  for (const paper_ls::Options& options : {plain, paper_ls::Options{}}) {
    const IntrinsicResult r = paper_ls::estimate(data, options);
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    EXPECT_FALSE(contains(r.summary.reason, "with the weakest direction")) << r.summary.reason;
    const double tolerance = 100 * r.summary.condition_number * kEps;
    EXPECT_LT(relative_Q_error(r.params, to_params(typical_errors())), tolerance);
  }
}

TEST(PaperLs, ReportsK10Consistency) {
  std::mt19937_64 rng(16);
  const IntrinsicResult r = paper_ls::estimate(generate(typical_errors(), random_attitudes(30, rng), {}, rng));
  ASSERT_TRUE(r.summary.usable());
  EXPECT_TRUE(contains(r.summary.reason, "k10 - h^T A h = ")) << r.summary.reason;
  EXPECT_TRUE(contains(r.summary.reason, "raw condition number")) << r.summary.reason;
}

TEST(PaperLs, NaNScalarIsBadInput) {
  std::mt19937_64 rng(17);
  IntrinsicData data = generate(typical_errors(), paper_plan(), {}, rng);
  data.scalar_nT[3] = kNaN;
  const IntrinsicResult r = paper_ls::estimate(data);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_TRUE(contains(r.summary.reason, "scalar reading 3")) << r.summary.reason;
}

TEST(PaperLs, MissingScalarsAreBadInput) {
  std::mt19937_64 rng(18);
  IntrinsicData data = generate(typical_errors(), paper_plan(), {}, rng);
  data.scalar_nT.pop_back();
  EXPECT_EQ(paper_ls::estimate(data).summary.status, Status::BadInput);
}

TEST(PaperLs, NonEllipsoidQuadricIsNotPositiveDefinite) {
  // On the hyperboloid eq. (14) fits A = diag(1, 1, -1) exactly, which has no factor Q.
  const IntrinsicResult result = paper_ls::estimate(hyperboloid_data(19));
  EXPECT_EQ(result.summary.status, Status::NotPositiveDefinite) << result.summary.reason;
  EXPECT_FALSE(result.summary.reason.empty());
}

TEST(PaperLs, OutlierRejectionRemovesAGrossOutlier) {
  std::mt19937_64 rng(20);
  const double noise_nT = 0.5;
  IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {noise_nT, 0.2}, rng);
  data.raw_nT[7] += Vec3(0.0, 400.0, 0.0);  // a gross error: 800 standard deviations
  const IntrinsicParams truth = to_params(typical_errors());
  const IntrinsicResult plain = paper_ls::estimate(data);
  paper_ls::Options robust;
  robust.outliers.outlier_rounds = 3;
  const IntrinsicResult cleaned = paper_ls::estimate(data, robust);
  ASSERT_TRUE(cleaned.summary.usable()) << cleaned.summary.reason;
  // The gross outlier, and at most two clean samples: beyond 3.5 robust standard deviations a
  // Gaussian sample falls with probability 4.7e-4, but the first fit, pulled by the outlier,
  // distorts the robust scale.
  EXPECT_GE(rejected(cleaned.summary.reason), 1) << cleaned.summary.reason;
  EXPECT_LE(rejected(cleaned.summary.reason), 3) << cleaned.summary.reason;
  EXPECT_GE(cleaned.summary.iterations, 2);
  // The offset error without the outlier is of order noise / sqrt(60 / 9); 0.5 nT bounds it,
  // and the outlier alone pulls the plain fit several times further.
  EXPECT_LT((cleaned.params.h_nT - truth.h_nT).norm(), noise_nT);
  EXPECT_GT((plain.params.h_nT - truth.h_nT).norm(), 4 * (cleaned.params.h_nT - truth.h_nT).norm());
}

TEST(PaperLs, OutlierRejectionKeepsCleanData) {
  std::mt19937_64 rng(21);
  const IntrinsicData data = generate(typical_errors(), paper_plan(), {}, rng);
  paper_ls::Options robust;
  robust.outliers.outlier_rounds = 3;
  const IntrinsicResult r = paper_ls::estimate(data, robust);
  ASSERT_TRUE(r.summary.usable());
  EXPECT_EQ(rejected(r.summary.reason), 0) << r.summary.reason;
}

TEST(PaperLs, ValidateNamesTheField) {
  paper_ls::Options o;
  EXPECT_EQ(o.validate(), "");
  o.conditioning.max_condition = 0.5;
  EXPECT_TRUE(contains(o.validate(), "max_condition"));
  o = {};
  o.max_error_bound = kNaN;
  EXPECT_TRUE(contains(o.validate(), "max_error_bound"));
  o = {};
  o.outliers.outlier_rounds = -1;
  EXPECT_TRUE(contains(o.validate(), "outlier_rounds"));
  o = {};
  o.outliers.outlier_threshold = 0.0;
  EXPECT_TRUE(contains(o.validate(), "outlier_threshold"));
  std::mt19937_64 rng(22);
  const IntrinsicResult r = paper_ls::estimate(generate(typical_errors(), paper_plan(), {}, rng), o);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_TRUE(contains(r.summary.reason, "outlier_threshold"));
}

TEST(PaperLs, ReadsOptionsByName) {
  const auto o = options_from_json<paper_ls::Options>({{"impose_k10", false},
                                                       {"max_condition", 1e9},
                                                       {"max_error_bound", 0.2},
                                                       {"outlier_rounds", 2},
                                                       {"outlier_threshold", 4.0}},
                                                      "paper_ls");
  EXPECT_FALSE(o.impose_k10);
  EXPECT_EQ(o.conditioning.max_condition, 1e9);
  EXPECT_EQ(o.max_error_bound, 0.2);
  EXPECT_EQ(o.outliers.outlier_rounds, 2);
  EXPECT_EQ(o.outliers.outlier_threshold, 4.0);
  EXPECT_THROW(options_from_json<paper_ls::Options>({{"impose_k11", true}}, "paper_ls"), std::invalid_argument);
  EXPECT_THROW(options_from_json<paper_ls::Options>({{"outlier_rounds", -2}}, "paper_ls"), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
