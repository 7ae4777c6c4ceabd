// The verdict every stage-1 estimator shares (estimators/stage1/verdict.hpp), run through the
// registry on the recordings people make: hand-rotated, noisy, partial.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "estimators/registry.hpp"
#include "estimators/stage1/design.hpp"
#include "estimators/stage1/verdict.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

const char* const kFullModels[] = {"paper_ls", "ellipsoid", "ml", "twostep"};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The issue's reproduction: 300 random directions, scale errors (1.01, 0.99, 1), offsets
/// (300, -200, 150) nT, 1000 nT of noise per axis, the field magnitude known.
IntrinsicErrors issue_sensor() {
  IntrinsicErrors e;
  e.scale = Vec3(1.01, 0.99, 1.0);
  e.offset_nT = Vec3(300.0, -200.0, 150.0);
  return e;
}

IntrinsicData issue_recording(std::uint64_t seed, int samples = 300) {
  std::mt19937_64 rng(seed);
  return generate(issue_sensor(), random_attitudes(samples, rng), {1000.0, 0.0}, rng);
}

TEST(Stage1Verdict, RankVerdictSeparatesRankAndRounding) {
  std::string why;
  const Eigen::Vector3d rank_deficient(1.0, 0.5, 1e-17);
  EXPECT_EQ(stage1::rank_verdict(rank_deficient, 30, 3, 1e12, &why), Status::Unobservable);
  EXPECT_TRUE(contains(why, "rank deficient"));
  const Eigen::Vector2d badly_conditioned(1.0, 1e-13);
  EXPECT_EQ(stage1::rank_verdict(badly_conditioned, 2, 2, 1e12, &why), Status::IllConditioned);
  EXPECT_TRUE(contains(why, "max_condition"));
  EXPECT_EQ(stage1::rank_verdict(badly_conditioned, 2, 1, 1e12, &why), Status::Converged);  // the weak one left out
}

// Many seeds of the issue's reproduction: every full-model method accepts it by default, and its
// offsets lie within the sd it reports (the covariance is a real one: about 99.7 % of the
// components within 3 sd; none beyond 4.5, which a Gaussian exceeds with probability 7e-6).
TEST(Stage1Verdict, IssueReproductionIsAcceptedWithOffsetsWithinTheirSd) {
  const Vec3 truth = issue_sensor().offset_nT;
  for (const char* name : kFullModels) {
    const IntrinsicEstimator estimator = make_intrinsic_estimator(name);
    int beyond_3_sd = 0, components = 0;
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      const IntrinsicResult r = estimator.estimate(issue_recording(seed));
      ASSERT_TRUE(r.summary.usable()) << name << " seed " << seed << ": " << r.summary.reason;
      ASSERT_TRUE(r.summary.covariance.has_value());
      for (int j = 0; j < 3; ++j, ++components) {
        const double sd = std::sqrt((*r.summary.covariance)(6 + j, 6 + j));
        const double z = std::abs(r.params.h_nT(j) - truth(j)) / sd;
        EXPECT_LT(z, 4.5) << name << " seed " << seed << " axis " << j;
        beyond_3_sd += z > 3.0;
      }
    }
    EXPECT_LE(beyond_3_sd, 1) << name << ": " << beyond_3_sd << " of " << components << " components beyond 3 sd";
  }
}

// The sd falls as 1 / sqrt(N): the verdict can only improve with more samples of one sensor. On a
// hemisphere with 1 % noise the small recordings are refused and the large accepted, and
// no prefix that was usable becomes unusable when the rest of the same recording is added.
TEST(Stage1Verdict, MoreSamplesOfTheSameSensorNeverTurnUsableIntoUnusable) {
  const IntrinsicErrors sensor = typical_errors();
  for (const char* name : kFullModels) {
    const IntrinsicEstimator estimator = make_intrinsic_estimator(name);
    int refused = 0, accepted = 0;
    for (std::uint64_t seed = 30; seed < 36; ++seed) {
      std::mt19937_64 rng(seed);
      const IntrinsicData all = generate(sensor, cap_attitudes(640, deg_to_rad(90.0), rng), {500.0, 0.0}, rng);
      bool usable_before = false;
      for (std::size_t n : {20, 40, 80, 160, 320, 640}) {
        IntrinsicData prefix;
        prefix.raw_nT.assign(all.raw_nT.begin(), all.raw_nT.begin() + static_cast<std::ptrdiff_t>(n));
        prefix.scalar_nT.assign(all.scalar_nT.begin(), all.scalar_nT.begin() + static_cast<std::ptrdiff_t>(n));
        const bool usable = estimator.estimate(prefix).summary.usable();
        EXPECT_FALSE(usable_before && !usable) << name << " seed " << seed << ": usable with fewer than " << n;
        usable_before = usable_before || usable;
        (usable ? accepted : refused) += 1;
      }
    }
    EXPECT_GT(refused, 0) << name;   // the test can fail: small caps are refused
    EXPECT_GT(accepted, 0) << name;  // and large ones accepted
  }
}

