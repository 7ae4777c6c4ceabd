// The command line as a user meets it: the documented exit codes (0 success, 1 a failed run or
// stage, 2 bad usage or a bad file, with the file's place named), --help for every command, and
// command-line values overriding the scenario's. Runs the built mgtcal program itself.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "small_scenario.hpp"
#include "special_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mgtcal::app_test;

const std::string kSmallScenario =
    "name: cli_small\ntrials: 3\nseed: 11\n" + mgtcal::test::kSmallExperiments + R"(estimators:
  intrinsic: [paper_ls]
  inter_sensor: [kabsch]
  ins: [wahba]
)";

TEST(Cli, EveryCommandHasHelp) {
  EXPECT_EQ(run_mgtcal("--help").exit_code, 0);
  for (const char* command :
       {"field", "simulate", "run", "sweep", "validate", "merge", "calibrate", "apply", "report"}) {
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
  const Outcome run =
      run_mgtcal("run --quiet --trials 2 --seed 99 --threads 1 --out " + out.string() + " " + file.string());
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
  ASSERT_EQ(
      run_mgtcal("run --quiet --per-trial --trials 3 --seed 21 --out " + (dir / "run").string() + " " + file.string())
          .exit_code,
      0);
  const Outcome simulated =
      run_mgtcal("simulate --scenario " + file.string() + " --seed 21 --trial 2 --out " + (dir / "trial2").string());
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
  for (double x, y, z; counts >> x >> y >> z; ++k)
    csv +=
        std::to_string(0.1 * k) + ";" + std::to_string(x) + ";" + std::to_string(y) + ";+" + std::to_string(z) + "\n";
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
  const Outcome outcome =
      run_mgtcal("calibrate " + (dir / "data").string() + " --intrinsic ml --inter kabsch --ins wahba");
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
  const Outcome sweep =
      run_mgtcal("sweep --quiet --per-trial --trials 2 --seed 5 --out " + out.string() + " " + file.string());
  ASSERT_EQ(sweep.exit_code, 0) << sweep.output;
  ASSERT_TRUE(fs::exists(out / "manifest.json"));
  const std::string trials = read_text(out / "trials.csv");
  for (const std::string point : {"0", "1"}) {
    EXPECT_NE(trials.find("\n" + point + ",1,intrinsic,"), std::string::npos) << point;
    EXPECT_EQ(trials.find("\n" + point + ",2,intrinsic,"), std::string::npos) << point;  // trial 2 of 0..1: none
    EXPECT_EQ(read_json(out / "points" / ("point_00000" + point + ".json"))["trials"], 2);
  }
}

// A grid of two axes with a pipeline: `sweep` prints one line per point, and `mgtcal report`
// makes of the folder a report with bootstrap intervals (the run kept its trials), a faceted
// figure per stage (two factors) and an HTML page holding its figures.
TEST(Cli, SweepPrintsALinePerPointAndReportDrawsItsGrid) {
  const fs::path dir = fresh_dir("report_grid");
  const fs::path file = write(dir / "grid.yaml", kSmallScenario + R"(pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: kabsch, ins: wahba}
sweep:
  axes:
    - {key: fluxgates.noise_nT, values: [0.5, 2], labels: [quiet, noisy]}
    - {key: ins.yaw_noise_deg, values: [0.1, 0.5]}
)");
  const fs::path out = dir / "out";
  const Outcome sweep = run_mgtcal("sweep --quiet --per-trial --trials 6 --out " + out.string() + " " + file.string());
  ASSERT_EQ(sweep.exit_code, 0) << sweep.output;
  EXPECT_NE(sweep.output.find("One line per point"), std::string::npos) << sweep.output;
  for (const std::string labels : {"quiet / 0.1:", "quiet / 0.5:", "noisy / 0.1:", "noisy / 0.5:"}) {
    const std::size_t start = sweep.output.find("\n  " + labels);
    ASSERT_NE(start, std::string::npos) << labels << "\n" << sweep.output;
    const std::string line = sweep.output.substr(start + 1, sweep.output.find('\n', start + 1) - start - 1);
    EXPECT_NE(line.find("  paper "), std::string::npos) << line;
  }
  const fs::path report = dir / "report";
  const Outcome made = run_mgtcal("report " + out.string() + " --html --out " + report.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const std::string markdown = read_text(report / "report.md");
  EXPECT_NE(markdown.find("bootstrap percentile intervals"), std::string::npos);
  EXPECT_NE(markdown.find("## Who wins"), std::string::npos);
  EXPECT_NE(markdown.find("| quiet | 0.1 |"), std::string::npos);  // the table across points, by factor
  EXPECT_TRUE(fs::exists(report / "figures" / "sweep_intrinsic.png"));
  const std::string html = read_text(report / "report.html");
  EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src=\"figures/"), std::string::npos);  // self-contained
  EXPECT_FALSE(fs::exists(out / "report.md"));                // --out, not the run folder

  EXPECT_EQ(run_mgtcal("report " + (dir / "missing").string()).exit_code, 2);
  const Outcome not_a_run = run_mgtcal("report " + dir.string());
  EXPECT_EQ(not_a_run.exit_code, 2);
  EXPECT_NE(not_a_run.output.find("no manifest.json"), std::string::npos) << not_a_run.output;
}

