// The runner's guarantees: outputs identical for any thread count; an interrupted and resumed
// sweep, and merged shards, equal one uninterrupted run; and the scores' basic properties.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"
#include "small_scenario.hpp"

namespace mgtcal::experiment {
namespace {

namespace fs = std::filesystem;

// Small: few poses, one or two estimators per stage, three sweep points, a handful of trials.
const std::string kScenario = "name: small\ntrials: 4\nseed: 3\n" + test::kSmallExperiments + R"(estimators:
  intrinsic: [paper_ls]
  inter_sensor: [kabsch, paper_lm]
  ins: [plane_normal]
outputs: {per_trial_csv: true}
sweep:
  axes:
    - {key: fluxgates.noise_nT, values: [0.2, 1, 3]}
)";

// CTest runs each test in its own process, several at once: the process id keeps their folders apart.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("mgtcal_runner_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

RunOptions options(const fs::path& out, int threads, bool sweep) {
  RunOptions o;
  o.out_dir = out;
  o.threads = threads;
  o.sweep = sweep;
  o.progress = ProgressStyle::Quiet;
  return o;
}

const std::vector<std::string> kReproducible = {"summary.csv", "failures.csv", "trials.csv", "run.json"};

void expect_same_outputs(const fs::path& a, const fs::path& b, std::size_t points) {
  for (const auto& name : kReproducible) {
    EXPECT_EQ(read_file(a / name), read_file(b / name)) << name;
  }
  for (std::size_t p = 0; p < points; ++p) {
    for (const std::string suffix : {".summary.csv", ".failures.csv", ".trials.csv"}) {
      EXPECT_EQ(read_file(point_file(a, p, suffix)), read_file(point_file(b, p, suffix))) << p << suffix;
    }
  }
}

class RunnerTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(parse_scenario(kScenario, "small.yaml"));
    reference_ = new fs::path(fresh_dir("reference"));
    run_scenario(*scenario_, options(*reference_, 2, true));
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete reference_;
  }
  static Scenario* scenario_;
  static fs::path* reference_;  ///< one uninterrupted sweep on two threads
};
Scenario* RunnerTest::scenario_ = nullptr;
fs::path* RunnerTest::reference_ = nullptr;

TEST_F(RunnerTest, OneAndTwoThreadsGiveIdenticalOutputs) {
  const fs::path one = fresh_dir("one_thread");
  const RunReport report = run_scenario(*scenario_, options(one, 1, true));
  EXPECT_EQ(report.threads, 1);
  EXPECT_EQ(report.points_run, 3u);
  expect_same_outputs(one, *reference_, 3);
}

TEST_F(RunnerTest, InterruptedAndResumedSweepEqualsOneRun) {
  const fs::path dir = fresh_dir("resumed");
  RunOptions first = options(dir, 2, true);
  first.on_point = [](const SweepPoint&, const PointAccumulator&) { throw std::runtime_error("interrupted"); };
  EXPECT_THROW(run_scenario(*scenario_, first), std::runtime_error);
  EXPECT_TRUE(fs::exists(point_file(dir, 0, ".json")));
  EXPECT_FALSE(fs::exists(point_file(dir, 1, ".json")));
  const std::string finished_marker = read_file(point_file(dir, 0, ".json"));

  RunOptions resume = options(dir, 1, true);
  resume.resume = true;
  const RunReport report = run_scenario(*scenario_, resume);
  EXPECT_EQ(report.points_resumed, 1u);
  EXPECT_EQ(report.points_run, 2u);
  EXPECT_EQ(read_file(point_file(dir, 0, ".json")), finished_marker);  // not redone
  expect_same_outputs(dir, *reference_, 3);
}

TEST_F(RunnerTest, MergedShardsEqualOneRun) {
  std::vector<fs::path> shards;
  for (std::size_t i = 0; i < 2; ++i) {
    shards.push_back(fresh_dir("shard" + std::to_string(i)));
    RunOptions o = options(shards.back(), 1, true);
    o.shard = i;
    o.shards = 2;
    EXPECT_EQ(run_scenario(*scenario_, o).points_run, i == 0 ? 2u : 1u);
  }
  const fs::path merged = fresh_dir("merged");
  merge_runs(shards, merged);
  expect_same_outputs(merged, *reference_, 3);
  // A shard alone is not the whole sweep.
  EXPECT_THROW(merge_runs({shards[0]}, fresh_dir("merged_half")), RunError);
}

