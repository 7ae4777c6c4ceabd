// The registry: estimators by name, and the start ml names.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "estimators/options_reader.hpp"
#include "estimators/registry.hpp"
#include "estimators/stage1/ml.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

/// The same answer, field by field.
void expect_identical(const IntrinsicResult& a, const IntrinsicResult& b) {
  EXPECT_EQ(a.params.Q, b.params.Q);
  EXPECT_EQ(a.params.h_nT, b.params.h_nT);
  EXPECT_EQ(a.summary.status, b.summary.status);
  EXPECT_EQ(a.summary.reason, b.summary.reason);
  ASSERT_EQ(a.summary.covariance.has_value(), b.summary.covariance.has_value());
  if (a.summary.covariance) EXPECT_EQ(*a.summary.covariance, *b.summary.covariance);
}

// ml::start_of names the registry's estimator that ml starts from: handed that estimator's
// answer, ml gives the answer of computing its start itself.
TEST(EstimatorRegistry, MlHandedTheAnswerOfTheEstimatorItsStartNamesGivesItsOwnAnswer) {
  std::mt19937_64 rng(49);
  const IntrinsicData data = generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng);
  for (const nlohmann::json& settings :
       {nlohmann::json(), nlohmann::json{{"start", "paper_ls"}}, nlohmann::json{{"max_condition", 1e3}},
        nlohmann::json{{"field_source", "option"}, {"field_magnitude_nT", 5.2e4}},
        nlohmann::json{{"solver", "nlopt_lbfgs"}, {"max_misfit", 1e-6}}}) {
    const ml::StartSpec start = ml::start_of(settings);
    const IntrinsicResult given = make_intrinsic_estimator(start.name, start.settings).estimate(data);
    const ml::Options options = options_from_json<ml::Options>(settings, "ml");
    SCOPED_TRACE(settings.dump());
    expect_identical(ml::estimate(data, options, given), ml::estimate(data, options));
  }
  EXPECT_EQ(ml::start_of({}).name, "ellipsoid");
  EXPECT_EQ(ml::start_of({}).settings, nlohmann::json::object());
  EXPECT_EQ(ml::start_of({{"start", "paper_ls"}, {"solver", "nlopt_lbfgs"}}).name, "paper_ls");
  EXPECT_EQ(ml::start_of({{"solver", "nlopt_lbfgs"}, {"max_condition", 1e10}}).settings,
            (nlohmann::json{{"max_condition", 1e10}}));
}

}  // namespace
}  // namespace mgtcal
