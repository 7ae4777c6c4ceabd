// The command line as a user meets it: the documented exit codes (0 success, 1 a failed run or
// stage, 2 bad usage or a bad file, with the file's place named), --help for every command, and
// command-line values overriding the scenario's. Runs the built mgtcal program itself.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "small_scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mgtcal::app_test;

const std::string kSmallScenario = "name: cli_small\ntrials: 3\nseed: 11\n" + mgtcal::test::kSmallExperiments + R"(estimators:
  intrinsic: [paper_ls]
  inter_sensor: [kabsch]
  ins: [wahba]
)";

TEST(Cli, EveryCommandHasHelp) {
  EXPECT_EQ(run_mgtcal("--help").exit_code, 0);
  for (const char* command : {"field", "simulate", "run", "sweep", "validate", "merge", "calibrate", "apply"}) {
    const Outcome help = run_mgtcal(std::string(command) + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_NE(help.output.find("Usage"), std::string::npos) << command << ": " << help.output;
  }
}

TEST(Cli, BadUsageExitsWithTwo) {
  EXPECT_EQ(run_mgtcal("").exit_code, 2);
  EXPECT_EQ(run_mgtcal("no_such_command").exit_code, 2);
  EXPECT_EQ(run_mgtcal("run --trials 0 x.yaml").exit_code, 2);
  const Outcome missing = run_mgtcal("validate /nonexistent/scenario.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/nonexistent/scenario.yaml"), std::string::npos) << missing.output;
}

TEST(Cli, BadScenarioExitsWithTwoAndNamesThePlace) {
  const fs::path dir = fresh_dir("bad_scenario");
  const fs::path file = write(dir / "bad.yaml", "name: bad\ntrials: 3\nfluxgates:\n  noise_nt: 0.5\n");
  const Outcome outcome = run_mgtcal("validate " + file.string());
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.output.find(file.string() + ":4:3"), std::string::npos) << outcome.output;
  EXPECT_NE(outcome.output.find("noise_nT"), std::string::npos) << outcome.output;  // the suggestion
  const Outcome run = run_mgtcal("run --quiet --out " + (dir / "out").string() + " " + file.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.csv"));  // nothing runs
}

TEST(Cli, CommandLineValuesOverrideTheScenario) {
  const fs::path dir = fresh_dir("override");
  const fs::path file = write(dir / "small.yaml", kSmallScenario);
  EXPECT_EQ(run_mgtcal("validate " + file.string()).exit_code, 0);
  const fs::path out = dir / "out";
  const Outcome run = run_mgtcal("run --quiet --trials 2 --seed 99 --threads 1 --out " + out.string() + " " +
                                 file.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream manifest_file(out / "manifest.json");
  ASSERT_TRUE(manifest_file.good());
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  EXPECT_NE(manifest.dump().find("\"seed\":99"), std::string::npos) << manifest.dump().substr(0, 400);
  EXPECT_NE(manifest.dump().find("\"threads\":1"), std::string::npos) << manifest.dump().substr(0, 400);
  EXPECT_NE(run.output.find("2 trials"), std::string::npos) << run.output;
}

/// The value of one per-trial metric from trials.csv, NaN if absent.
double trial_value(const fs::path& trials_csv, const std::string& row_prefix) {
  std::ifstream in(trials_csv);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(row_prefix, 0) == 0) return std::stod(line.substr(line.rfind(',') + 1));
  }
  return std::nan("");
}

// `simulate --scenario` writes the very trial that the runner scored: the truth it records is
// the runner's (the uncalibrated offset error is minus the true offset), bit for bit.
TEST(Cli, SimulateWritesTheTrialTheRunnerScored) {
  const fs::path dir = fresh_dir("simulate_scenario");
  const fs::path file = write(dir / "small.yaml", kSmallScenario);
  ASSERT_EQ(run_mgtcal("run --quiet --per-trial --trials 3 --seed 21 --out " + (dir / "run").string() + " " +
                       file.string()).exit_code, 0);
  const Outcome simulated = run_mgtcal("simulate --scenario " + file.string() + " --seed 21 --trial 2 --out " +
                                       (dir / "trial2").string());
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  std::ifstream truth_file(dir / "trial2" / "truth.json");
  const nlohmann::json truth = nlohmann::json::parse(truth_file);
  const double offset_x_nT = truth["intrinsic_errors"][0]["offset_nT"][0];
  EXPECT_EQ(-offset_x_nT, trial_value(dir / "run" / "trials.csv", "0,2,intrinsic,uncalibrated,1,offset_error_x_nT,"));
  EXPECT_EQ(run_mgtcal("simulate --scenario " + file.string() + " --point 1 --out " + (dir / "x").string()).exit_code,
            2);  // the scenario has one point
}

