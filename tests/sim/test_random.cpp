#include "sim/random.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/spread.hpp"

namespace mgtcal::sim {
namespace {

constexpr int kDraws = 20000;

TEST(RandomStream, DependsOnlyOnItsKeyCounterAndSubstream) {
  RandomStream a(StreamId{5, 6, 7}, 1), b(StreamId{5, 6, 7}, 1);
  RandomStream other_seed(StreamId{4, 6, 7}, 1), other_stream(StreamId{5, 5, 7}, 1), other_trial(StreamId{5, 6, 8}, 1),
      other_substream(StreamId{5, 6, 7}, 2), high_trial(StreamId{5, 6, 7 + (1ull << 32)}, 1);
  for (int i = 0; i < 10; ++i) {
    const std::uint64_t w = a.next_u64();
    EXPECT_EQ(w, b.next_u64());
    EXPECT_NE(w, other_seed.next_u64());
    EXPECT_NE(w, other_stream.next_u64());
    EXPECT_NE(w, other_trial.next_u64());
    EXPECT_NE(w, other_substream.next_u64());
    EXPECT_NE(w, high_trial.next_u64());
  }
}

TEST(RandomStream, NormalsHaveZeroMeanAndUnitVariance) {
  RandomStream rng(StreamId{1, 0, 0}, 0);
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double z = rng.normal();
    sum += z;
    sum_sq += z * z;
  }
  const double mean = sum / kDraws, var = sum_sq / kDraws - mean * mean;
  // Five standard errors: sd(mean) = 1/sqrt(n), sd(var) = sqrt(2/n).
  EXPECT_LT(std::abs(mean), 5.0 / std::sqrt(kDraws));
  EXPECT_LT(std::abs(var - 1.0), 5.0 * std::sqrt(2.0 / kDraws));
}

TEST(RandomStream, RotationsAreUniformOnSO3) {
  // Haar measure: E[R] = 0, and the rotation angle has P(angle <= t) = (t - sin t) / pi, so
  // P(angle <= pi/2) = (pi/2 - 1)/pi (a naive sampler of uniform Euler angles fails both).
  RandomStream rng(StreamId{2, 0, 0}, 0);
  Mat3 sum = Mat3::Zero();
  int small = 0;
  for (int i = 0; i < kDraws; ++i) {
    const Mat3 R = rng.uniform_rotation();
    ASSERT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-14);
    sum += R;
    if (rotation_angle_rad(R) <= 0.5 * kPi) ++small;
  }
  // Each entry has variance 1/3.
  EXPECT_LT((sum / kDraws).cwiseAbs().maxCoeff(), 5.0 * std::sqrt(1.0 / 3.0 / kDraws));
  const double p = (0.5 * kPi - 1.0) / kPi;
  EXPECT_NEAR(static_cast<double>(small) / kDraws, p, 5.0 * std::sqrt(p * (1 - p) / kDraws));
}

TEST(Spread, DrawsFollowTheirDistributionAndAlwaysConsumeTwoWords) {
  const Spread fixed = Spread::fixed(3.0), uniform = Spread::uniform(-2.0, 5.0), normal = Spread::normal(1.0, 0.5);
  RandomStream rng(StreamId{3, 0, 0}, 0);
  double normal_sum = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    EXPECT_EQ(fixed.draw(rng), 3.0);
    const double u = uniform.draw(rng);
    EXPECT_GE(u, -2.0);
    EXPECT_LE(u, 5.0);
    normal_sum += normal.draw(rng);
  }
  EXPECT_NEAR(normal_sum / kDraws, 1.0, 5.0 * 0.5 / std::sqrt(kDraws));
  // Whatever the kind, one draw uses two words: the next word is the same after any of them.
  for (const Spread& s : {fixed, uniform, normal}) {
    RandomStream a(StreamId{9, 0, 0}, 0), b(StreamId{9, 0, 0}, 0);
    s.draw(a);
    b.next_u64();
    b.next_u64();
    EXPECT_EQ(a.next_u64(), b.next_u64()) << s.to_string();
  }
}

TEST(Spread, ValidationAndBounds) {
  EXPECT_EQ(Spread::uniform(1, 2).validate(), "");
  EXPECT_NE(Spread::uniform(2, 1).validate(), "");
  EXPECT_NE(Spread::normal(0, -1).validate(), "");
  EXPECT_NE(Spread::fixed(std::nan("")).validate(), "");
  EXPECT_EQ(Spread::normal(1, 0.5).lowest(), 1 - 8 * 0.5);
  const SensorSpread per_sensor(std::vector<Spread>{Spread::fixed(1), Spread::fixed(2)});
  EXPECT_EQ(per_sensor[1].a, 2.0);
  EXPECT_NE(per_sensor.validate("x", 4).find("expected 1 (shared) or 4"), std::string::npos);
  EXPECT_EQ(SensorSpread(Spread::fixed(1))[3].a, 1.0);
}

TEST(Spread, SmallRotationHasTheDrawnAngle) {
  RandomStream rng(StreamId{4, 0, 0}, 0);
  for (int i = 0; i < 100; ++i) {
    EXPECT_NEAR(rad_to_deg(rotation_angle_rad(draw_small_rotation(Spread::fixed(0.7), rng))), 0.7, 1e-12);
  }
}

}  // namespace
}  // namespace mgtcal::sim
