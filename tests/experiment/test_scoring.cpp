// TrialScorer: later trials share the first trial's metric layout, with the values they would
// have had building their own.
#include <cmath>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "experiment/scenario.hpp"
#include "experiment/scoring.hpp"
#include "small_scenario.hpp"

namespace mgtcal::experiment {
namespace {

const std::string kScenario = "name: layout\ntrials: 2\nseed: 7\n" + test::kSmallExperiments + R"(
estimators: {intrinsic: [paper_ls, ellipsoid, ml], inter_sensor: [paper_lm, kabsch], ins: [plane_normal, wahba]}
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
)";

/// The same bits (NaN included).
bool identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(TrialScorer, LaterTrialsShareTheFirstTrialsLayoutAndGetTheirOwnValues) {
  const Scenario s = parse_scenario(kScenario, "layout.yaml");
  const sim::TrialGenerator generator(s.sim);
  const EstimatorSet estimators = make_estimators(s);
  const TrialScorer scorer(s, estimators, generator);
  const TrialResult first = scorer.score(sim::StreamId{7, 0, 0}), second = scorer.score(sim::StreamId{7, 0, 1});
  EXPECT_EQ(second.keys, first.keys);  // one layout, not a copy
  ASSERT_GT(first.keys->size(), 100u);
  // A scorer that has seen no trial builds the second trial's layout itself: the same keys, values
  // and bounds.
  const TrialResult alone = TrialScorer(s, estimators, generator).score(sim::StreamId{7, 0, 1});
  EXPECT_NE(alone.keys, first.keys);
  EXPECT_TRUE(*alone.keys == *first.keys);
  EXPECT_TRUE(identical(alone.values, second.values));
  EXPECT_TRUE(identical(alone.bound_variance, second.bound_variance));
  EXPECT_FALSE(identical(first.values, second.values));  // two trials, two sets of values
}

}  // namespace
}  // namespace mgtcal::experiment
