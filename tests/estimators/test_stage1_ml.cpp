// ml: the nine-parameter maximum-likelihood fit of total-field magnitudes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimators/stage1/ellipsoid.hpp"
#include "estimators/stage1/ml.hpp"
#include "estimators/stage1/paper_ls.hpp"
#include "estimators/stage1/twostep.hpp"
#include "stage1_data.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The truth moved off the minimum, offsets in units of unit_nT.
Eigen::VectorXd perturbed_truth(double unit_nT) {
  IntrinsicParams p = to_params(typical_errors());
  p.h_nT.array() += 25.0;
  Eigen::VectorXd x = stage1::to_vector(p, unit_nT);
  x.head<6>().array() += 3e-3;
  return x;
}

TEST(Ml, AnalyticJacobianMatchesNumericAndAutomatic) {
  std::mt19937_64 rng(41);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(12, rng), {0.5, 0.2}, rng);
  for (double unit : {1.0, field_nT().norm()}) {
    const ml::MagnitudeModel model{&data.raw_nT, &data.scalar_nT, unit};
    synthetic::expect_jacobians_agree(model, perturbed_truth(unit));
  }
}

TEST(Twostep, AnalyticJacobianMatchesNumericAndAutomatic) {
  std::mt19937_64 rng(42);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(12, rng), {0.5, 0.2}, rng);
  for (double unit : {1.0, field_nT().norm()}) {
    const twostep::SquaredMagnitudeModel model{&data.raw_nT, &data.scalar_nT, unit};
    synthetic::expect_jacobians_agree(model, perturbed_truth(unit));
  }
}

TEST(Ml, EveryBackendReachesTheSameMinimum) {
  std::mt19937_64 rng(43);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {1.0, 0.5}, rng);
  const IntrinsicResult reference = ml::estimate(data);
  ASSERT_TRUE(reference.summary.usable()) << reference.summary.reason;
  ASSERT_TRUE(reference.summary.covariance.has_value());
  const Eigen::VectorXd x_ref = stage1::to_vector(reference.params);
  const Eigen::VectorXd sigma = reference.summary.covariance->diagonal().cwiseSqrt();
  for (Backend backend : {Backend::CeresAutoDiff, Backend::CeresAnalytic, Backend::NloptLbfgs, Backend::NloptSubplex,
                          Backend::NloptNelderMead}) {
    ml::Options o;
    o.solver.backend = backend;
    const IntrinsicResult r = ml::estimate(data, o);
    ASSERT_TRUE(r.summary.usable()) << to_string(backend) << ": " << r.summary.reason;
    // The same minimum: every parameter within 1% of its own standard error.
    const Eigen::VectorXd difference = (stage1::to_vector(r.params) - x_ref).cwiseQuotient(sigma);
    EXPECT_LT(difference.cwiseAbs().maxCoeff(), 0.01) << to_string(backend) << ": " << r.summary.reason;
    EXPECT_NEAR(r.summary.final_cost, reference.summary.final_cost, 1e-6 * reference.summary.final_cost);
    RecordProperty(to_string(backend) + "_max_difference_in_sigma", std::to_string(difference.cwiseAbs().maxCoeff()));
  }
}