// The joint pipeline's noise model follows the scenario's noise: at 5 nT of fluxgate noise a
// model left at its 0.5 nT default whitens the residuals ten times too large and fails every
// trial (NotConverged by max_rms_residual); the scenario's level lets it converge.
TEST(Cli, JointNoiseModelFollowsTheScenario) {
  const fs::path dir = fresh_dir("joint_noise");
  const std::string pipelines = R"(pipelines:
  - {label: joint, intrinsic: paper_ls, inter_sensor: kabsch, ins: wahba, joint: )";
  const fs::path follows =
      write(dir / "follows.yaml", kSmallScenario + "fluxgates: {noise_nT: 5}\n" + pipelines + "{}}\n");
  const fs::path fixed = write(
      dir / "fixed.yaml", kSmallScenario + "fluxgates: {noise_nT: 5}\n" + pipelines + "{fluxgate_noise_nT: 0.5}}\n");
  for (const auto& [file, joint_fails] : {std::pair{follows, false}, std::pair{fixed, true}}) {
    const fs::path out = dir / file.stem();
    const Outcome run = run_mgtcal("run --quiet --trials 3 --out " + out.string() + " " + file.string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const std::string failures = read_text(out / "failures.csv");
    EXPECT_EQ(failures.find(",pipeline,joint,") != std::string::npos, joint_fails) << file << "\n" << failures;
  }
}

// A run over an existing run needs --resume or --force; --force leaves none of the old files.
TEST(Cli, ForceReplacesARunWithoutLeavingItsFiles) {
  const fs::path dir = fresh_dir("force");
  const fs::path sweep = write(dir / "sweep.yaml", kSmallSweep);
  const fs::path out = dir / "out";
  ASSERT_EQ(run_mgtcal("sweep --quiet --trials 1 --out " + out.string() + " " + sweep.string()).exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "points" / "point_000001.json"));
  const Outcome forced =
      run_mgtcal("run --quiet --force --trials 1 --seed 8 --out " + out.string() + " " + sweep.string());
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

// simulate and apply replace a dataset whole, and only a dataset: a file of the user's in the
// folder stops them, and stays.
TEST(Cli, SimulateReplacesADatasetWholeAndNothingElse) {
  const fs::path dir = fresh_dir("replace_dataset");
  const fs::path data = dir / "data";
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + data.string()).exit_code, 0);
  write(data / "notes.txt", "mine\n");
  const std::string first_truth = read_text(data / "truth.json");
  const Outcome refused = run_mgtcal("simulate --seed 5 --out " + data.string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("holds notes.txt, which is not a file of its dataset"), std::string::npos)
      << refused.output;
  EXPECT_EQ(read_text(data / "notes.txt"), "mine\n");
  EXPECT_EQ(read_text(data / "truth.json"), first_truth);
  fs::remove(data / "notes.txt");
  ASSERT_EQ(run_mgtcal("simulate --seed 5 --out " + data.string()).exit_code, 0);
  EXPECT_NE(read_text(data / "truth.json"), first_truth);
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_EQ(entry.path().filename(), "data");  // no .tmp or .old
}

/// The names in a folder.
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

// simulate touches no sibling of its output, not even ones named like its temporaries, and
// `--out data/.` is the folder data, not a hidden sibling.
TEST(Cli, SimulateLeavesTheSiblingsOfItsOutput) {
  const fs::path dir = fresh_dir("siblings");
  fs::create_directories(dir / "data.old-backup");
  write(dir / "data.old-backup" / "thesis.txt", "years of work");
  fs::create_directories(dir / "data.tmp-1");
  write(dir / "data.tmp-1" / "notes.txt", "notes");
  for (const std::string out : {"data", "data", "data/."}) {
    const Outcome outcome = run_mgtcal("simulate --out " + (dir / out).string());
    ASSERT_EQ(outcome.exit_code, 0) << outcome.output;
  }
  EXPECT_EQ(entries(dir), (std::set<std::string>{"data", "data.old-backup", "data.tmp-1"}));
  EXPECT_EQ(read_text(dir / "data.old-backup" / "thesis.txt"), "years of work");
  EXPECT_EQ(read_text(dir / "data.tmp-1" / "notes.txt"), "notes");
}

