#include "sim/geomagnetic.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace mgtcal::sim {
namespace {

// One row of NOAA's WMM2025 test values, with the number of decimals each column is printed
// with (so that the tolerance is the file's own rounding).
struct TestValue {
  std::vector<double> v;
  std::vector<int> decimals;
};
enum Column {
  kDate,
  kHeight_km,
  kLat,
  kLon,
  kX,
  kY,
  kZ,
  kH,
  kF,
  kI,
  kD,
  kXdot,
  kYdot,
  kZdot,
  kHdot,
  kFdot,
  kIdot,
  kDdot
};
constexpr int kColumns = 18;

std::vector<TestValue> read_test_values() {
  std::ifstream in(std::string(MGTCAL_TEST_DATA_DIR) + "/WMM2025_test_values_2025.txt");
  std::vector<TestValue> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    TestValue row;
    std::string token;
    while (fields >> token) {
      row.v.push_back(std::stod(token));
      const auto dot = token.find('.');
      row.decimals.push_back(dot == std::string::npos ? 0 : static_cast<int>(token.size() - dot - 1));
    }
    if (row.v.size() == kColumns) rows.push_back(row);
  }
  return rows;
}

// Half a unit of the last printed digit, widened by the rounding error of the comparison.
double rounding_tolerance(const TestValue& row, int column) {
  return 0.5 * std::pow(10.0, -row.decimals[column]) * (1.0 + 1e-9) + 1e-9;
}

TEST(Geomagnetic, Wmm2025MatchesAllSixOfficialTestValues) {
  const std::vector<TestValue> rows = read_test_values();
  ASSERT_EQ(rows.size(), 6u) << "the test-value file should hold six points";
  const GeomagneticModel model;
  for (const auto& row : rows) {
    const auto& v = row.v;
    const Site site{v[kLat], v[kLon], 1000.0 * v[kHeight_km]};
    const GeomagneticElements e = model.evaluate(site, v[kDate]);
    SCOPED_TRACE("lat " + std::to_string(v[kLat]) + " lon " + std::to_string(v[kLon]) + " h " +
                 std::to_string(v[kHeight_km]) + " km");
    // WMM axes: X north, Y east, Z down; ours: east, north, up.
    const double X = e.B_enu_nT.y(), Y = e.B_enu_nT.x(), Z = -e.B_enu_nT.z();
    const double Xdot = e.dB_enu_nT_per_yr.y(), Ydot = e.dB_enu_nT_per_yr.x(), Zdot = -e.dB_enu_nT_per_yr.z();
    const std::vector<std::pair<int, double>> computed = {{kX, X},
                                                          {kY, Y},
                                                          {kZ, Z},
                                                          {kH, e.H_nT},
                                                          {kF, e.F_nT},
                                                          {kI, e.I_deg},
                                                          {kD, e.D_deg},
                                                          {kXdot, Xdot},
                                                          {kYdot, Ydot},
                                                          {kZdot, Zdot},
                                                          {kHdot, e.dH_nT_per_yr},
                                                          {kFdot, e.dF_nT_per_yr},
                                                          {kIdot, e.dI_deg_per_yr},
                                                          {kDdot, e.dD_deg_per_yr}};
    for (const auto& [column, value] : computed) {
      EXPECT_NEAR(value, v[column], rounding_tolerance(row, column)) << "column " << column;
    }
  }
}

TEST(Geomagnetic, DateOutsideValidityThrowsNamingTheRange) {
  const GeomagneticModel model;
  try {
    model.evaluate(Site{}, 2031.0);
    FAIL() << "expected GeomagneticError";
  } catch (const GeomagneticError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("2031.000"), std::string::npos) << message;
    EXPECT_NE(message.find("outside the validity of wmm2025 (2025.0 to 2030.0)"), std::string::npos) << message;
  }
  EXPECT_THROW(model.evaluate(Site{}, 2024.9), GeomagneticError);
  EXPECT_NO_THROW(model.evaluate(Site{}, 2025.0));
  EXPECT_NO_THROW(model.evaluate(Site{}, 2030.0));
}

TEST(Geomagnetic, HeightOutsideValidityThrows) {
  const GeomagneticModel model;
  EXPECT_THROW(model.evaluate(Site{30.0, 110.0, -2000.0}, 2025.5), GeomagneticError);
  EXPECT_THROW(model.evaluate(Site{30.0, 110.0, 900e3}, 2025.5), GeomagneticError);
}

TEST(Geomagnetic, UnknownModelThrowsNamingIt) {
  try {
    GeomagneticModel model("nosuchmodel2099");
    FAIL() << "expected GeomagneticError";
  } catch (const GeomagneticError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown geomagnetic model 'nosuchmodel2099'"), std::string::npos) << e.what();
  }
}

TEST(Geomagnetic, BuiltinNameIsCaseInsensitiveAndReloadsFromTheCache) {
  const GeomagneticModel first;
  const GeomagneticModel second("WMM2025");
  const Site site;
  EXPECT_EQ(first.evaluate(site, 2025.5).B_enu_nT, second.evaluate(site, 2025.5).B_enu_nT);
}