// With Gaussian noise the estimate's scatter over repeated experiments must match the covariance
// the estimator predicts. For each parameter, (n - 1) s^2 / sigma^2 ~ chi^2(n - 1) with n trials;
// the Wilson-Hilferty approximation gives its quantiles. A two-sided 1e-3 test per parameter,
// Bonferroni-corrected over nine parameters (z = 3.87), bounds the ratio s^2 / sigma^2 to
// [0.66, 1.44] for n = 200. The predicted variance is the mean over trials of the first-order
// covariance, whose own scatter (N - 9 = 51 degrees of freedom each, averaged 200 times) is
// negligible beside that.
TEST(Ml, CovarianceAgreesWithMonteCarlo) {
  constexpr int kTrials = 200;
  std::mt19937_64 rng(44);
  const std::vector<Mat3> poses = random_attitudes(60, rng);
  const IntrinsicErrors truth = typical_errors();
  std::vector<Eigen::VectorXd> estimates;
  Eigen::MatrixXd predicted = Eigen::MatrixXd::Zero(stage1::kParameters, stage1::kParameters);
  for (int t = 0; t < kTrials; ++t) {
    const IntrinsicResult r = ml::estimate(generate(truth, poses, {1.0, 0.5}, rng));
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    ASSERT_TRUE(r.summary.covariance.has_value());
    estimates.push_back(stage1::to_vector(r.params));
    predicted += *r.summary.covariance / kTrials;
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(stage1::kParameters);
  for (const auto& x : estimates) mean += x / kTrials;
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(stage1::kParameters);
  for (const auto& x : estimates) variance += (x - mean).cwiseAbs2() / (kTrials - 1);

  const double dof = kTrials - 1, z = 3.87, a = 2.0 / (9.0 * dof);
  const double low = std::pow(1 - a - z * std::sqrt(a), 3), high = std::pow(1 - a + z * std::sqrt(a), 3);
  for (int j = 0; j < stage1::kParameters; ++j) {
    const double ratio = variance(j) / predicted(j, j);
    EXPECT_GT(ratio, low) << "parameter " << j;
    EXPECT_LT(ratio, high) << "parameter " << j;
    RecordProperty("variance_ratio_" + std::to_string(j), std::to_string(ratio));
  }
  // And no bias beyond the sampling error of the mean (3.87 standard errors).
  const Eigen::VectorXd x_truth = stage1::to_vector(to_params(truth));
  for (int j = 0; j < stage1::kParameters; ++j)
    EXPECT_LT(std::abs(mean(j) - x_truth(j)), z * std::sqrt(predicted(j, j) / kTrials)) << "parameter " << j;
}

TEST(Ml, HuberLossResistsOutliers) {
  std::mt19937_64 rng(45);
  const double noise_nT = 0.5;
  IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {noise_nT, 0.2}, rng);
  for (int i : {3, 17, 40}) data.scalar_nT[i] += 200.0;
  const IntrinsicParams truth = to_params(typical_errors());
  ml::Options robust;
  robust.solver.huber_scale = 2 * noise_nT;  // quadratic within two standard deviations
  const IntrinsicResult plain = ml::estimate(data), huber = ml::estimate(data, robust);
  ASSERT_TRUE(huber.summary.usable()) << huber.summary.reason;
  const double huber_error = (huber.params.h_nT - truth.h_nT).norm();
  EXPECT_LT(huber_error, noise_nT);
  EXPECT_GT((plain.params.h_nT - truth.h_nT).norm(), 4 * huber_error);
}

TEST(Ml, FieldMagnitudeFromOptionNeedsNoScalars) {
  expect_field_magnitude_option_replaces_scalars<ml::Options>(
      [](const IntrinsicData& d, const ml::Options& o) { return ml::estimate(d, o); }, 46);
}

