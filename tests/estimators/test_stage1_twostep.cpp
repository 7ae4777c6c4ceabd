// twostep: Alonso and Shuster's centred estimate and its Gauss-Newton refinement.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/ml.hpp"
#include "estimators/stage1/twostep.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Twostep, UniformFieldTakesTheScaleFromTheMeanEquation) {
  std::mt19937_64 rng(51);
  const IntrinsicResult r = twostep::estimate(generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_TRUE(contains(r.summary.reason, "weakest direction from the mean equation")) << r.summary.reason;
}

TEST(Twostep, VaryingFieldUsesThePlainCentredEstimate) {
  std::mt19937_64 rng(52);
  const auto plan = paper_plan();
  std::vector<double> scale;
  for (std::size_t i = 0; i < plan.size(); ++i) scale.push_back(0.6 + 0.8 * static_cast<double>(i % 7) / 6.0);
  const IntrinsicResult r = twostep::estimate(generate(typical_errors(), plan, {}, rng, field_nT(), scale));
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  EXPECT_TRUE(contains(r.summary.reason, "start: centred estimate;")) << r.summary.reason;
  EXPECT_LT(relative_Q_error(r.params, to_params(typical_errors())), 100 * r.summary.condition_number * kEps);
}

// Step 2 minimises the |B|^2 residuals, ml the |B| ones: r2 = r (1 + r / 2F), so the two minima
// differ by a fraction of the noise over F of the estimate's standard error.
TEST(Twostep, AgreesWithMlOnNoisyData) {
  std::mt19937_64 rng(53);
  const IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {1.0, 0.5}, rng);
  const IntrinsicResult a = twostep::estimate(data), b = ml::estimate(data);
  ASSERT_TRUE(a.summary.usable() && b.summary.usable()) << a.summary.reason << "\n" << b.summary.reason;
  const Eigen::VectorXd sigma = b.summary.covariance->diagonal().cwiseSqrt();
  const Eigen::VectorXd difference = (stage1::to_vector(a.params) - stage1::to_vector(b.params)).cwiseQuotient(sigma);
  EXPECT_LT(difference.cwiseAbs().maxCoeff(), 0.01);
  ASSERT_TRUE(a.summary.covariance.has_value());
  EXPECT_LT(((*a.summary.covariance - *b.summary.covariance).diagonal().cwiseQuotient(sigma.cwiseAbs2()))
                .cwiseAbs()
                .maxCoeff(),
            0.01);
}

TEST(Twostep, NaNScalarIsBadInput) {
  std::mt19937_64 rng(54);
  IntrinsicData data = generate(typical_errors(), paper_plan(), {}, rng);
  data.scalar_nT[9] = kNaN;
  const IntrinsicResult r = twostep::estimate(data);
  EXPECT_EQ(r.summary.status, Status::BadInput);
  EXPECT_TRUE(contains(r.summary.reason, "scalar reading 9")) << r.summary.reason;
}

TEST(Twostep, ValidateNamesTheField) {
  twostep::Options o;
  EXPECT_EQ(o.validate(), "");
  o.solver.function_tolerance = 0.0;
  EXPECT_TRUE(contains(o.validate(), "function_tolerance"));
  o = {};
  o.conditioning.max_condition = 0.0;
  EXPECT_TRUE(contains(o.validate(), "max_condition"));
}

TEST(Twostep, ReadsOptionsByName) {
  const auto o = options_from_json<twostep::Options>(
      {{"solver", "ceres_analytic"}, {"max_parameter_sd", 0.05}, {"outlier_rounds", 2}}, "twostep");
  EXPECT_EQ(o.solver.backend, Backend::CeresAnalytic);
  EXPECT_EQ(o.conditioning.max_parameter_sd, 0.05);
  EXPECT_EQ(o.outliers.outlier_rounds, 2);
  EXPECT_THROW(options_from_json<twostep::Options>({{"start", "ellipsoid"}}, "twostep"), std::invalid_argument);
}

}  // namespace
}  // namespace mgtcal
