#include "core/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace mgtcal {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A handful of roundings in products of 3x3 rotations (entries <= 1): 16 eps is a safe bound.
constexpr double kRotationTol = 16 * kEps;

EulerZYX random_euler(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> elevation(-0.49 * kPi, 0.49 * kPi);
  return EulerZYX{angle(rng), elevation(rng), angle(rng)};
}

TEST(Frames, ElementaryRotationsAreRightHanded) {
  const double q = 0.5 * kPi;
  EXPECT_TRUE((Rx(q) * Vec3::UnitY()).isApprox(Vec3::UnitZ(), kRotationTol));
  EXPECT_TRUE((Ry(q) * Vec3::UnitZ()).isApprox(Vec3::UnitX(), kRotationTol));
  EXPECT_TRUE((Rz(q) * Vec3::UnitX()).isApprox(Vec3::UnitY(), kRotationTol));
}

TEST(Frames, EulerMatrixIsProductOfElementaryRotations) {
  std::mt19937_64 rng(15);
  for (int i = 0; i < 20; ++i) {
    const EulerZYX e = random_euler(rng);
    const Mat3 expected = Rz(e.gamma_rad) * Ry(e.beta_rad) * Rx(e.alpha_rad);
    EXPECT_TRUE(euler_zyx_matrix(e).isApprox(expected, kRotationTol));
  }
}

TEST(Frames, EulerMatrixMatchesExpandedEquation15) {
  const double a = 0.3, b = -0.7, g = 1.9;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cg = std::cos(g),
               sg = std::sin(g);
  Mat3 expected;
  expected << cb * cg, sa * sb * cg - ca * sg, ca * sb * cg + sa * sg, cb * sg, sa * sb * sg + ca * cg,
      ca * sb * sg - sa * cg, -sb, sa * cb, ca * cb;
  const Mat3 R = euler_zyx_matrix(EulerZYX{a, b, g});
  EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), kRotationTol);
}

TEST(Frames, EulerAnglesInvertEulerMatrix) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 50; ++i) {
    const EulerZYX e = random_euler(rng);
    const EulerZYX back = euler_zyx_angles(euler_zyx_matrix(e));
    // asin loses accuracy towards +-pi/2; at |beta| < 0.49 pi its condition number is below 32.
    const double tol = 64 * kEps * kPi;
    EXPECT_NEAR(back.alpha_rad, e.alpha_rad, tol);
    EXPECT_NEAR(back.beta_rad, e.beta_rad, tol);
    EXPECT_NEAR(back.gamma_rad, e.gamma_rad, tol);
  }
}

TEST(Frames, AttitudeRoundTrip) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> angle(-179.0, 179.0), pitch(-85.0, 85.0);
  for (int i = 0; i < 50; ++i) {
    const InsAttitudeDeg a{angle(rng), pitch(rng), angle(rng)};
    const InsAttitudeDeg back = attitude_from_C_nav_ins(C_nav_ins_from_attitude(a));
    // Degrees: a few eps of 180 degrees, times the asin condition number at 85 degrees (< 12).
    const double tol = 64 * kEps * 180.0;
    EXPECT_NEAR(back.roll_deg, a.roll_deg, tol);
    EXPECT_NEAR(back.pitch_deg, a.pitch_deg, tol);
    EXPECT_NEAR(back.yaw_deg, a.yaw_deg, tol);
  }
}

TEST(Frames, HeadingWithoutNoiseIsTheHeadingFromMagneticNorth) {
  // A field of declination D (azimuth of its horizontal part, clockwise from north) seen by an
  // ins at true heading -yaw: the compass reads -yaw - D, at any roll and pitch short of 90 deg.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> angle(-179.0, 179.0), pitch(-85.0, 85.0), declination(-30.0, 30.0);
  for (int i = 0; i < 50; ++i) {
    const double D = deg_to_rad(declination(rng));
    const Vec3 B_nav_nT = Vec3(std::sin(D), std::cos(D), -1.2) * 3.4e4;
    const InsAttitudeDeg a{angle(rng), pitch(rng), angle(rng)};
    const Vec3 B_ins_nT = C_nav_ins_from_attitude(a).transpose() * B_nav_nT;
    const double expected = std::remainder(-deg_to_rad(a.yaw_deg) - D, 2 * kPi);
    // Rounding of two rotations and an atan2 of the levelled horizontal components.
    EXPECT_NEAR(std::remainder(magnetic_heading_rad(B_ins_nT, a) - expected, 2 * kPi), 0.0, kRotationTol * 4);
  }
}

TEST(Frames, HeadingIgnoresTheYawAndTurnsWithTheField) {
  const Vec3 north_nT(0.0, 2e4, -4e4), east_nT(2e4, 0.0, -4e4);
  const InsAttitudeDeg level{0.0, 0.0, 0.0};
  EXPECT_NEAR(magnetic_heading_rad(north_nT, level), 0.0, kRotationTol);
  // Field from the east in the body frame: magnetic north is to the right, the nose points west of it.
  EXPECT_NEAR(magnetic_heading_rad(east_nT, level), -kPi / 2, kRotationTol);
  const InsAttitudeDeg yawed{0.0, 0.0, 40.0};
  EXPECT_EQ(magnetic_heading_rad(north_nT, yawed), magnetic_heading_rad(north_nT, level));
}

