// Properties every stage-1 estimator must have, run over all six: each on a sensor its model
// describes (the lower-order models take orthogonal axes, the sphere one scale).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <ostream>
#include <random>

#include "estimators/stage1/diagonal.hpp"
#include "estimators/stage1/ellipsoid.hpp"
#include "estimators/stage1/ml.hpp"
#include "estimators/stage1/paper_ls.hpp"
#include "estimators/stage1/sphere.hpp"
#include "estimators/stage1/twostep.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

IntrinsicErrors orthogonal_errors() {
  IntrinsicErrors e = typical_errors();
  e.alpha_rad = e.beta_rad = e.gamma_rad = 0.0;
  return e;
}

IntrinsicErrors one_scale_errors() {
  IntrinsicErrors e = orthogonal_errors();
  e.scale.setConstant(e.scale.x());
  return e;
}

struct Estimator {
  const char* name;
  std::function<IntrinsicResult(const IntrinsicData&)> estimate;
  bool iterative;               ///< stops when a step is below the back-end's parameter tolerance
  IntrinsicErrors (*sensor)();  ///< a sensor the estimator's model describes
  int min_samples;
};

const Estimator kEstimators[] = {
    {"paper_ls", [](const IntrinsicData& d) { return paper_ls::estimate(d); }, false, typical_errors, 10},
    {"ellipsoid", [](const IntrinsicData& d) { return ellipsoid::estimate(d); }, false, typical_errors, 9},
    {"ml", [](const IntrinsicData& d) { return ml::estimate(d); }, true, typical_errors, 9},
    {"twostep", [](const IntrinsicData& d) { return twostep::estimate(d); }, true, typical_errors, 10},
    {"diagonal", [](const IntrinsicData& d) { return diagonal::estimate(d); }, true, orthogonal_errors, 7},
    {"sphere", [](const IntrinsicData& d) { return sphere::estimate(d); }, true, one_scale_errors, 5},
};

void PrintTo(const Estimator& e, std::ostream* os) { *os << e.name; }

class Stage1Properties : public ::testing::TestWithParam<Estimator> {};

/// A usable result is finite everywhere and has the pattern of eq. (8) with positive diagonal.
void expect_well_formed(const IntrinsicResult& r) {
  ASSERT_TRUE(r.params.Q.allFinite());
  ASSERT_TRUE(r.params.h_nT.allFinite());
  EXPECT_EQ(pattern_violation(r.params.Q), 0.0);
  EXPECT_TRUE((r.params.Q.diagonal().array() > 0.0).all());
  EXPECT_TRUE(std::isfinite(r.summary.condition_number));
  EXPECT_TRUE(std::isfinite(r.summary.final_cost));
  EXPECT_GE(r.summary.wall_time_s, 0.0);
  EXPECT_FALSE(r.summary.reason.empty());
}

void expect_failed(const IntrinsicResult& r, Status expected) {
  EXPECT_EQ(to_string(r.summary.status), to_string(expected)) << r.summary.reason;
  EXPECT_FALSE(r.summary.reason.empty());
  EXPECT_FALSE(r.summary.usable());
}

TEST_P(Stage1Properties, RecoversTruthFromNoiseFreeData) {
  std::mt19937_64 rng(1);
  const IntrinsicErrors truth = GetParam().sensor();
  for (const auto& plan : {paper_plan(), random_attitudes(40, rng)}) {
    const IntrinsicData data = generate(truth, plan, {}, rng);
    const IntrinsicResult r = GetParam().estimate(data);
    ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
    expect_well_formed(r);
    // Rounding amplified by the condition number of the scaled problem; a hundred such errors
    // cover the factorisations in a solve. The tolerance must stay tighter than 1e-8.
    // h is read against the field, so its rounding is relative to |B|, not to |h|.
    const IntrinsicParams p = to_params(truth);
    const double tolerance = 100 * r.summary.condition_number * kEps;
    const double h_tolerance = tolerance * field_nT().norm() / p.h_nT.norm();
    ASSERT_LT(h_tolerance, 1e-8);
    EXPECT_LT(relative_Q_error(r.params, p), tolerance) << r.summary.reason;
    EXPECT_LT(relative_h_error(r.params, p), h_tolerance) << r.summary.reason;
    const IntrinsicErrors e = to_errors(r.params);
    EXPECT_NEAR(e.alpha_rad, truth.alpha_rad, tolerance);
    EXPECT_NEAR(e.beta_rad, truth.beta_rad, tolerance);
    EXPECT_NEAR(e.gamma_rad, truth.gamma_rad, tolerance);
    EXPECT_LT((e.scale - truth.scale).norm(), tolerance);
    RecordProperty(std::string(GetParam().name) + "_Q_error", std::to_string(relative_Q_error(r.params, p)));
  }
}