TEST_F(RunnerTest, ResumeOfADifferentRunIsRefused) {
  const fs::path dir = fresh_dir("different");
  run_scenario(*scenario_, options(dir, 2, false));
  RunOptions other = options(dir, 2, false);
  other.seed = 99;
  other.resume = true;
  EXPECT_THROW(run_scenario(*scenario_, other), RunError);
}

// A second run into a folder that a run is writing is refused while the first holds its lock
// (the lock goes with the process, so a killed run leaves none behind).
TEST_F(RunnerTest, ASecondRunIntoALockedFolderIsRefused) {
  const fs::path dir = fresh_dir("locked");
  fs::create_directories(dir);
  {
    const FolderLock first(dir / ".lock");
    try {
      run_scenario(*scenario_, options(dir, 1, false));
      ADD_FAILURE() << "the locked folder was written";
    } catch (const RunError& e) {
      EXPECT_NE(std::string(e.what()).find("another mgtcal is writing into"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "run.json"));
  }
  EXPECT_NO_THROW(run_scenario(*scenario_, options(dir, 1, false)));
}

// A resume clears the temporary files that a killed run left in the folder and in points/.
TEST_F(RunnerTest, ResumeRemovesTemporaryFilesOfAKilledRun) {
  const fs::path dir = fresh_dir("leftovers");
  run_scenario(*scenario_, options(dir, 1, false));
  std::ofstream(dir / "summary.csv.tmp-12345") << "half";
  std::ofstream(dir / "points" / "point_000000.summary.csv.tmp-12345") << "half";
  RunOptions resume = options(dir, 1, false);
  resume.resume = true;
  run_scenario(*scenario_, resume);
  EXPECT_FALSE(fs::exists(dir / "summary.csv.tmp-12345"));
  EXPECT_FALSE(fs::exists(dir / "points" / "point_000000.summary.csv.tmp-12345"));
}

/// summary.csv rows of one estimator and metric, as field lists.
std::vector<std::vector<std::string>> rows(const fs::path& dir, const std::string& stage, const std::string& estimator,
                                           const std::string& metric) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(read_file(dir / "summary.csv"));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream cells(line);
    std::string c;
    while (std::getline(cells, c, ',')) f.push_back(c);
    // point, noise, stage, estimator, sensor, metric, data, trials, n, failure_rate, mean, sd, rmse, median,
    // p05, p95, quantile_error, bound_sd, efficiency
    if (f[2] == stage && f[3] == estimator && f[5] == metric) out.push_back(f);
  }
  return out;
}

TEST_F(RunnerTest, ScoresHaveTheirBasicProperties) {
  // The exact calibration has no parameter error, and no rotation error.
  for (const auto& r : rows(*reference_, "intrinsic", "truth", "offset_error_x_nT")) EXPECT_EQ(std::stod(r[12]), 0.0);
  for (const auto& r : rows(*reference_, "inter_sensor", "truth", "rotation_error_arcsec")) EXPECT_LT(std::stod(r[12]), 1e-6);
  // Uncalibrated, the rotation error is the injected misalignment: uniform(0.7, 1.4) deg by default.
  for (const auto& r : rows(*reference_, "inter_sensor", "uncalibrated", "rotation_error_arcsec")) {
    EXPECT_GE(std::stod(r[10]), 0.7 * 3600);
    EXPECT_LE(std::stod(r[10]), 1.4 * 3600);
  }
  // Estimators get a bound, and every trial counts where nothing failed.
  const auto kabsch = rows(*reference_, "inter_sensor", "kabsch", "rotation_error_arcsec");
  ASSERT_EQ(kabsch.size(), 9u);  // 3 points x sensors 2..4
  for (const auto& r : kabsch) {
    EXPECT_GT(std::stod(r[17]), 0.0);  // bound_sd
    EXPECT_EQ(r[7], "4");              // trials
  }
  // Three times the noise, about three times the bound.
  EXPECT_NEAR(std::stod(kabsch[6][17]) / std::stod(kabsch[0][17]), 15.0, 1.5);
}

}  // namespace
}  // namespace mgtcal::experiment