TEST(Frames, AttitudeIsRzRxRy) {
  const InsAttitudeDeg a{10.0, -20.0, 30.0};
  const Mat3 expected = Rz(deg_to_rad(30.0)) * Rx(deg_to_rad(-20.0)) * Ry(deg_to_rad(10.0));
  EXPECT_TRUE(C_nav_ins_from_attitude(a).isApprox(expected, kRotationTol));
}

TEST(Frames, YawPlus90MapsForwardToWest) {
  const Vec3 forward_nav = C_nav_ins_from_attitude({0.0, 0.0, 90.0}) * Vec3::UnitY();
  EXPECT_TRUE(forward_nav.isApprox(-Vec3::UnitX(), kRotationTol)) << forward_nav.transpose();
}

TEST(Frames, PitchUpRaisesTheNose) {
  const Vec3 forward_nav = C_nav_ins_from_attitude({0.0, 10.0, 0.0}) * Vec3::UnitY();
  EXPECT_NEAR(forward_nav.z(), std::sin(deg_to_rad(10.0)), kRotationTol);
  EXPECT_GT(forward_nav.z(), 0.0);
  EXPECT_NEAR(forward_nav.x(), 0.0, kRotationTol);
}

TEST(Frames, RollRightWingDownLowersTheRightAxis) {
  const Vec3 right_nav = C_nav_ins_from_attitude({10.0, 0.0, 0.0}) * Vec3::UnitX();
  EXPECT_NEAR(right_nav.z(), -std::sin(deg_to_rad(10.0)), kRotationTol);
  EXPECT_LT(right_nav.z(), 0.0);
  EXPECT_NEAR(right_nav.y(), 0.0, kRotationTol);
}

TEST(Frames, Equation22IsTransposedAttitude) {
  const Vec3 W0(0.3, -1.2, 2.5);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> angle(-179.0, 179.0), pitch(-85.0, 85.0);
  for (int i = 0; i < 20; ++i) {
    const InsAttitudeDeg a{angle(rng), pitch(rng), angle(rng)};
    const Vec3 W = Ry(-deg_to_rad(a.roll_deg)) * Rx(-deg_to_rad(a.pitch_deg)) * Rz(-deg_to_rad(a.yaw_deg)) * W0;
    const Vec3 expected = C_nav_ins_from_attitude(a).transpose() * W0;
    EXPECT_LT((W - expected).norm(), kRotationTol * W0.norm());
  }
}

TEST(Frames, SkewIsCrossProduct) {
  const Vec3 w(0.1, -2.0, 3.0), v(4.0, 0.5, -1.0);
  EXPECT_TRUE((skew(w) * v).isApprox(w.cross(v), kRotationTol));
}

TEST(Frames, So3LogInvertsExp) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 20; ++i) {
    // Drawn last component first, as GCC evaluated the constructor's arguments when the tests were
    // written: C++ leaves that order unspecified (clang goes left to right), so it is spelled out.
    const double wz = u(rng), wy = u(rng), wx = u(rng);
    const Vec3 w(wx, wy, wz);
    EXPECT_LT((so3_log(so3_exp(w)) - w).norm(), 64 * kEps * w.norm());
  }
  EXPECT_TRUE(so3_exp(Vec3::Zero()).isIdentity(0.0));
}

TEST(Frames, RotationAngleAccurateForTinyAngles) {
  const double angle = 1e-9;  // far below sqrt(eps), where acos of the trace would return 0
  const Mat3 R = so3_exp(Vec3(angle, 0.0, 0.0));
  EXPECT_NEAR(rotation_angle_rad(R), angle, 4 * kEps * angle);
  EXPECT_EQ(rotation_angle_rad(Mat3::Identity()), 0.0);
}

TEST(Frames, RotationAngleAccurateNearPi) {
  const Vec3 axis = Vec3(1.0, 2.0, -0.5).normalized();
  for (double delta : {1e-3, 1e-6, 1e-9}) {
    const double angle = kPi - delta;
    EXPECT_NEAR(rotation_angle_rad(so3_exp(angle * axis)), angle, 16 * kEps * kPi) << "delta " << delta;
  }
  EXPECT_NEAR(rotation_angle_rad(Rz(kPi)), kPi, 16 * kEps * kPi);
}

TEST(Frames, NearestRotationOfRotationIsItself) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 20; ++i) {
    const Mat3 R = euler_zyx_matrix(random_euler(rng));
    EXPECT_LT((nearest_rotation(R) - R).cwiseAbs().maxCoeff(), kRotationTol);
  }
}

TEST(Frames, NearestRotationOfNoisyMatrixIsProperRotation) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int i = 0; i < 20; ++i) {
    const Mat3 R = euler_zyx_matrix(random_euler(rng));
    Mat3 M = R;
    for (Eigen::Index k = 0; k < M.size(); ++k) M(k) += noise(rng);
    const Mat3 N = nearest_rotation(M);
    EXPECT_LT((N.transpose() * N - Mat3::Identity()).cwiseAbs().maxCoeff(), kRotationTol);
    EXPECT_NEAR(N.determinant(), 1.0, kRotationTol);
    // The projection must not be farther from M than the rotation M was made from.
    EXPECT_LE((N - M).norm(), (R - M).norm() + kRotationTol);
  }
  // A reflection is projected to a rotation, not returned as is.
  const Mat3 reflection = Vec3(1.0, 1.0, -1.0).asDiagonal();
  EXPECT_NEAR(nearest_rotation(reflection).determinant(), 1.0, kRotationTol);
}

}  // namespace
}  // namespace mgtcal