TEST(Stage1Verdict, OneAxisIsRefusedNamingTheMissingRotation) {
  for (double noise_nT : {0.5, 1000.0}) {
    std::mt19937_64 rng(40);
    const IntrinsicData data = generate(typical_errors(), paper_plan(1, 36, 10.0), {noise_nT, 0.0}, rng);
    for (const char* name : {"paper_ls", "ellipsoid", "ml", "twostep", "diagonal", "sphere"}) {
      const IntrinsicResult r = make_intrinsic_estimator(name).estimate(data);
      EXPECT_FALSE(r.summary.usable()) << name << " at " << noise_nT << " nT: " << r.summary.reason;
      if (!r.estimated) continue;  // refused before a fit: the design's rank says why
      EXPECT_TRUE(contains(r.summary.reason, "one axis")) << name << ": " << r.summary.reason;
      EXPECT_TRUE(contains(r.advice, "second axis")) << name << ": " << r.advice;
    }
  }
}

TEST(Stage1Verdict, TwoAxesAreRefusedForNineParametersWithTheThirdAxisAndALowerOrderSuggested) {
  std::mt19937_64 rng(41);
  IntrinsicErrors sensor = typical_errors();
  sensor.alpha_rad = sensor.beta_rad = sensor.gamma_rad = 0.0;  // orthogonal axes: the diagonal model holds
  const IntrinsicData data = generate(sensor, paper_plan(2, 18, 20.0), {5.0, 0.0}, rng);
  for (const char* name : kFullModels) {
    const IntrinsicResult r = make_intrinsic_estimator(name).estimate(data);
    EXPECT_FALSE(r.summary.usable()) << name << ": " << r.summary.reason;
    if (!r.estimated) continue;
    EXPECT_TRUE(contains(r.summary.reason, "two circles")) << name << ": " << r.summary.reason;
    EXPECT_TRUE(contains(r.advice, "third axis")) << name << ": " << r.advice;
    EXPECT_TRUE(contains(r.advice, "diagonal") || contains(r.advice, "sphere")) << name << ": " << r.advice;
  }
  const IntrinsicParams truth = to_params(sensor);
  for (const char* name : {"diagonal", "sphere"}) {
    const IntrinsicResult r = make_intrinsic_estimator(name).estimate(data);
    ASSERT_TRUE(r.summary.usable()) << name << ": " << r.summary.reason;
    if (std::string(name) == "diagonal") {
      // 5 nT of noise over 36 samples: offsets within a few nT, far inside 4 of their sd.
      for (int j = 0; j < 3; ++j)
        EXPECT_LT(std::abs(r.params.h_nT(j) - truth.h_nT(j)), 4 * std::sqrt((*r.summary.covariance)(6 + j, 6 + j)));
    }
  }
}

// One sensor axis at two tilts of the table: the readings lie on two parallel circles, which is
// one rotation axis, not two (the verdict used to say "two axes" and offer a third axis).
TEST(Stage1Verdict, OneAxisAtTwoTiltsIsNamedAsOneAxis) {
  std::vector<Mat3> attitudes;
  for (double tilt_deg : {0.0, 50.0}) {
    for (int k = 0; k < 18; ++k) attitudes.push_back(Ry(deg_to_rad(tilt_deg)) * Rx(deg_to_rad(20.0 * k)));
  }
  std::mt19937_64 rng(3);
  const IntrinsicData data = generate(typical_errors(), attitudes, {0.5, 0.0}, rng);
  int named = 0;
  for (const char* name : kFullModels) {
    const IntrinsicResult r = make_intrinsic_estimator(name).estimate(data);
    EXPECT_FALSE(r.summary.usable()) << name << ": " << r.summary.reason;
    EXPECT_FALSE(contains(r.summary.reason, "two axes")) << name << ": " << r.summary.reason;
    if (!contains(r.summary.reason, "two parallel circles")) continue;
    ++named;
    // The planes' normal is the axis, sensor x, in the raw frame: within the 1 degree of the
    // sensor's non-orthogonality (typical_errors), so its x component exceeds cos(2 degrees).
    const std::string normal = "planes normal to (";
    const double x = std::stod(r.summary.reason.substr(r.summary.reason.find(normal) + normal.size()));
    EXPECT_GT(std::abs(x), std::cos(deg_to_rad(2.0))) << name << ": " << r.summary.reason;
    EXPECT_TRUE(contains(r.advice, "second axis")) << name << ": " << r.advice;
  }
  EXPECT_GE(named, 3);  // those whose verdict explains the data (paper_ls may find no ellipsoid)
}

