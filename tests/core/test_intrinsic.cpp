#include "core/intrinsic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace mgtcal {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Errors of the size the paper reports (degrees of non-orthogonality, percent scale, uT offsets).
IntrinsicErrors random_errors(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-deg_to_rad(3.0), deg_to_rad(3.0));
  std::uniform_real_distribution<double> scale(0.95, 1.05);
  std::uniform_real_distribution<double> offset(-500.0, 500.0);
  IntrinsicErrors e;
  e.alpha_rad = angle(rng);
  e.beta_rad = angle(rng);
  e.gamma_rad = angle(rng);
  // Drawn last component first, as GCC evaluated the constructor's arguments when the tests were
  // written: C++ leaves that order unspecified (clang goes left to right), so it is spelled out.
  const double kz = scale(rng), ky = scale(rng), kx = scale(rng);
  e.scale = Vec3(kx, ky, kz);
  const double hz = offset(rng), hy = offset(rng), hx = offset(rng);
  e.offset_nT = Vec3(hx, hy, hz);
  return e;
}

TEST(Intrinsic, SensingAxesAreUnitRows) {
  std::mt19937_64 rng(1);
  const Mat3 T = sensing_axes(random_errors(rng));
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(T.row(r).norm(), 1.0, 4 * kEps);
  EXPECT_EQ(T.row(2), Vec3::UnitZ().transpose());
  EXPECT_EQ(T(0, 1), 0.0);  // x_m lies in the xOz plane
}

TEST(Intrinsic, ParamsHaveEquation8PatternWithPositiveDiagonal) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 20; ++i) {
    const IntrinsicParams p = to_params(random_errors(rng));
    EXPECT_EQ(p.Q(0, 1), 0.0);
    EXPECT_EQ(p.Q(2, 0), 0.0);
    EXPECT_EQ(p.Q(2, 1), 0.0);
    EXPECT_EQ(pattern_violation(p.Q), 0.0);
    EXPECT_GT(p.Q.diagonal().minCoeff(), 0.0);
  }
}

TEST(Intrinsic, PatternViolationMeasuresOffPatternEntries) {
  Mat3 Q = Mat3::Identity();
  Q(2, 1) = 0.01;
  EXPECT_NEAR(pattern_violation(Q), 0.01 / Q.norm(), 4 * kEps);
}

TEST(Intrinsic, ErrorsRoundTripThroughParams) {
  std::mt19937_64 rng(3);
  // Q is inverted twice (cond(Q) ~ 1.1 here); a few tens of roundings bound the error.
  const double tol = 32 * kEps;
  for (int i = 0; i < 20; ++i) {
    const IntrinsicErrors e = random_errors(rng);
    const IntrinsicErrors back = to_errors(to_params(e));
    EXPECT_NEAR(back.alpha_rad, e.alpha_rad, tol);
    EXPECT_NEAR(back.beta_rad, e.beta_rad, tol);
    EXPECT_NEAR(back.gamma_rad, e.gamma_rad, tol);
    EXPECT_LT((back.scale - e.scale).cwiseAbs().maxCoeff(), tol);
    EXPECT_EQ(back.offset_nT, e.offset_nT);
  }
}

TEST(Intrinsic, ApplyUndoesDistort) {
  std::mt19937_64 rng(4);
  const Vec3 B(21000.0, -3500.0, 43000.0);
  for (int i = 0; i < 20; ++i) {
    const IntrinsicParams p = to_params(random_errors(rng));
    const Vec3 back = p.apply(p.distort(B));
    // Relative to |B| plus the offset that is added and removed again.
    EXPECT_LT((back - B).norm(), 32 * kEps * (B.norm() + p.h_nT.norm()));
  }
}

TEST(Intrinsic, DistortIsTheForwardModel) {
  std::mt19937_64 rng(5);
  const IntrinsicErrors e = random_errors(rng);
  const Vec3 B(21000.0, -3500.0, 43000.0);
  const Vec3 expected = e.scale.asDiagonal() * sensing_axes(e) * B + e.offset_nT;
  EXPECT_LT((to_params(e).distort(B) - expected).norm(), 32 * kEps * B.norm());
}

TEST(Intrinsic, PatternFactorRecoversQ) {
  std::mt19937_64 rng(6);
  for (int i = 0; i < 20; ++i) {
    const Mat3 Q = to_params(random_errors(rng)).Q;
    Mat3 factor;
    ASSERT_TRUE(pattern_factor(Q.transpose() * Q, &factor));
    EXPECT_LT((factor - Q).cwiseAbs().maxCoeff(), 32 * kEps * Q.norm());
    EXPECT_EQ(pattern_violation(factor), 0.0);
  }
}

TEST(Intrinsic, PatternFactorRejectsNonPositiveDefinite) {
  Mat3 Q = Mat3::Identity();
  const Mat3 untouched = Q;
  Mat3 indefinite = Mat3::Identity();
  indefinite(2, 2) = -1.0;
  EXPECT_FALSE(pattern_factor(indefinite, &Q));
  Mat3 singular = Mat3::Identity();
  singular(1, 1) = 0.0;
  EXPECT_FALSE(pattern_factor(singular, &Q));
  EXPECT_EQ(Q, untouched);
}

}  // namespace
}  // namespace mgtcal