// Every command that writes refuses an --out that is a FIFO, a socket or (as root, who can make
// one) a character device with the null device's numbers, all made in the test's own folder:
// exit 2 saying what it is, before any work, and the node stays as it was.
TEST(Cli, AnOutputOntoADeviceFifoOrSocketIsRefused) {
  const fs::path dir = fresh_dir("special_out");
  const fs::path scenario = write(dir / "small.yaml", kSmallScenario);
  const fs::path readings = write(dir / "readings.csv", "1,0,0\n0,1,0\n0,0,1\n");
  const fs::path calibration = write(dir / "calibration.json", "{}");
  fs::create_directories(dir / "shard");
  const std::vector<mgtcal::test::SpecialFile> nodes = mgtcal::test::make_special_files(dir);
  for (const auto& [node, type, what] : nodes) {
    for (const std::string& command :
         {"calibrate " + readings.string() + " --field-magnitude 1 --out ", std::string("simulate --out "),
          "apply " + calibration.string() + " " + readings.string() + " --out ",
          "run --quiet " + scenario.string() + " --out ", "sweep --quiet " + scenario.string() + " --out ",
          "merge " + (dir / "shard").string() + " --out "}) {
      const Outcome outcome = run_mgtcal(command + node.string());
      EXPECT_EQ(outcome.exit_code, 2) << command << node << "\n" << outcome.output;
      EXPECT_NE(outcome.output.find("--out " + node.string() + " is " + what), std::string::npos) << outcome.output;
      EXPECT_EQ(fs::symlink_status(node).type(), type) << command << node;
    }
  }
  EXPECT_EQ(entries(dir).size(), 4 + nodes.size());  // nothing was written beside them
}

// A symbolic link is written through: the dataset goes into the folder it points to and the link
// stays; a link to nothing is refused.
TEST(Cli, AnOutputIsWrittenThroughASymbolicLink) {
  const fs::path dir = fresh_dir("link_out");
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + (dir / "real").string()).exit_code, 0);
  const std::string first_truth = read_text(dir / "real" / "truth.json");
  fs::create_directory_symlink("real", dir / "data");
  const Outcome outcome = run_mgtcal("simulate --seed 5 --out " + (dir / "data").string());
  ASSERT_EQ(outcome.exit_code, 0) << outcome.output;
  EXPECT_TRUE(fs::is_symlink(dir / "data"));
  EXPECT_NE(read_text(dir / "real" / "truth.json"), first_truth);
  fs::create_symlink("nowhere", dir / "dangling");
  const Outcome dangling = run_mgtcal("simulate --out " + (dir / "dangling").string());
  EXPECT_EQ(dangling.exit_code, 2) << dangling.output;
  EXPECT_NE(dangling.output.find("is a symbolic link to nothing"), std::string::npos) << dangling.output;
  EXPECT_EQ(entries(dir), (std::set<std::string>{"real", "data", "dangling"}));
}

// Two simulates into one --out at once do not break each other: each writes its dataset whole
// or fails with a message (the folder is locked, or appeared meanwhile), and the folder holds
// one whole dataset with no temporary left beside it.
TEST(Cli, TwoSimulatesIntoOneOutputDoNotBreakEachOther) {
  const fs::path dir = fresh_dir("race");
  const fs::path logs = fresh_dir("race_logs");
  const fs::path data = dir / "data";
  for (int round = 0; round < 4; ++round) {
    std::string script;
    for (const std::string who : {"a", "b"}) {
      const std::string log = (logs / who).string();
      script += "(" + std::string(MGTCAL_EXE) + " simulate --seed " + std::to_string(round) + " --trial " +
                std::to_string(who == "a") + " --out " + data.string() + " > " + log + ".log 2>&1; echo $? > " + log +
                ".code) & ";
    }
    ASSERT_EQ(std::system((script + "wait").c_str()), 0);
    int successes = 0;
    for (const std::string who : {"a", "b"}) {
      const int code = std::stoi(read_text(logs / (who + ".code")));
      const std::string output = read_text(logs / (who + ".log"));
      if (code == 0) {
        ++successes;
      } else {
        EXPECT_EQ(code, 2) << output;
        EXPECT_NE(output.find("another process"), std::string::npos) << output;
      }
    }
    EXPECT_GE(successes, 1);
    EXPECT_EQ(run_mgtcal("calibrate " + data.string() + " --out " + (logs / "c.json").string()).exit_code, 0);
    EXPECT_EQ(entries(dir), (std::set<std::string>{"data"}));
  }
}