TEST(Geomagnetic, InstalledGeographicLibModelsAreFoundByName) {
  // Install the converted WMM2025 under another name in a private magnetic path.
  const std::filesystem::path folder =
      std::filesystem::path(testing::TempDir()) / ("mgtcal_test_magnetic_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  convert_wmm_cof(std::filesystem::path(MGTCAL_DATA_DIR) / "WMM2025.COF", folder, "testwmm", "testwmm");
  const char* previous = std::getenv("GEOGRAPHICLIB_MAGNETIC_PATH");
  const std::string saved = previous != nullptr ? previous : "";
  ::setenv("GEOGRAPHICLIB_MAGNETIC_PATH", folder.c_str(), 1);
  const GeomagneticModel installed("testwmm");
  if (previous != nullptr) {
    ::setenv("GEOGRAPHICLIB_MAGNETIC_PATH", saved.c_str(), 1);
  } else {
    ::unsetenv("GEOGRAPHICLIB_MAGNETIC_PATH");
  }
  std::filesystem::remove_all(folder);
  const Site site;
  EXPECT_EQ(installed.evaluate(site, 2026.0).B_enu_nT, GeomagneticModel().evaluate(site, 2026.0).B_enu_nT);
  EXPECT_EQ(installed.max_year(), 2030.0);
}

TEST(Geomagnetic, TheEnvironmentCanMoveTheBuiltinCoefficients) {
  // An installed Python module points MGTCAL_DATA_DIR at its own copy of WMM2025.COF.
  const std::filesystem::path folder =
      std::filesystem::path(testing::TempDir()) / ("mgtcal_test_data_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  ::setenv("MGTCAL_DATA_DIR", folder.c_str(), 1);
  EXPECT_THROW(GeomagneticModel{}, GeomagneticError);  // not there yet
  std::filesystem::copy_file(std::filesystem::path(MGTCAL_DATA_DIR) / "WMM2025.COF", folder / "WMM2025.COF");
  const Vec3 moved = GeomagneticModel().evaluate(Site{}, 2025.5).B_enu_nT;
  ::unsetenv("MGTCAL_DATA_DIR");
  std::filesystem::remove_all(folder);
  EXPECT_EQ(moved, GeomagneticModel().evaluate(Site{}, 2025.5).B_enu_nT);
}

TEST(Geomagnetic, ConcurrentFirstUseConvertsTheBuiltinModelSafely) {
  // A fresh cache (TMPDIR decides temp_directory_path) and many threads loading at once: each
  // writes temporary files and renames them, so every load sees a complete model.
  const std::filesystem::path tmp =
      std::filesystem::path(testing::TempDir()) / ("mgtcal_test_cache_" + std::to_string(::getpid()));
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  const char* previous = std::getenv("TMPDIR");
  const std::string saved = previous != nullptr ? previous : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  constexpr int kThreads = 8;
  std::vector<Vec3> fields(kThreads);
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      try {
        fields[i] = GeomagneticModel().evaluate(Site{}, 2025.5).B_enu_nT;
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  if (previous != nullptr) {
    ::setenv("TMPDIR", saved.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tmp / "mgtcal-models")) files += entry.is_regular_file();
  std::filesystem::remove_all(tmp);
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(errors[i], "");
    EXPECT_EQ(fields[i], fields[0]);
  }
  EXPECT_EQ(files, 2u) << "no temporary file may be left behind";
  EXPECT_GT(fields[0].norm(), 40000.0);
}

TEST(Geomagnetic, ParsesDecimalYearsAndCalendarDates) {
  EXPECT_DOUBLE_EQ(parse_decimal_year("2025.5"), 2025.5);
  EXPECT_DOUBLE_EQ(parse_decimal_year("2025"), 2025.0);
  EXPECT_DOUBLE_EQ(parse_decimal_year("2025-01-01"), 2025.0);
  // Day of year 183 of 365 (non-leap): 2025 + 182 / 365.
  EXPECT_DOUBLE_EQ(parse_decimal_year("2025-07-02"), 2025.0 + 182.0 / 365.0);
  // 2024 is a leap year: 31 December is day 366.
  EXPECT_DOUBLE_EQ(parse_decimal_year("2024-12-31"), 2024.0 + 365.0 / 366.0);
  EXPECT_DOUBLE_EQ(parse_decimal_year("2024-02-29"), 2024.0 + 59.0 / 366.0);
}

TEST(Geomagnetic, RejectsBadDatesWithAMessage) {
  for (const std::string bad : {"", "abc", "2025.5x", "2025-02-29", "2025-13-01", "2025-00-10", "2025-04-31", "nan"}) {
    try {
      parse_decimal_year(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("bad date '" + bad + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(Geomagnetic, SiteValidationNamesTheField) {
  EXPECT_EQ(Site{}.validate(), "");
  EXPECT_NE(Site({91.0, 0.0, 0.0}).validate().find("latitude_deg"), std::string::npos);
  EXPECT_NE(Site({0.0, std::nan(""), 0.0}).validate().find("longitude_deg"), std::string::npos);
}

}  // namespace
}  // namespace mgtcal::sim
