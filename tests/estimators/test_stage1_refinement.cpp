// The estimate() every stage-1 method shares around its fit: one rule for reasons, and the
// iterations of a fit kept after outlier rejection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "estimators/registry.hpp"
#include "estimators/stage1/refinement.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

TEST(Stage1Refinement, TheOutlierThresholdIsChauvenetsForTheSampleCount) {
  // erfc(t / sqrt 2) = false_alarm / N: the two-sided Gaussian tail, to the bisection's last bits.
  for (std::size_t n : {36u, 2000u, 1000000u}) {
    const double t = stage1::gaussian_outlier_threshold(n, 0.01);
    EXPECT_NEAR(std::erfc(t / std::sqrt(2.0)) * static_cast<double>(n), 0.01, 1e-9);
  }
  EXPECT_NEAR(stage1::gaussian_outlier_threshold(2000, 0.01), 4.56, 0.01);
  EXPECT_LT(stage1::gaussian_outlier_threshold(36, 0.01), stage1::gaussian_outlier_threshold(2000, 0.01));
}

TEST(Stage1Refinement, EveryReasonOfEveryMethodBeginsWithItsName) {
  std::mt19937_64 rng(71);
  const IntrinsicData good = generate(typical_errors(), paper_plan(), {0.5, 0.2}, rng);
  IntrinsicData few = good;
  few.raw_nT.resize(3);
  few.scalar_nT.resize(3);
  for (const std::string& name : intrinsic_estimator_names()) {
    const IntrinsicEstimator e = make_intrinsic_estimator(name);
    for (const IntrinsicData* data : std::vector<const IntrinsicData*>{&good, &few}) {  // a fit's, the checks'
      const IntrinsicResult r = e.estimate(*data);
      EXPECT_EQ(r.summary.reason.rfind(name + ": ", 0), 0u) << r.summary.reason;
      EXPECT_EQ(r.summary.reason.find(name + ": ", 1), std::string::npos) << r.summary.reason;
    }
  }
}

TEST(Stage1Refinement, IterationsAreTheKeptFitsPlusOnePerAcceptedRefit) {
  std::mt19937_64 rng(72);
  IntrinsicData data = generate(typical_errors(), random_attitudes(60, rng), {0.5, 0.2}, rng);
  for (int i : {5, 31}) data.raw_nT[i] += Vec3(300.0, -200.0, 100.0);
  const IntrinsicEstimator once = make_intrinsic_estimator("paper_ls");
  const IntrinsicEstimator rejecting = make_intrinsic_estimator("paper_ls", {{"outlier_rounds", 1}});
  const IntrinsicResult r = rejecting.estimate(data);
  ASSERT_GE(r.rejected.size(), 2u) << r.summary.reason;
  // paper_ls is one closed-form fit, and the one refit allowed, without the outliers, is accepted.
  EXPECT_EQ(once.estimate(data).summary.iterations, 1);
  EXPECT_EQ(r.summary.iterations, 2);
}

}  // namespace
}  // namespace mgtcal
