// The errors users see (experiment/scoring.hpp): on noiseless data the exact calibration's compass
// heading and nav-frame field are exact, and its dipole localisation is off by the cross's
// finite-baseline error alone, which is quadratic in the baseline (tests/sim/test_environment.cpp
// derives it).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "experiment/scenario.hpp"
#include "experiment/scoring.hpp"
#include "small_scenario.hpp"

namespace mgtcal::experiment {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Every noise off; the paper's dipole 2.5 m below the validation sweep (scenarios/paper.yaml).
std::string noiseless_scenario(double baseline_m) {
  return "name: user_errors\ntrials: 1\nseed: 5\n" + test::kSmallExperiments + R"(
anomalies:
  - {position_nav_m: [30, 0, -1], moment_nav_Am2: [0, 20, -40]}
fluxgates: {noise_nT: 0}
ins: {roll_noise_deg: 0, pitch_noise_deg: 0, yaw_noise_deg: 0}
scalar: {noise_nT: 0}
estimators: {intrinsic: [paper_ls], inter_sensor: [paper_lm], ins: [plane_normal]}
array: {baseline_m: )" +
         std::to_string(baseline_m) + "}\n";
}

/// The exact calibration's value of `metric` on the validation experiment of one trial.
double truth_pipeline_value(const std::string& text, const std::string& metric) {
  Scenario s = parse_scenario(text, "user_errors.yaml");
  for (auto& e : s.sim.experiments) {
    if (e.kind == ExperimentKind::Validation) e.center_nav_m = Vec3(30.0, 0.0, 1.5);
  }
  const sim::TrialGenerator generator(s.sim);
  const EstimatorSet estimators = make_estimators(s);
  const TrialResult r = TrialScorer(s, estimators, generator).score(sim::StreamId{5, 0, 0});
  for (std::size_t i = 0; i < r.keys->size(); ++i) {
    const MetricKey& k = (*r.keys)[i];
    const EstimatorKey& e = r.solves[k.solve].key;
    if (e.stage == "pipeline" && e.estimator == "truth" && k.metric == metric && k.data == "validation_anomaly")
      return r.values[i];
  }
  ADD_FAILURE() << "no " << metric;
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(UserErrors, ExactCalibrationGivesExactHeadingAndNavFieldWithoutNoise) {
  const std::string text = noiseless_scenario(0.25);
  // Rounding of a few rotations of a 5e4 nT field, in degrees of heading and in nT.
  EXPECT_LT(truth_pipeline_value(text, "heading_error_rms_deg"), 64 * kEps * 180.0);
  for (const char* axis : {"e", "n", "u"}) {
    EXPECT_LT(truth_pipeline_value(text, std::string("nav_field_error_rms_") + axis + "_nT"), 64 * kEps * 5e4);
  }
}

TEST(UserErrors, ExactCalibrationLocalisesToTheFiniteBaselineError) {
  // Without noise the only error is the cross's finite differences: O(a^2 / r), so halving the
  // baseline divides it by 4 up to the next order, 2.5 (a / r)^2 relative (allowed ten times).
  const double a = 0.125, r = 2.5;
  const double e_full = truth_pipeline_value(noiseless_scenario(2 * a), "target_error_rms_m");
  const double e_half = truth_pipeline_value(noiseless_scenario(a), "target_error_rms_m");
  EXPECT_GT(e_full, 0.0);
  EXPECT_NEAR(e_full / e_half, 4.0, 4.0 * 10 * 2.5 * (a / r) * (a / r));
  EXPECT_LT(e_full, 10 * (a / r) * (a / r) * r);
}

}  // namespace
}  // namespace mgtcal::experiment
