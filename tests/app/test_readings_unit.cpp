// The readings' unit of a plain table (app/readings_unit.hpp) and its way into calibrate's report:
// declared, from the header or inferred, and every figure in it.
#include <gtest/gtest.h>

#include <string>

#include "app/calibrate_inputs.hpp"
#include "app/calibration_report.hpp"
#include "app/readings_unit.hpp"
#include "mems_recording.hpp"

namespace mgtcal::app {
namespace {

using testing::mems_recording;
using testing::MemsRecording;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ReadingsUnit, NamesAndSizes) {
  EXPECT_EQ(readings_unit("ut").name, "uT");
  EXPECT_EQ(readings_unit("uT").nT_per_unit, 1e3);
  EXPECT_EQ(readings_unit("mG").nT_per_unit, 1e2);
  EXPECT_EQ(readings_unit("G").nT_per_unit, 1e5);
  EXPECT_TRUE(readings_unit("counts").counts());
  EXPECT_THROW(readings_unit("tesla"), std::invalid_argument);
}

TEST(ReadingsUnit, FromTheHeadersSuffix) {
  EXPECT_EQ(unit_from_header({"x_uT", "y_uT", "z_uT"})->name, "uT");
  EXPECT_EQ(unit_from_header({"mx (mG)", "my (mG)", "mz (mG)"})->name, "mG");
  EXPECT_EQ(unit_from_header({"x[nT]", "y[nT]", "z[nT]"})->name, "nT");
  EXPECT_FALSE(unit_from_header({"x", "y", "z"}).has_value());
  EXPECT_FALSE(unit_from_header({"", "", ""}).has_value());
  EXPECT_FALSE(unit_from_header({"x_uT", "y", "z_uT"}).has_value());
  EXPECT_THROW(unit_from_header({"x_uT", "y_nT", "z_uT"}), std::invalid_argument);
}

TEST(ReadingsUnit, InferredFromTheMagnitude) {
  const MemsRecording rec = mems_recording();  // uT: |reading| about 48 plus the hard iron
  const ReadingsUnit with_model = inferred_unit(rec.readings.xyz, 48e3, std::nullopt);
  EXPECT_EQ(with_model.name, "uT");
  EXPECT_TRUE(contains(with_model.how, "inferred from the magnitude")) << with_model.how;
  EXPECT_EQ(inferred_unit(rec.readings.xyz, std::nullopt, 48.0).name, "uT");
  std::vector<Vec3> nT = rec.readings.xyz;
  for (Vec3& b : nT) b *= 1e3;
  EXPECT_EQ(inferred_unit(nT, 48e3, std::nullopt).name, "nT");
  std::vector<Vec3> gauss = rec.readings.xyz;
  for (Vec3& b : gauss) b *= 1e-2;
  EXPECT_EQ(inferred_unit(gauss, 48e3, std::nullopt).name, "G");
  // The public recording's counts: |reading| about 170, no unit's Earth field (17 uT as mG).
  EXPECT_EQ(inferred_unit({Vec3(100, 120, -60)}, std::nullopt, 170.0).name, "counts");
  EXPECT_EQ(inferred_unit({Vec3(100, 120, -60)}, 48e3, std::nullopt).name, "counts");
}

TEST(ReadingsUnit, ReasonsSayTheUnit) {
  EXPECT_EQ(in_unit("rms 0.34 nT, h_nT (5 nT)", "uT"), "rms 0.34 uT, h_nT (5 uT)");
}

// The microtesla recording: the reason, the figures and the keys in uT, none in nT.
TEST(ReadingsUnit, MicroteslaReadingsAreReportedInMicrotesla) {
  const MemsRecording rec = mems_recording();
  const ReadingsUnit uT = readings_unit("uT");
  const PlainField field = plain_field(KnownField{Vec3(0.0, 0.0, 48e3), std::nullopt}, std::nullopt, uT);
  EXPECT_DOUBLE_EQ(field.magnitude, 48.0);
  EXPECT_EQ(field.unit, "uT");
  const PlainCalibration c = calibrate_plain_readings(
      rec.readings, field.magnitude,
      calibrate_intrinsic_estimator("paper_ls", "", "--intrinsic-options", rec.readings.xyz.size()), uT, field.unit);
  ASSERT_TRUE(c.usable) << c.text;
  const ordered_json& s = c.json["stages"]["intrinsic"]["sensors"][0];
  EXPECT_EQ(c.json["unit"]["readings"], "uT");
  EXPECT_EQ(c.json["unit"]["calibrated"], "uT");
  EXPECT_EQ(c.json["field_magnitude"], 48.0);
  EXPECT_FALSE(c.json.contains("field_magnitude_nT"));
  EXPECT_FALSE(contains(s["reason"].get<std::string>(), "nT")) << s["reason"];
  EXPECT_TRUE(contains(s["reason"].get<std::string>(), "uT")) << s["reason"];
  EXPECT_FALSE(contains(c.text, " nT")) << c.text;
  EXPECT_TRUE(contains(c.text, "uT after")) << c.text;
}

// The same recording in counts of 0.1 uT against the model's field in nT: Q converts counts to
// nT, the scale found is the count's size, before and after are both in nT.
TEST(ReadingsUnit, CountsAgainstAFieldModelStateTheScaleFound) {
  const double count_uT = 0.1;
  const MemsRecording rec = mems_recording(count_uT);
  const ReadingsUnit counts = readings_unit("counts");
  const PlainField field = plain_field(KnownField{Vec3(0.0, 0.0, 48e3), std::nullopt}, std::nullopt, counts);
  EXPECT_EQ(field.unit, "nT");
  const PlainCalibration c = calibrate_plain_readings(
      rec.readings, field.magnitude,
      calibrate_intrinsic_estimator("ml", "", "--intrinsic-options", rec.readings.xyz.size()), counts, field.unit);
  ASSERT_TRUE(c.usable) << c.text;
  EXPECT_TRUE(c.warnings.empty()) << c.text;  // counts beside nT is no mix-up here
  const double scale = c.json["unit"]["scale_nT_per_count"].get<double>();
  const ordered_json& s = c.json["stages"]["intrinsic"]["sensors"][0];
  // The truth's Q (mean scale 1.0136 in uT per uT) times 100 nT per count, within 3 sd of the
  // least determined diagonal entry of Q (the mean scale's sd is below it).
  const double true_scale = rec.truth.Q.norm() / std::sqrt(3.0) * count_uT * 1e3;
  double sd = 0.0;
  for (const char* q : {"q11", "q22", "q33"}) sd = std::max(sd, s["parameter_sd_by_name"][q].get<double>());
  EXPECT_NEAR(scale, true_scale, 3 * sd);
  EXPECT_LT(3 * sd, 0.01 * true_scale);  // a bound that means something
  // Before: the readings times the scale, against 48000 nT: the hard iron's spread, thousands of nT.
  EXPECT_GT(s["before"]["rms_residual"].get<double>(), 1000.0);
  EXPECT_LT(s["before"]["rms_residual"].get<double>(), 48e3);
  EXPECT_NEAR(s["after"]["rms_residual"].get<double>(), 350.0, 35.0);  // the noise, in nT
  EXPECT_TRUE(contains(c.text, "nT per count")) << c.text;
  EXPECT_TRUE(contains(c.text, "nT before")) << c.text;
}

}  // namespace
}  // namespace mgtcal::app
