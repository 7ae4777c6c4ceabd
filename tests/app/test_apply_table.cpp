// `apply` on a plain table (issue 28 item 3): the x, y, z columns of --columns or of the
// calibration, every other column (time) passed through as written, the header in the corrected
// unit; and the unit of calibrate's figures, declared or inferred, end to end.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/apply.hpp"
#include "app/plain_csv.hpp"
#include "cli_helpers.hpp"
#include "mems_recording.hpp"

namespace mgtcal::app_test {
namespace {

using app::testing::mems_recording;
using app::testing::MemsRecording;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The issue's recording as "t_s,x_uT,y_uT,z_uT" (or without the unit suffixes), times as written.
fs::path write_timed(const fs::path& path, const MemsRecording& rec, const std::string& suffix) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t_s,x" << suffix << ",y" << suffix << ",z" << suffix << "\n";
  for (std::size_t i = 0; i < rec.readings.xyz.size(); ++i) {
    const Vec3& b = rec.readings.xyz[i];
    csv << "0.0" << (i % 10) << "e" << i / 10 << "," << b.x() << "," << b.y() << "," << b.z() << "\n";
  }
  return write(path, csv.str());
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ApplyTable, TheTimeColumnPassesThroughAndTheHeaderSaysTheUnit) {
  const fs::path dir = fresh_dir("apply_table");
  const MemsRecording rec = mems_recording();
  const fs::path input = write_timed(dir / "tumble.csv", rec, "_uT");
  const fs::path calibration = dir / "cal.json";
  const Outcome calibrated =
      run_mgtcal("calibrate " + input.string() + " --columns x_uT,y_uT,z_uT --lat 30.95 --lon 113.55 --height 50 " +
                 "--date 2025-06-01 --out " + calibration.string());
  ASSERT_EQ(calibrated.exit_code, 0) << calibrated.output;
  EXPECT_TRUE(contains(calibrated.output, "readings in uT (from the header (x_uT))")) << calibrated.output;
  const nlohmann::json document = nlohmann::json::parse(read_text(calibration));
  EXPECT_EQ(document["unit"]["calibrated"], "uT");
  // The model's field at the site, converted to the readings' unit.
  const Outcome field = run_mgtcal("field --lat 30.95 --lon 113.55 --height 50 --date 2025-06-01");
  ASSERT_EQ(field.exit_code, 0) << field.output;
  EXPECT_DOUBLE_EQ(document["field_magnitude"].get<double>(),
                   nlohmann::json::parse(field.output)["F_nT"].get<double>() / 1e3);

  // No --columns: apply takes those the calibration recorded.
  const fs::path out = dir / "corrected.csv";
  const Outcome applied = run_mgtcal("apply " + calibration.string() + " " + input.string() + " --out " + out.string());
  ASSERT_EQ(applied.exit_code, 0) << applied.output;
  const std::vector<std::string> in_lines = lines_of(read_text(input)), out_lines = lines_of(read_text(out));
  ASSERT_EQ(out_lines.size(), in_lines.size());
  EXPECT_EQ(out_lines[0], "t_s,x_uT,y_uT,z_uT");
  const app::PlainReadings corrected = app::read_plain_readings(out, {"x_uT", "y_uT", "z_uT"}, app::KeepCells::Yes);
  const Calibration c = app::read_calibration_file(calibration.string());
  for (std::size_t i = 1; i < in_lines.size(); ++i) {
    EXPECT_EQ(out_lines[i].substr(0, out_lines[i].find(',')), in_lines[i].substr(0, in_lines[i].find(',')));
    // The corrected reading, as written to the last bit.
    EXPECT_EQ(corrected.xyz[i - 1], c.intrinsic[0].apply(rec.readings.xyz[i - 1])) << i;
  }
  // Calibrated, the kept rows' magnitudes are the field's to the noise.
  EXPECT_NEAR(corrected.xyz[0].norm(), document["field_magnitude"].get<double>(), 5 * rec.noise_sd);
}

TEST(ApplyTable, ColumnsByPositionAndARecordingWithoutAHeader) {
  const fs::path dir = fresh_dir("apply_positions");
  std::string csv;
  for (int i = 0; i < 40; ++i)
    csv += "\"" + std::to_string(i) + ", a label\";" + std::to_string(100 + i) + ";" + std::to_string(-i) + ";5\n";
  const fs::path input = write(dir / "raw.csv", csv);
  const fs::path calibration = write(
      dir / "cal.json",
      R"({"sensors": [{"Q": [[2, 0, 0], [0, 2, 0], [0, 0, 2]], "h": [1, 1, 1]}], "unit": {"readings": "counts", "calibrated": "nT"},
          "stages": {"intrinsic": {"status": "Converged"}, "inter_sensor": {"status": "NotRun"}, "ins": {"status": "NotRun"}}})");
  const fs::path out = dir / "out.csv";
  const Outcome refused = run_mgtcal("apply " + calibration.string() + " " + input.string() + " --out " + out.string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(contains(refused.output, "--columns")) << refused.output;
  const Outcome applied =
      run_mgtcal("apply " + calibration.string() + " " + input.string() + " --columns 2,3,4 --out " + out.string());
  ASSERT_EQ(applied.exit_code, 0) << applied.output;
  const std::vector<std::string> lines = lines_of(read_text(out));
  ASSERT_EQ(lines.size(), 41u);
  EXPECT_EQ(lines[0], "column1,x_nT,y_nT,z_nT");
  EXPECT_EQ(lines[4], "\"3, a label\",204,-8,8");  // 2 (103 - 1), 2 (-3 - 1), 2 (5 - 1)
}

TEST(ApplyTable, ReadingsInAnotherUnitThanTheCalibrationsAreRefused) {
  const fs::path dir = fresh_dir("apply_unit");
  const fs::path input = write(dir / "raw.csv", "x_nT,y_nT,z_nT\n1,2,3\n");
  const fs::path calibration = write(
      dir / "cal.json",
      R"({"sensors": [{"Q": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "h": [0, 0, 0]}], "unit": {"readings": "uT", "calibrated": "uT"},
          "stages": {"intrinsic": {"status": "Converged"}, "inter_sensor": {"status": "NotRun"}, "ins": {"status": "NotRun"}}})");
  const Outcome refused =
      run_mgtcal("apply " + calibration.string() + " " + input.string() + " --out " + (dir / "out.csv").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(contains(refused.output, "the readings are in nT")) << refused.output;
}

TEST(ApplyTable, CalibrateRefusesAUnitTheHeaderContradictsAndAUnitForADataset) {
  const fs::path dir = fresh_dir("unit_flags");
  const MemsRecording rec = mems_recording();
  const fs::path input = write_timed(dir / "tumble.csv", rec, "_uT");
  const Outcome contradicted =
      run_mgtcal("calibrate " + input.string() + " --columns 2,3,4 --unit nT --field-magnitude 48");
  EXPECT_EQ(contradicted.exit_code, 2) << contradicted.output;
  EXPECT_TRUE(contains(contradicted.output, "the header says uT")) << contradicted.output;
  const Outcome unknown = run_mgtcal("calibrate " + input.string() + " --columns 2,3,4 --unit tesla");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  // Inferred from the given magnitude without a header's unit, and said so.
  const fs::path bare = write_timed(dir / "bare.csv", rec, "");
  const Outcome inferred = run_mgtcal("calibrate " + bare.string() + " --columns x,y,z --field-magnitude 48 --out " +
                                      (dir / "c.json").string());
  EXPECT_EQ(inferred.exit_code, 0) << inferred.output;
  EXPECT_TRUE(contains(inferred.output, "readings in uT (inferred from the magnitude")) << inferred.output;
}

}  // namespace
}  // namespace mgtcal::app_test