// Three axes leave no pair of planes: a fit that misses the answer (paper_ls with the tenth
// direction free, which noise then fixes) is never said to have data on two circles, which its
// own centre, far from the data's, used to suggest (in 8 to 12 of 20 recordings of each size);
// the advice names what is missing instead.
TEST(Stage1Verdict, ThreeAxesAreNeverSaidToLieOnTwoCircles) {
  const IntrinsicEstimator plain = make_intrinsic_estimator("paper_ls", {{"impose_k10", false}});
  int refused = 0;
  for (int steps : {12, 120}) {
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      std::mt19937_64 rng(seed);
      const IntrinsicData data = generate(typical_errors(), paper_plan(3, steps, 360.0 / steps), {0.5, 0.0}, rng);
      const IntrinsicResult r = plain.estimate(data);
      EXPECT_FALSE(r.summary.usable()) << steps << " steps, seed " << seed;
      EXPECT_FALSE(contains(r.summary.reason, "two circles"))
          << steps << " steps, seed " << seed << ": " << r.summary.reason;
      EXPECT_TRUE(contains(r.advice, "impose_k10")) << steps << " steps, seed " << seed << ": " << r.advice;
      refused += contains(r.summary.reason, "covered");
    }
  }
  EXPECT_GT(refused, 0);  // the test can fail: some verdicts explain the missing motion
}

// A field that is not steady (readings 10 to 30 % off the sphere at random) fits no ellipsoid:
// every method says the model does not describe the readings, with what to check.
TEST(Stage1Verdict, ReadingsOffAnyEllipsoidAreRefusedAsAMisfit) {
  std::mt19937_64 rng(42);
  std::vector<double> field_scale;
  std::uniform_real_distribution<double> scale(0.7, 1.3);
  for (int i = 0; i < 200; ++i) field_scale.push_back(scale(rng));
  IntrinsicData data = generate(typical_errors(), random_attitudes(200, rng), {}, rng, field_nT(), field_scale);
  data.scalar_nT.assign(data.raw_nT.size(), field_nT().norm());
  for (const char* name : kFullModels) {
    const IntrinsicResult r = make_intrinsic_estimator(name).estimate(data);
    EXPECT_FALSE(r.summary.usable()) << name;
    if (!r.estimated) continue;
    EXPECT_TRUE(contains(r.summary.reason, "max_misfit")) << name << ": " << r.summary.reason;
    EXPECT_TRUE(contains(r.advice, "unit")) << name << ": " << r.advice;
  }
}

// The verdict depends on the answer, not on the method: on identical data the four methods agree.
TEST(Stage1Verdict, MethodsAgreeOnIdenticalData) {
  for (std::uint64_t seed = 50; seed < 56; ++seed) {
    std::mt19937_64 rng(seed);
    const double half_angle = deg_to_rad(seed % 2 == 0 ? 180.0 : 60.0);
    const IntrinsicData data = generate(typical_errors(), cap_attitudes(150, half_angle, rng), {500.0, 0.0}, rng);
    const bool first = make_intrinsic_estimator(kFullModels[0]).estimate(data).summary.usable();
    for (const char* name : kFullModels)
      EXPECT_EQ(make_intrinsic_estimator(name).estimate(data).summary.usable(), first) << name << " seed " << seed;
  }
}