/// Runs `command` (a shell command) with a fresh tmpfs at `mount_point`, mounted with `options`
/// in a mount namespace of its own, so that the mount ends with it and nothing of the machine's
/// changes. False if this machine does not allow that (not root, no unshare).
bool run_with_tmpfs(const fs::path& mount_point, const std::string& options, const std::string& command,
                    Outcome* outcome) {
  if (std::system("unshare -m true > /dev/null 2>&1") != 0) return false;
  const std::string script = "mount -t tmpfs -o " + options + " tmpfs " + mount_point.string() + " && " + command;
  std::string quoted;
  for (char c : script) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string line = "unshare -m sh -c '" + quoted + "' 2>&1";
  *outcome = Outcome{};
  FILE* pipe = ::popen(line.c_str(), "r");
  if (pipe == nullptr) return false;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) outcome->output += buffer.data();
  const int status = ::pclose(pipe);
  outcome->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return true;
}

// A full disk (a small tmpfs, filled first) and a read-only folder: exit 1 with the system's
// reason, and nothing left behind.
TEST(Cli, AFullDiskOrAReadOnlyFolderGivesExitOneAndTheReason) {
  const fs::path dir = fresh_dir("full");
  const fs::path disk = dir / "disk";
  fs::create_directories(disk);
  const std::string exe = MGTCAL_EXE;
  const std::string fill = "dd if=/dev/zero of=" + (disk / "fill").string() + " bs=4096 > /dev/null 2>&1; ";
  // What the disk holds after the command: only the filler.
  const std::string after = "; code=$?; echo left:; ls -A " + disk.string() + "; exit $code";
  const auto left = [](const Outcome& o) { return o.output.substr(o.output.rfind("left:\n") + 6); };
  Outcome full;
  if (!run_with_tmpfs(disk, "size=64k", fill + exe + " simulate --out " + (disk / "data").string() + after, &full)) {
    GTEST_SKIP() << "needs a mount namespace (unshare -m, as root) for a tmpfs of its own";
  }
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_NE(full.output.find("No space left on device"), std::string::npos) << full.output;
  EXPECT_EQ(left(full), "fill\n") << full.output;
  Outcome calibrate;
  ASSERT_EQ(run_mgtcal("simulate --out " + (dir / "ds").string()).exit_code, 0);
  ASSERT_TRUE(run_with_tmpfs(
      disk, "size=64k",
      fill + exe + " calibrate " + (dir / "ds").string() + " --out " + (disk / "c.json").string() + after, &calibrate));
  EXPECT_EQ(calibrate.exit_code, 1) << calibrate.output;
  EXPECT_NE(calibrate.output.find("No space left on device"), std::string::npos) << calibrate.output;
  EXPECT_EQ(left(calibrate), "fill\n") << calibrate.output;
  Outcome read_only;
  ASSERT_TRUE(run_with_tmpfs(
      disk, "ro", exe + " calibrate " + (dir / "ds").string() + " --out " + (disk / "c.json").string() + after,
      &read_only));
  EXPECT_EQ(read_only.exit_code, 1) << read_only.output;
  EXPECT_NE(read_only.output.find("Read-only file system"), std::string::npos) << read_only.output;
  EXPECT_EQ(left(read_only), "") << read_only.output;
  EXPECT_TRUE(fs::is_empty(disk));  // the mounts ended with their namespaces
}

TEST(Cli, CalibrateJointReportsTheJointSolveAndNeedsADatasetFolder) {
  const fs::path dir = fresh_dir("joint");
  ASSERT_EQ(run_mgtcal("simulate --seed 4 --out " + (dir / "data").string()).exit_code, 0);
  const Outcome outcome =
      run_mgtcal("calibrate " + (dir / "data").string() + " --intrinsic ml --inter kabsch --ins wahba --joint");
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output.substr(0, 600);
  const nlohmann::json calibration = nlohmann::json::parse(outcome.output.substr(outcome.output.find('{')));
  EXPECT_EQ(calibration["stages"]["joint"]["solve"]["status"], "Converged") << outcome.output.substr(0, 600);
  const Outcome bad =
      run_mgtcal("calibrate " + (dir / "data").string() + " --joint --joint-options '{\"linear_solver\": \"qr\"}'");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("linear_solver"), std::string::npos) << bad.output;
}

}  // namespace
