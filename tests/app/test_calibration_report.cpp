// The report of a plain recording's stage-1 calibration (app/calibration_report.hpp): the
// estimate beside the status, the figures a person checks, warnings of a unit mix-up.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "app/calibration_report.hpp"

namespace mgtcal::app {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The issue's reproduction: 300 random directions of a 50000 nT field, per-axis scales
/// (1.01, 0.99, 1), offsets (300, -200, 150) nT, 1000 nT of noise.
PlainReadings issue_readings(int samples = 300, bool one_axis = false) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  PlainReadings r;
  for (int i = 0; i < samples; ++i) {
    // Drawn last component first, as GCC evaluated the constructor's arguments when the tests were
    // written: C++ leaves that order unspecified (clang goes left to right), so it is spelled out.
    const double uz = normal(rng), uy = normal(rng), ux = normal(rng);
    Vec3 u(ux, uy, uz);
    if (one_axis) u = Vec3(0.3, std::cos(0.1 * i), std::sin(0.1 * i));  // a turn about x
    const double nz = normal(rng), ny = normal(rng), nx = normal(rng);
    const Vec3 noise(nx, ny, nz);
    r.xyz.push_back(u.normalized().cwiseProduct(Vec3(1.01, 0.99, 1.0)) * 5e4 + Vec3(300, -200, 150) + 1000 * noise);
    r.line.push_back(i + 2);
  }
  r.columns = {1, 2, 3};
  r.names = {"x", "y", "z"};
  return r;
}

TEST(CalibrationReport, IssueReproductionIsUsableWithItsFigures) {
  const PlainCalibration c = calibrate_plain_readings(issue_readings(), 5e4, make_intrinsic_estimator("ellipsoid"));
  ASSERT_TRUE(c.usable) << c.text;
  const ordered_json& s = c.json["stages"]["intrinsic"]["sensors"][0];
  EXPECT_EQ(s["status"], "Converged");
  EXPECT_EQ(c.json["usable"], true);
  EXPECT_TRUE(c.warnings.empty());
  // 300 uniform directions over 50 cells leave none empty but with probability 50 e^-6 = 0.12;
  // at least 45 of 50 are covered but with a probability below 1e-6.
  EXPECT_GE(s["coverage"]["fraction"].get<double>(), 0.9);
  // Calibration takes the spread of |B| from the scale and offset errors (about 700 nT) down to
  // the noise's (1000 nT per axis: about 1000 nT along the field).
  EXPECT_LT(s["after"]["rms_residual"].get<double>(), s["before"]["rms_residual"].get<double>());
  EXPECT_LT(s["after"]["rms_residual"].get<double>(), 1100.0);
  EXPECT_GT(s["after"]["rms_residual"].get<double>(), 900.0);
  // The sd of the offsets: about 1000 nT * sqrt(3 / 300) = 100 nT.
  for (const char* h : {"hx", "hy", "hz"}) {
    EXPECT_GT(s["parameter_sd_by_name"][h].get<double>(), 50.0);
    EXPECT_LT(s["parameter_sd_by_name"][h].get<double>(), 200.0);
  }
  EXPECT_EQ(c.json["sensors"][0]["h"], s["estimate"]["h"]);
  EXPECT_TRUE(contains(c.text, "directions covered")) << c.text;
  EXPECT_TRUE(contains(c.text, "hz")) << c.text;
}

TEST(CalibrationReport, AFailedFitStillReportsItsEstimateAndWhatToDo) {
  const PlainCalibration c = calibrate_plain_readings(issue_readings(100, true), 5e4, make_intrinsic_estimator("ml"));
  EXPECT_FALSE(c.usable);
  EXPECT_EQ(c.json["usable"], false);
  const ordered_json& s = c.json["stages"]["intrinsic"]["sensors"][0];
  EXPECT_NE(s["status"], "Converged");
  EXPECT_FALSE(s["estimate"].is_null());
  EXPECT_EQ(c.json["sensors"][0]["Q"], s["estimate"]["Q"]);  // the estimate, not an identity
  EXPECT_TRUE(contains(s["advice"].get<std::string>(), "second axis")) << s.dump();
  EXPECT_TRUE(contains(c.text, "what to do")) << c.text;
}

TEST(CalibrationReport, NoEstimateIsNullNotIdentity) {
  PlainReadings still = issue_readings(40);
  for (Vec3& b : still.xyz) b = Vec3(2e4, 3e4, -3e4);
  const PlainCalibration c = calibrate_plain_readings(still, 5e4, make_intrinsic_estimator("paper_ls"));
  EXPECT_FALSE(c.usable);
  EXPECT_TRUE(c.json["sensors"][0]["Q"].is_null());
  EXPECT_TRUE(c.json["stages"]["intrinsic"]["sensors"][0]["estimate"].is_null());
}

TEST(CalibrationReport, WarnsOfAUnitMixUp) {
  const std::vector<Vec3> counts(10, Vec3(100.0, 120.0, -90.0));  // |b| = 180
  EXPECT_EQ(magnitude_warning(counts, 200.0), "");
  EXPECT_EQ(magnitude_warning(counts, 91.0), "");
  EXPECT_TRUE(contains(magnitude_warning(counts, 50000.0), "factor of 2"));
  EXPECT_TRUE(contains(magnitude_warning(counts, 80.0), "unit"));
  const PlainCalibration c = calibrate_plain_readings(issue_readings(), 0.5, make_intrinsic_estimator("ellipsoid"));
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_TRUE(contains(c.text, "warning:"));
}

}  // namespace
}  // namespace mgtcal::app