TEST_P(Stage1Properties, ShuffledSamplesGiveTheSameAnswer) {
  std::mt19937_64 rng(2);
  const IntrinsicData data = generate(GetParam().sensor(), random_attitudes(50, rng), {0.5, 0.2}, rng);
  std::vector<std::size_t> order(data.raw_nT.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  IntrinsicData shuffled;
  for (std::size_t i : order) {
    shuffled.raw_nT.push_back(data.raw_nT[i]);
    shuffled.scalar_nT.push_back(data.scalar_nT[i]);
  }
  const IntrinsicResult a = GetParam().estimate(data), b = GetParam().estimate(shuffled);
  ASSERT_TRUE(a.summary.usable()) << a.summary.reason;
  ASSERT_TRUE(b.summary.usable()) << b.summary.reason;
  // The answers differ by the order of floating-point sums (rounding times the condition) and,
  // for an iterative solve, by where it stopped: a relative step below parameter_tolerance.
  const double rounding = 100 * a.summary.condition_number * kEps;
  const double stopping =
      GetParam().iterative ? SolverOptions{}.parameter_tolerance * stage1::to_vector(a.params).norm() : 0.0;
  EXPECT_LT((a.params.Q - b.params.Q).norm(), rounding + stopping);
  EXPECT_LT((a.params.h_nT - b.params.h_nT).norm() / field_nT().norm(), rounding + stopping / field_nT().norm());
}

TEST_P(Stage1Properties, CalibratedDataGiveIdentity) {
  std::mt19937_64 rng(3);
  const IntrinsicData data = generate(IntrinsicErrors{}, paper_plan(), {}, rng);
  const IntrinsicResult r = GetParam().estimate(data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  expect_well_formed(r);
  const double tolerance = 100 * r.summary.condition_number * kEps;
  EXPECT_LT((r.params.Q - Mat3::Identity()).norm(), tolerance);
  EXPECT_LT(r.params.h_nT.norm() / field_nT().norm(), tolerance);
}

TEST_P(Stage1Properties, OneRotationAxisIsUnobservable) {
  std::mt19937_64 rng(4);
  const IntrinsicData data = generate(GetParam().sensor(), paper_plan(1, 36, 10.0), {}, rng);
  expect_failed(GetParam().estimate(data), Status::Unobservable);
}

TEST_P(Stage1Properties, OneRotationAxisWithNoiseFails) {
  std::mt19937_64 rng(5);
  const IntrinsicData data = generate(GetParam().sensor(), paper_plan(1, 36, 10.0), {0.5, 0.2}, rng);
  const IntrinsicResult r = GetParam().estimate(data);
  EXPECT_FALSE(r.summary.usable()) << r.summary.reason;
  EXPECT_FALSE(r.summary.reason.empty());
}

TEST_P(Stage1Properties, IdenticalPosesAreUnobservable) {
  std::mt19937_64 rng(6);
  const IntrinsicData data = generate(GetParam().sensor(), std::vector<Mat3>(36, Rx(0.3)), {}, rng);
  expect_failed(GetParam().estimate(data), Status::Unobservable);
}

TEST_P(Stage1Properties, FewerSamplesThanParameters) {
  std::mt19937_64 rng(7);
  const IntrinsicData data = generate(GetParam().sensor(), random_attitudes(GetParam().min_samples - 1, rng), {}, rng);
  expect_failed(GetParam().estimate(data), Status::TooFewSamples);
}

TEST_P(Stage1Properties, NaNReadingIsBadInput) {
  std::mt19937_64 rng(8);
  IntrinsicData data = generate(GetParam().sensor(), paper_plan(), {}, rng);
  data.raw_nT[5].y() = kNaN;
  expect_failed(GetParam().estimate(data), Status::BadInput);
}

TEST_P(Stage1Properties, EmptyDataFailWithoutCrashing) {
  expect_failed(GetParam().estimate(IntrinsicData{}), Status::TooFewSamples);
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, Stage1Properties, ::testing::ValuesIn(kEstimators),
                         [](const ::testing::TestParamInfo<Estimator>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace mgtcal