TEST(Ml, StartFromPaperLsReachesTheSameMinimum) {
  std::mt19937_64 rng(47);
  const IntrinsicData data = generate(typical_errors(), paper_plan(), {1.0, 0.5}, rng);
  ml::Options o;
  o.start = ml::Start::PaperLs;
  const IntrinsicResult a = ml::estimate(data), b = ml::estimate(data, o);
  ASSERT_TRUE(a.summary.usable() && b.summary.usable()) << a.summary.reason << "\n" << b.summary.reason;
  const Eigen::VectorXd sigma = a.summary.covariance->diagonal().cwiseSqrt();
  const Eigen::VectorXd difference = (stage1::to_vector(a.params) - stage1::to_vector(b.params)).cwiseQuotient(sigma);
  EXPECT_LT(difference.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_TRUE(contains(b.summary.reason, "ml: from paper_ls"));
}

TEST(Ml, NaNScalarIsBadInput) {
  std::mt19937_64 rng(48);
  IntrinsicData data = generate(typical_errors(), paper_plan(), {}, rng);
  data.scalar_nT[0] = kNaN;
  EXPECT_EQ(ml::estimate(data).summary.status, Status::BadInput);
}

TEST(Ml, ValidateNamesTheField) {
  ml::Options o;
  EXPECT_EQ(o.validate(), "");
  o.field_source = stage1::FieldSource::Option;
  EXPECT_TRUE(contains(o.validate(), "field_magnitude_nT"));
  o.field_magnitude_nT = 48000.0;
  EXPECT_EQ(o.validate(), "");
  o.start = ml::Start::PaperLs;
  EXPECT_TRUE(contains(o.validate(), "start"));
  o = {};
  o.solver.max_iterations = 0;
  EXPECT_TRUE(contains(o.validate(), "max_iterations"));
  o = {};
  o.solver.huber_scale = -1.0;
  EXPECT_TRUE(contains(o.validate(), "huber_scale"));
  o = {};
  o.conditioning.max_parameter_sd = 0.0;
  EXPECT_TRUE(contains(o.validate(), "max_parameter_sd"));
  o = {};
  o.conditioning.max_misfit = kNaN;
  EXPECT_TRUE(contains(o.validate(), "max_misfit"));
  o = {};
  o.outliers.outlier_threshold = 0.0;
  EXPECT_TRUE(contains(o.validate(), "outlier_threshold"));
}

/// Equal, or both NaN (a failed solve's figures).
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

/// Bit for bit: a start handed over must change nothing but the work.
void expect_identical(const IntrinsicResult& a, const IntrinsicResult& b) {
  EXPECT_EQ(a.params.Q, b.params.Q);
  EXPECT_EQ(a.params.h_nT, b.params.h_nT);
  EXPECT_EQ(a.summary.status, b.summary.status);
  EXPECT_EQ(a.summary.reason, b.summary.reason);
  EXPECT_EQ(a.summary.iterations, b.summary.iterations);
  EXPECT_TRUE(same(a.summary.final_cost, b.summary.final_cost)) << a.summary.final_cost << " " << b.summary.final_cost;
  EXPECT_TRUE(same(a.summary.condition_number, b.summary.condition_number));
  ASSERT_EQ(a.summary.covariance.has_value(), b.summary.covariance.has_value());
  if (a.summary.covariance) {
    EXPECT_EQ(*a.summary.covariance, *b.summary.covariance);
  }
  EXPECT_EQ(a.estimated, b.estimated);
  EXPECT_EQ(a.advice, b.advice);
  EXPECT_EQ(a.rejected, b.rejected);
}

TEST(Ml, GivenStartGivesTheAnswerOfComputingIt) {
  std::mt19937_64 rng(48);
  const IntrinsicData paper = generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng);
  IntrinsicData outliers = generate(typical_errors(), random_attitudes(60, rng), {0.5, 0.2}, rng);
  for (int i : {5, 31}) outliers.raw_nT[i] += Vec3(300.0, -200.0, 100.0);
  const IntrinsicData one_axis = generate(typical_errors(), paper_plan(1, 36, 10.0), {0.5, 0.2}, rng);
  // Nine samples: enough for ml's nine parameters, one short of paper_ls's ten.
  const IntrinsicData nine = generate(typical_errors(), random_attitudes(9, rng), {0.5, 0.2}, rng);
  ml::Options rejecting;  // the refits without the outliers compute their own starts
  rejecting.outliers.outlier_rounds = 2;
  ml::Options from_paper_ls;
  from_paper_ls.start = ml::Start::PaperLs;
  for (const IntrinsicData* data : std::vector<const IntrinsicData*>{&paper, &outliers, &one_axis, &nine}) {
    for (const ml::Options& o : {ml::Options{}, rejecting, from_paper_ls}) {
      const IntrinsicResult start =
          o.start == ml::Start::PaperLs ? paper_ls::estimate(*data) : ellipsoid::estimate(*data);
      expect_identical(ml::estimate(*data, o, start), ml::estimate(*data, o));
    }
  }
  // The cases exercised: a usable answer, rejected outliers, an ill-conditioned start (used) and
  // a failed one.
  EXPECT_TRUE(ml::estimate(paper).summary.usable());
  EXPECT_FALSE(ml::estimate(outliers, rejecting).rejected.empty());
  EXPECT_TRUE(contains(ml::estimate(one_axis).summary.reason, "ml: from ellipsoid (IllConditioned)"));
  EXPECT_TRUE(contains(ml::estimate(nine, from_paper_ls).summary.reason, "the start failed"));
}

TEST(Ml, ReadsOptionsByName) {
  const auto o = options_from_json<ml::Options>({{"field_source", "scalar_mean"},
                                                 {"start", "paper_ls"},
                                                 {"solver", "nlopt_lbfgs"},
                                                 {"huber_scale", 1.5},
                                                 {"max_iterations", 50},
                                                 {"max_condition", 1e10},
                                                 {"outlier_rounds", 3}},
                                                "ml");
  EXPECT_EQ(o.field_source, stage1::FieldSource::ScalarMean);
  EXPECT_EQ(o.start, ml::Start::PaperLs);
  EXPECT_EQ(o.solver.backend, Backend::NloptLbfgs);
  EXPECT_EQ(o.solver.huber_scale, 1.5);
  EXPECT_EQ(o.solver.max_iterations, 50);
  EXPECT_EQ(o.conditioning.max_condition, 1e10);
  EXPECT_EQ(o.outliers.outlier_rounds, 3);
  EXPECT_THROW(options_from_json<ml::Options>({{"max_error_bound", 10}}, "ml"), std::invalid_argument);
  EXPECT_THROW(options_from_json<ml::Options>({{"start", "twostep"}}, "ml"), std::invalid_argument);
  EXPECT_THROW(options_from_json<ml::Options>({{"solver", "gauss"}}, "ml"), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
