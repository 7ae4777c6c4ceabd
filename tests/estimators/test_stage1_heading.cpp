// Heading-only calibration (estimators/stage1/heading.hpp) of a sensor that turned about the
// vertical only: the headings right to the noise, the vertical as the field model says, and the
// recordings it cannot calibrate refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "estimators/stage1/heading.hpp"

namespace mgtcal::stage1::heading {
namespace {

constexpr double kH = 35000.0, kV = -30000.0;  // nT: a mid-latitude field, north and up
constexpr double kNoise = 50.0;                // nT per axis

struct Turn {
  std::vector<Vec3> raw;
  std::vector<double> heading_rad;  ///< of each reading, the truth
  IntrinsicParams truth;
};

/// A level sensor turned about the vertical through span_deg of heading: B_sensor = Rz(-psi) B.
Turn level_turn(double span_deg, unsigned seed = 5, int samples = 400) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Turn t;
  t.truth.Q << 1.04, 0.0, 0.03, -0.02, 0.96, 0.02, 0.0, 0.0, 1.01;  // eq. (8)'s pattern
  t.truth.h_nT = Vec3(8000.0, -5000.0, 3000.0);                     // hard iron
  for (int i = 0; i < samples; ++i) {
    const double psi = span_deg * kPi / 180.0 * i / samples;
    const Vec3 B_sensor(kH * std::sin(psi), kH * std::cos(psi), kV);  // north turned by -psi
    const double nx = normal(rng), ny = normal(rng), nz = normal(rng);
    t.raw.push_back(t.truth.Q.inverse() * B_sensor + t.truth.h_nT + kNoise * Vec3(nx, ny, nz));
    t.heading_rad.push_back(psi);
  }
  return t;
}

/// Rms of the heading's error after the calibration p, a constant rotation of the frame removed.
double rms_heading_error_deg(const Turn& t, const IntrinsicParams& p) {
  std::vector<double> error;
  double mean = 0.0;
  for (std::size_t i = 0; i < t.raw.size(); ++i) {
    const Vec3 B = p.apply(t.raw[i]);
    const double e = std::remainder(std::atan2(B.x(), B.y()) - t.heading_rad[i], 2 * kPi);
    error.push_back(e);
    mean += e / static_cast<double>(t.raw.size());
  }
  double ss = 0.0;
  for (double e : error) ss += (e - mean) * (e - mean);
  return std::sqrt(ss / static_cast<double>(error.size())) * 180.0 / kPi;
}

TEST(Heading, ALevelTurnGivesHeadingsToTheNoise) {
  const Turn t = level_turn(360.0);
  const Result r = estimate(t.raw, kH, kV);
  ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
  EXPECT_GT(std::abs(r.axis.z()), 0.999);  // the turn axis is the vertical
  // The heading's precision: the noise across the horizontal field, 50 / 35000 rad = 0.082 deg.
  const double noise_deg = kNoise / kH * 180.0 / kPi;
  EXPECT_NEAR(r.heading_sd_deg, noise_deg, 0.2 * noise_deg);
  EXPECT_LT(rms_heading_error_deg(t, r.params), 1.5 * noise_deg);
  // Uncalibrated, the hard iron (9 700 nT across 35 000) errs by tens of degrees.
  EXPECT_GT(rms_heading_error_deg(t, IntrinsicParams{}), 100 * noise_deg);
  // The horizontal field is the model's and the mean vertical the model's V.
  double vertical = 0.0, radius = 0.0;
  for (const Vec3& b : t.raw) {
    const Vec3 B = r.params.apply(b);
    vertical += B.dot(r.axis) / static_cast<double>(t.raw.size());
    radius += (B - B.dot(r.axis) * r.axis).norm() / static_cast<double>(t.raw.size());
  }
  EXPECT_NEAR(std::abs(vertical), std::abs(kV), 1e-9 * std::abs(kV));
  EXPECT_NEAR(radius, kH, 3 * r.rms_radial_residual);
  EXPECT_EQ(r.heading_span_deg, 360.0);
  EXPECT_TRUE(r.vertical_from_model && r.horizontal_from_model);
}

TEST(Heading, WithoutAModelTheMagnitudeAndTheVerticalStayAsRecorded) {
  const Turn t = level_turn(360.0);
  const Result r = estimate(t.raw, std::nullopt, std::nullopt);
  ASSERT_EQ(r.summary.status, Status::Converged) << r.summary.reason;
  EXPECT_LT(rms_heading_error_deg(t, r.params), 1.5 * kNoise / kH * 180.0 / kPi);
  EXPECT_NEAR(r.params.Q.determinant(), 1.0, 1e-12);  // the ellipse's area kept
  EXPECT_NEAR(r.params.h_nT.dot(r.axis), 0.0, 1e-9 * kH);
  EXPECT_FALSE(r.vertical_from_model);
}

TEST(Heading, LessThanHalfACircleOrATumbleIsRefused) {
  const Result part = estimate(level_turn(120.0).raw, kH, kV);
  EXPECT_EQ(part.summary.status, Status::Unobservable) << part.summary.reason;
  EXPECT_NE(part.summary.reason.find("whole circle"), std::string::npos) << part.summary.reason;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<Vec3> tumble;
  for (int i = 0; i < 200; ++i) {
    const double x = normal(rng), y = normal(rng), z = normal(rng);
    tumble.push_back(Vec3(x, y, z).normalized() * 48000.0);
  }
  const Result r = estimate(tumble, kH, kV);
  EXPECT_EQ(r.summary.status, Status::Unobservable) << r.summary.reason;
  EXPECT_NE(r.summary.reason.find("full model"), std::string::npos) << r.summary.reason;
  EXPECT_EQ(estimate(std::vector<Vec3>(5, Vec3(1, 2, 3)), kH, kV).summary.status, Status::BadInput);
}

}  // namespace
}  // namespace mgtcal::stage1::heading