TEST(Stage1Verdict, CoverageCountsCellsAndSeesOneCircle) {
  std::mt19937_64 rng(43);
  const IntrinsicParams p = to_params(typical_errors());
  const IntrinsicData all = generate(typical_errors(), random_attitudes(2000, rng), {}, rng);
  const stage1::Coverage full = stage1::direction_coverage(p, all.raw_nT);
  EXPECT_EQ(full.fraction, 1.0);  // 2000 uniform directions miss none of 50 cells (chance 50 e^-40)
  EXPECT_GT(full.plane_rms, 0.5);
  const IntrinsicData circle = generate(typical_errors(), paper_plan(1, 36, 10.0), {}, rng);
  const stage1::Coverage one = stage1::direction_coverage(p, circle.raw_nT);
  EXPECT_LT(one.plane_rms, 1e-12);
  EXPECT_GT(std::abs(one.plane_normal.x()), 1.0 - 1e-12);  // paper_plan(1) turns about x
  EXPECT_LT(one.fraction, 0.5);
}

TEST(Stage1Verdict, LimitsValidateAndReadByName) {
  stage1::ConditioningLimits limits;
  EXPECT_EQ(limits.validate(), "");
  limits.max_parameter_sd = 0.0;
  EXPECT_TRUE(contains(limits.validate(), "max_parameter_sd"));
  limits = {};
  limits.max_misfit = -1.0;
  EXPECT_TRUE(contains(limits.validate(), "max_misfit"));
  limits = {};
  limits.max_condition = 0.5;
  EXPECT_TRUE(contains(limits.validate(), "max_condition"));
  EXPECT_THROW(make_intrinsic_estimator("ellipsoid", {{"max_parameter_sd", -1.0}}), std::invalid_argument);
  EXPECT_THROW(make_intrinsic_estimator("ml", {{"max_error_bound", 10.0}}), std::invalid_argument);
}

TEST(Stage1Verdict, FitVerdictSeesASingleAxis) {
  std::mt19937_64 rng(64);
  const IntrinsicParams p = to_params(typical_errors());
  const auto full = stage1::ModelOrder::Full;
  const IntrinsicData one_axis = generate(typical_errors(), paper_plan(1, 36, 10.0), {}, rng);
  EXPECT_EQ(stage1::fit_verdict(p, one_axis.raw_nT, one_axis.scalar_nT, full, {}).status, Status::Unobservable);
  const IntrinsicData three_axes = generate(typical_errors(), paper_plan(), {0.5, 0.0}, rng);
  const stage1::FitVerdict v = stage1::fit_verdict(p, three_axes.raw_nT, three_axes.scalar_nT, full, {});
  EXPECT_EQ(v.status, Status::Converged) << v.reason;
  // At the paper's 0.5 nT the parameters' sd is of order noise / (F sqrt(36 / 9)) = 5e-6 times a
  // geometry factor of a few: two orders below the limit.
  EXPECT_LT(v.max_relative_sd, stage1::ConditioningLimits{}.max_parameter_sd / 100.0) << v.reason;
}

// With noise, one sweep's readings lie on an ellipse up to the noise. A solver can run off along
// the free direction until its centre lies in the ellipse's plane (a 37,000 nT offset error seen
// in the coverage sweep); about that centre the readings' offset across the plane is noise, which
// column scaling of the design would blow up to look like a determined direction.
TEST(Stage1Verdict, FitVerdictSeesASingleAxisAboutACentreInItsPlane) {
  std::mt19937_64 rng(65);
  // An ideal sensor: its readings lie on a circle, and a centre at the circle's centre with a
  // uniform scale up to the field fits them to the noise (a small noise floor).
  const IntrinsicData one_axis = generate(IntrinsicErrors{}, paper_plan(1, 36, 10.0), {0.5, 0.05}, rng);
  IntrinsicParams p;
  p.h_nT = Vec3::Zero();
  for (const Vec3& b : one_axis.raw_nT) p.h_nT += b / static_cast<double>(one_axis.raw_nT.size());
  double radius_nT = 0.0;
  for (const Vec3& b : one_axis.raw_nT) radius_nT += (b - p.h_nT).norm() / static_cast<double>(one_axis.raw_nT.size());
  p.Q = Mat3::Identity() * (field_nT().norm() / radius_nT);
  ASSERT_LT(stage1::noise_floor(p, one_axis.raw_nT, one_axis.scalar_nT), 1e-4);
  const stage1::FitVerdict v =
      stage1::fit_verdict(p, one_axis.raw_nT, one_axis.scalar_nT, stage1::ModelOrder::Full, {});
  EXPECT_NE(v.status, Status::Converged) << v.reason;
  EXPECT_GT(v.max_relative_sd, 10 * stage1::ConditioningLimits{}.max_parameter_sd) << v.reason;
}

}  // namespace
}  // namespace mgtcal