TEST(Cli, CalibrateExitsWithOneWhenAStageFailsAndStillWritesTheJson) {
  const fs::path dir = fresh_dir("calibrate");
  // One fluxgate resting in one pose: stage 1 cannot fit anything.
  std::string csv = "x,y,z\n";
  for (int i = 0; i < 40; ++i) csv += "20000,30000,-30000\n";
  const fs::path input = write(dir / "still.csv", csv);
  const fs::path out = dir / "cal.json";
  const Outcome outcome = run_mgtcal("calibrate " + input.string() + " --field-magnitude 50000 --out " + out.string());
  EXPECT_EQ(outcome.exit_code, 1) << outcome.output;
  std::ifstream json_file(out);
  ASSERT_TRUE(json_file.good());
  const nlohmann::json calibration = nlohmann::json::parse(json_file);
  EXPECT_NE(calibration.dump().find("Unobservable"), std::string::npos) << calibration.dump().substr(0, 600);
}

const std::string kPublicRecording = std::string(MGTCAL_TEST_DATA_DIR) + "/../estimators/real/bazhin_mag_out.txt";

// The public recording of raw counts (space separated, no header) with the field in counts: every
// full-model method accepts it by default and prints what a person checks.
TEST(Cli, CalibrateAcceptsThePublicRecordingOfCounts) {
  const fs::path dir = fresh_dir("public");
  for (const char* method : {"paper_ls", "ellipsoid", "ml", "twostep"}) {
    const fs::path out = dir / (std::string(method) + ".json");
    const Outcome outcome = run_mgtcal("calibrate " + kPublicRecording + " --intrinsic " + method +
                                       " --field-magnitude 170 --out " + out.string());
    EXPECT_EQ(outcome.exit_code, 0) << method << ": " << outcome.output;
    EXPECT_NE(outcome.output.find("directions covered"), std::string::npos) << outcome.output;
    EXPECT_EQ(outcome.output.find("warning"), std::string::npos) << outcome.output;
    std::ifstream json_file(out);
    const nlohmann::json calibration = nlohmann::json::parse(json_file);
    EXPECT_EQ(calibration["stages"]["intrinsic"]["sensors"][0]["status"], "Converged");
  }
  // The field in nT next to readings in counts: calibrated all the same, with a warning.
  const Outcome mixed = run_mgtcal("calibrate " + kPublicRecording + " --intrinsic ml --field-magnitude 50000 --out " +
                                   (dir / "mixed.json").string());
  EXPECT_EQ(mixed.exit_code, 0) << mixed.output;
  EXPECT_NE(mixed.output.find("warning: the field magnitude 50000 differs"), std::string::npos) << mixed.output;
}

TEST(Cli, CalibratePicksColumnsAndRefusesATimeColumnWithoutThem) {
  const fs::path dir = fresh_dir("columns");
  std::ifstream counts(kPublicRecording);
  std::string csv = "# t in s; x, y, z in counts\nt;x;y;z\n";
  int k = 0;
  for (double x, y, z; counts >> x >> y >> z; ++k) csv += std::to_string(0.1 * k) + ";" + std::to_string(x) + ";" +
                                                        std::to_string(y) + ";+" + std::to_string(z) + "\n";
  const fs::path input = write(dir / "txyz.csv", csv);
  const Outcome refused = run_mgtcal("calibrate " + input.string() + " --field-magnitude 170");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find(input.string() + ":3"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--columns"), std::string::npos) << refused.output;
  const Outcome by_name = run_mgtcal("calibrate " + input.string() + " --columns x,y,z --field-magnitude 170");
  EXPECT_EQ(by_name.exit_code, 0) << by_name.output;
  const Outcome by_position = run_mgtcal("calibrate " + input.string() + " --columns 2,3,4 --field-magnitude 170");
  EXPECT_EQ(by_position.exit_code, 0) << by_position.output;
}

TEST(Cli, CalibrateSucceedsOnSimulatedDataWithZero) {
  const fs::path dir = fresh_dir("simulated");
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + (dir / "data").string()).exit_code, 0);
  const Outcome outcome = run_mgtcal("calibrate " + (dir / "data").string() + " --intrinsic ml --inter kabsch --ins wahba");
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output.substr(0, 600);
  EXPECT_NE(outcome.output.find("\"R_ins\""), std::string::npos);
}

