// The registry: estimators by name, and the starts one stage-1 estimator hands another.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimators/registry.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

TEST(EstimatorRegistry, MlNamesItsStartOnlyWhereTheStartRunsAtItsDefaults) {
  const IntrinsicEstimator plain = make_intrinsic_estimator("ml");
  EXPECT_EQ(plain.start, "ellipsoid");
  EXPECT_TRUE(plain.estimate_from_start);
  EXPECT_EQ(make_intrinsic_estimator("ml", {{"start", "paper_ls"}}).start, "paper_ls");
  EXPECT_EQ(make_intrinsic_estimator("ml", {{"solver", "nlopt_lbfgs"}}).start, "ellipsoid");
  const IntrinsicEstimator strict = make_intrinsic_estimator("ml", {{"max_condition", 1e10}});
  EXPECT_TRUE(strict.start.empty());
  EXPECT_FALSE(strict.estimate_from_start);
  EXPECT_TRUE(make_intrinsic_estimator("ellipsoid").start.empty());
}

TEST(EstimatorRegistry, OnlyAnEstimatorMadeWithoutSettingsIsItsDefaults) {
  EXPECT_EQ(make_intrinsic_estimator("ellipsoid").defaults_of, "ellipsoid");
  EXPECT_EQ(make_intrinsic_estimator("paper_ls", nlohmann::json::object()).defaults_of, "paper_ls");
  EXPECT_TRUE(make_intrinsic_estimator("ellipsoid", {{"outlier_rounds", 1}}).defaults_of.empty());
  EXPECT_TRUE(make_intrinsic_estimator("ml", {{"start", "paper_ls"}}).defaults_of.empty());
}

/// A stage-1 estimator that records which of its two ways ran.
struct Recorded {
  IntrinsicEstimator estimator;
  std::shared_ptr<std::vector<std::string>> calls = std::make_shared<std::vector<std::string>>();
};

Recorded recorded(const std::string& defaults_of, const std::string& start, const std::string& answer) {
  Recorded r;
  r.estimator.name = answer;
  r.estimator.defaults_of = defaults_of;
  r.estimator.start = start;
  const auto calls = r.calls;
  r.estimator.estimate = [calls, answer](const IntrinsicData&) {
    calls->push_back("computed");
    IntrinsicResult out;
    out.summary.reason = answer;
    return out;
  };
  if (!start.empty()) {
    r.estimator.estimate_from_start = [calls](const IntrinsicData&, const IntrinsicResult& given) {
      calls->push_back("from " + given.summary.reason);
      return given;
    };
  }
  return r;
}

TEST(IntrinsicStarts, HandsOverTheAnswerOfAnEarlierEstimatorAtItsDefaults) {
  const Recorded start = recorded("ellipsoid", "", "the ellipsoid's answer");
  const Recorded follower = recorded("", "ellipsoid", "computed answer");
  const IntrinsicData data;
  IntrinsicStarts starts({start.estimator, follower.estimator});
  EXPECT_EQ(starts.start_time_s(follower.estimator), 0.0);
  EXPECT_EQ(starts.estimate(follower.estimator, data).summary.reason, "computed answer");  // none kept yet
  const IntrinsicResult first = starts.estimate(start.estimator, data);
  starts.keep(start.estimator, first, 0.25);
  EXPECT_EQ(starts.estimate(follower.estimator, data).summary.reason, "the ellipsoid's answer");
  EXPECT_EQ(starts.start_time_s(follower.estimator), 0.25);
  EXPECT_EQ(*follower.calls, (std::vector<std::string>{"computed", "from the ellipsoid's answer"}));
  EXPECT_EQ(*start.calls, std::vector<std::string>{"computed"});
}

TEST(IntrinsicStarts, AnEstimatorWithOtherSettingsIsNoStart) {
  const Recorded configured = recorded("", "", "a configured ellipsoid's answer");  // made with settings
  const Recorded follower = recorded("", "ellipsoid", "computed answer");
  const IntrinsicData data;
  IntrinsicStarts starts({configured.estimator, follower.estimator});
  starts.keep(configured.estimator, starts.estimate(configured.estimator, data), 0.25);
  EXPECT_EQ(starts.estimate(follower.estimator, data).summary.reason, "computed answer");
  EXPECT_EQ(starts.start_time_s(follower.estimator), 0.0);
}

TEST(IntrinsicStarts, TheRegistrysMlGivesItsOwnAnswerFromTheEllipsoidsAnswer) {
  std::mt19937_64 rng(49);
  const IntrinsicData data = generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng);
  const IntrinsicEstimator ellipsoid = make_intrinsic_estimator("ellipsoid"), ml = make_intrinsic_estimator("ml");
  IntrinsicStarts starts({ellipsoid, ml});
  starts.keep(ellipsoid, starts.estimate(ellipsoid, data), 0.0);
  const IntrinsicResult handed = starts.estimate(ml, data), alone = ml.estimate(data);
  ASSERT_TRUE(alone.summary.usable()) << alone.summary.reason;
  EXPECT_EQ(handed.params.Q, alone.params.Q);
  EXPECT_EQ(handed.params.h_nT, alone.params.h_nT);
  EXPECT_EQ(handed.summary.reason, alone.summary.reason);
  ASSERT_TRUE(handed.summary.covariance && alone.summary.covariance);
  EXPECT_EQ(*handed.summary.covariance, *alone.summary.covariance);
}

}  // namespace
}  // namespace mgtcal