const std::string kSmallSweep = kSmallScenario + "sweep: {axes: [{key: fluxgates.noise_nT, values: [0.5, 2]}]}\n";

nlohmann::json read_json(const fs::path& file) { return nlohmann::json::parse(read_text(file)); }

// --per-trial and --trials reach every sweep point (each point re-reads the file with its own
// overrides, and once lost the command-line ones: exit 1 and no manifest).
TEST(Cli, SweepCommandLineValuesReachEveryPoint) {
  const fs::path dir = fresh_dir("sweep_per_trial");
  const fs::path file = write(dir / "sweep.yaml", kSmallSweep);
  const fs::path out = dir / "out";
  const Outcome sweep = run_mgtcal("sweep --quiet --per-trial --trials 2 --seed 5 --out " + out.string() + " " + file.string());
  ASSERT_EQ(sweep.exit_code, 0) << sweep.output;
  ASSERT_TRUE(fs::exists(out / "manifest.json"));
  const std::string trials = read_text(out / "trials.csv");
  for (const std::string point : {"0", "1"}) {
    EXPECT_NE(trials.find("\n" + point + ",1,intrinsic,"), std::string::npos) << point;
    EXPECT_EQ(trials.find("\n" + point + ",2,intrinsic,"), std::string::npos) << point;  // trial 2 of 0..1: none
    EXPECT_EQ(read_json(out / "points" / ("point_00000" + point + ".json"))["trials"], 2);
  }
}

// A run over an existing run needs --resume or --force; --force leaves none of the old files.
TEST(Cli, ForceReplacesARunWithoutLeavingItsFiles) {
  const fs::path dir = fresh_dir("force");
  const fs::path sweep = write(dir / "sweep.yaml", kSmallSweep);
  const fs::path out = dir / "out";
  ASSERT_EQ(run_mgtcal("sweep --quiet --trials 1 --out " + out.string() + " " + sweep.string()).exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "points" / "point_000001.json"));
  const Outcome forced = run_mgtcal("run --quiet --force --trials 1 --seed 8 --out " + out.string() + " " + sweep.string());
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_FALSE(fs::exists(out / "points" / "point_000001.json"));
  EXPECT_EQ(read_json(out / "run.json")["seed"], 8);
  EXPECT_EQ(read_json(out / "manifest.json")["points_in_folder"], nlohmann::json::array({0}));
}

// The manifest records the threads the run had, not the number asked for.
TEST(Cli, ManifestRecordsTheThreadsUsed) {
  const fs::path dir = fresh_dir("threads");
  const fs::path file = write(dir / "small.yaml", kSmallScenario);
  const fs::path out = dir / "out";
  ASSERT_EQ(run_mgtcal("run --quiet --trials 1 --threads 3 --out " + out.string() + " " + file.string()).exit_code, 0);
  EXPECT_EQ(read_json(out / "manifest.json")["threads"], 3);
  EXPECT_EQ(read_json(out / "points" / "point_000000.json")["threads"], 3);
}

// simulate and apply replace a dataset whole: no file of the old one survives the new one.
TEST(Cli, SimulateReplacesADatasetWhole) {
  const fs::path dir = fresh_dir("replace_dataset");
  const fs::path data = dir / "data";
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + data.string()).exit_code, 0);
  write(data / "stale.csv", "x\n");
  const std::string first_truth = read_text(data / "truth.json");
  ASSERT_EQ(run_mgtcal("simulate --seed 5 --out " + data.string()).exit_code, 0);
  EXPECT_FALSE(fs::exists(data / "stale.csv"));
  EXPECT_NE(read_text(data / "truth.json"), first_truth);
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_EQ(entry.path().filename(), "data");  // no .tmp or .old
}

TEST(Cli, CalibrateJointReportsTheJointSolveAndNeedsADatasetFolder) {
  const fs::path dir = fresh_dir("joint");
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + (dir / "data").string()).exit_code, 0);
  const Outcome outcome =
      run_mgtcal("calibrate " + (dir / "data").string() + " --intrinsic ml --inter kabsch --ins wahba --joint");
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output.substr(0, 600);
  const nlohmann::json calibration = nlohmann::json::parse(outcome.output.substr(outcome.output.find('{')));
  EXPECT_EQ(calibration["stages"]["joint"]["solve"]["status"], "Converged") << outcome.output.substr(0, 600);
  const Outcome bad = run_mgtcal("calibrate " + (dir / "data").string() + " --joint --joint-options '{\"linear_solver\": \"qr\"}'");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("linear_solver"), std::string::npos) << bad.output;
}

}  // namespace
