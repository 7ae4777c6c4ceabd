// The catalogue of bad inputs: every input that once crashed, hung, exhausted memory, wrapped a
// number or was silently accepted, each with the exit code and the words of the message that a
// user must get. One test per entry, running the built program, so a regression names itself.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "core/dataset_io.hpp"
#include "small_scenario.hpp"

namespace {

using namespace mgtcal::app_test;
using mgtcal::test::kSmallExperiments;

struct BadInput {
  std::string name;                          ///< the test's name
  std::map<std::string, std::string> files;  ///< written into the case's folder first
  std::vector<std::string> setup;            ///< mgtcal commands that must succeed first
  std::string command;                       ///< "{d}" is the case's folder
  int exit_code;
  std::vector<std::string> fragments;              ///< each must appear in the output
  std::map<std::string, std::string> damage = {};  ///< written after the setup, over what it made
  std::string kept = {};                           ///< a file of `files` that the command must leave alone
};

const std::string kSmall = "name: small\ntrials: 2\nseed: 5\n" + kSmallExperiments +
                           "estimators: {intrinsic: [paper_ls], inter_sensor: [kabsch], ins: [wahba]}\n";
const std::string kSmallSweep = kSmall + "sweep: {axes: [{key: fluxgates.noise_nT, values: [0.5, 2]}]}\n";
const std::string kIdentity = "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]";
const std::string kOneSensorYaml =
    "format: mgtcal-dataset\nversion: 1\nsensor_positions_array_m:\n  - [0, 0, 0]\n"
    "experiments:\n  - {name: intrinsic, kind: intrinsic}\n";
// No ins_*_deg columns: the INS attitude is unknown (NaN).
const std::string kNoAttitudeCsv = "s1_x_nT,s1_y_nT,s1_z_nT\n100,200,300\n-100,50,300\n";
const std::string kOneSensorCalibration = "{\"sensors\": [{\"Q\": " + kIdentity +
                                          ", \"h\": [0, 0, 0], \"R_inter\": " + kIdentity +
                                          "}], \"R_ins\": " + kIdentity;

/// A truth.json for the four sensors of `mgtcal simulate`, with the given background field.
std::string truth_json(const std::string& B_nav_background_nT) {
  std::string errors, sensors;
  for (int v = 0; v < 4; ++v) {
    errors += std::string(v ? ", " : "") +
              "{\"alpha_deg\": 0, \"beta_deg\": 0, \"gamma_deg\": 0, \"scale\": [1, 1, 1], \"offset_nT\": [0, 0, 0]}";
    sensors +=
        std::string(v ? ", " : "") + "{\"Q\": " + kIdentity + ", \"h\": [0, 0, 0], \"R_inter\": " + kIdentity + "}";
  }
  return "{\"intrinsic_errors\": [" + errors + "], \"calibration\": {\"sensors\": [" + sensors +
         "], \"R_ins\": " + kIdentity + "}, \"B_nav_background_nT\": " + B_nav_background_nT +
         ", \"description\": \"damaged\"}";
}

// Two shards of kSmall's two trials, a unit of one trial each.
const std::vector<std::string> kTwoShards = {"run --quiet --shard 0/2 --unit-trials 1 {d}/s.yaml --out {d}/a",
                                             "run --quiet --shard 1/2 --unit-trials 1 {d}/s.yaml --out {d}/b"};
const std::string kFirstUnit = "point_000000.trials_0000000000.unit";
/// A unit's magic and byte-order mark, then bytes that do not fit its checksum.
const std::string kDamagedUnit = std::string("MGTUNIT2") + std::string("\x04\x03\x02\x01") + std::string(200, 'x');

/// A one-sensor calibration (kOneSensorCalibration) with the given keys (Q, h, R_inter, R_ins) set.
std::string calibration_with(const std::map<std::string, std::string>& values) {
  nlohmann::json c = nlohmann::json::parse(kOneSensorCalibration + "}");
  for (const auto& [key, value] : values)
    (key == "R_ins" ? c[key] : c["sensors"][0][key]) = nlohmann::json::parse(value);
  return c.dump();
}

/// kOneSensorCalibration without `key` (R_inter or R_ins).
std::string calibration_without(const std::string& key) {
  nlohmann::json c = nlohmann::json::parse(kOneSensorCalibration + "}");
  (key == "R_ins" ? c : c["sensors"][0]).erase(key);
  return c.dump();
}

std::string not_run_stage(const std::string& stage) { return "\"" + stage + "\": {\"status\": \"NotRun\"}"; }

/// The files of a case applying the calibration `c.json` to a one-sensor dataset `ds`.
std::map<std::string, std::string> one_sensor_apply(const std::string& calibration) {
  return {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}, {"c.json", calibration}};
}

/// `text` with each line ending in a lone CR, as old Mac editors and some loggers write.
std::string cr_only(std::string text) {
  std::replace(text.begin(), text.end(), '\n', '\r');
  return text;
}

/// `text` with each line ending in CR LF.
std::string crlf(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
  return out;
}

std::string nested_lists(int depth) { return "trials: " + std::string(depth, '[') + std::string(depth, ']') + "\n"; }

std::string alias_bomb() {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string p = "*a" + std::to_string(i - 1);
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + p + ", " + p + ", " + p + ", " + p + "]\n";
  }
  return "description: bomb\n" + text + "estimators: {intrinsic: [{name: paper_ls, options: {x: *a8}}]}\n";
}

/// An intrinsic experiment listing `n` attitudes: 4 n + 6 values in the file.
std::string many_attitudes(int n) {
  std::string list;
  for (int i = 0; i < n; ++i) list += (i ? ", " : "") + std::string("[0, 0, ") + std::to_string(i % 360) + "]";
  return "experiments: {intrinsic: {poses: {attitudes_deg: [" + list + "]}}}\n";
}

std::vector<BadInput> catalogue() {
  const std::string v = "validate {d}/s.yaml";
  const std::string sensor = "{\"Q\": " + kIdentity + ", \"h\": [0, 0, 0], \"R_inter\": " + kIdentity + "}";
  return {
      // Scenario files: structure.
      {"AliasCycle",
       {{"s.yaml", "estimators: {intrinsic: [{name: paper_ls, options: &o {a: [*o]}}]}\n"}},
       {},
       v,
       2,
       {"s.yaml:1:", "aliases"}},
      {"AliasBomb", {{"s.yaml", alias_bomb()}}, {}, v, 2, {"s.yaml:", "aliases"}},
      {"DeepNesting", {{"s.yaml", nested_lists(200)}}, {}, v, 2, {"s.yaml:1:", "nested more than 32"}},
      {"HugeFile", {{"s.yaml", "description: \"" + std::string(1100000, 'x') + "\"\n"}}, {}, v, 2, {"larger than"}},
      // Counts that size work or memory.
      {"RangeCountHuge",
       {{"s.yaml", "sweep: {axes: [{key: fluxgates.noise_nT, range: {from: 0.1, to: 10, count: 1000000000}}]}\n"}},
       {},
       v,
       2,
       {"s.yaml:1:", "sweep.axes.0.range.count", "must be in [1, 10000]"}},
      {"RangeStepTiny",
       {{"s.yaml", "sweep: {axes: [{key: fluxgates.noise_nT, range: {from: 0, to: 1, step: 1e-9}}]}\n"}},
       {},
       v,
       2,
       {"range.step", "more than 10000 values"}},
      {"GridTooLarge",
       {{"s.yaml",
         "sweep: {axes: [{key: fluxgates.noise_nT, range: {from: 1, to: 2, count: 200}},\n"
         "  {key: ins.roll_noise_deg, range: {from: 0.1, to: 1, count: 200}}]}\n"}},
       {},
       v,
       2,
       {"s.yaml:2:", "sweep.axes.1", "more than 10000 sweep points"}},
      // A point reads again the sections it changes: the experiments' 12,006 values here.
      {"SweepTimesSectionTooLarge",
       {{"s.yaml", many_attitudes(3000) + "sweep: {axes: [{key: experiments.intrinsic.seconds_per_pose, "
                                          "range: {from: 1, to: 1000, count: 1000}}]}\n"}},
       {},
       v,
       2,
       {"s.yaml:2:", "sweep", "at each of 1000 points, more than the limit of 5000000 values"}},
      // ... and only those: the same sweep of the trials reads one value a point.
      {"SweepOfASmallSectionInALargeFile",
       {{"s.yaml", many_attitudes(3000) + "sweep: {axes: [{key: trials, range: {from: 1, to: 1000, step: 1}}]}\n"}},
       {},
       v,
       0,
       {"1000 sweep point(s)"}},
      // Inputs that are not regular files, or too large: refused before they are read.
      {"ScenarioIsAFolder",
       {{"sdir/s.yaml", kSmall}},
       {},
       "validate {d}/sdir",
       2,
       {"{d}/sdir", "is a folder, not a file"}},
      {"SimulateScenarioIsAFolder",
       {{"sdir/s.yaml", kSmall}},
       {},
       "simulate --scenario {d}/sdir --out {d}/o",
       2,
       {"{d}/sdir", "is a folder, not a file"}},
      {"ScenarioIsADevice", {}, {}, "validate /dev/zero", 2, {"/dev/zero", "not a regular file"}},
      // A read that the system fails is its failure, not the file's: exit 1 with its reason. Reading
      // /proc/self/mem at offset 0, which no process maps, fails with EIO.
      {"ScenarioReadError", {}, {}, "validate /proc/self/mem", 1, {"cannot read /proc/self/mem: Input/output error"}},
      {"RunScenarioReadError",
       {},
       {},
       "run --quiet /proc/self/mem --out {d}/o",
       1,
       {"cannot read /proc/self/mem: Input/output error"}},
      {"SimulateScenarioReadError",
       {},
       {},
       "simulate --scenario /proc/self/mem --out {d}/o",
       1,
       {"cannot read /proc/self/mem: Input/output error"}},
      // Old Mac line ends (a lone CR) and CR LF read as LF: the error is on the line it is on.
      {"ScenarioCrOnlyLineNumbers",
       {{"s.yaml", cr_only(kSmall + "trails: 3\n")}},
       {},
       v,
       2,
       {"s.yaml:" + std::to_string(std::count(kSmall.begin(), kSmall.end(), '\n') + 1) + ":1", "trails",
        "unknown key"}},
      {"ScenarioCrLfLineNumbers",
       {{"s.yaml", crlf(kSmall + "trails: 3\n")}},
       {},
       v,
       2,
       {"s.yaml:" + std::to_string(std::count(kSmall.begin(), kSmall.end(), '\n') + 1) + ":1", "trails",
        "unknown key"}},
      {"ScenarioCrOnlyRuns", {{"s.yaml", cr_only(kSmall)}}, {}, "run --quiet {d}/s.yaml --out {d}/o", 0, {}},
      {"PlainTableIsADevice",
       {},
       {},
       "calibrate /dev/zero --field-magnitude 50000",
       2,
       {"/dev/zero", "not a regular file"}},
      {"CalibrationIsADevice",
       {{"r.csv", "1,2,3\n"}},
       {},
       "apply /dev/zero {d}/r.csv --out {d}/o.csv",
       2,
       {"/dev/zero", "not a regular file"}},
      {"DatasetTableIsAFolder",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv/x", "1"}},
       {},
       "calibrate {d}/ds",
       2,
       {"intrinsic.csv", "is a folder, not a file"}},
      {"PlainTableLongLine",
       {{"r.csv", "1,2,3\n" + std::string(100000, '7') + "\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 50000",
       2,
       {"r.csv", "line 2 is longer than the limit of 65536 bytes"}},
      // A long bad cell is quoted in part, with its length.
      {"PlainTableLongCellQuoted",
       {{"r.csv", "1,2,3\n1,2," + std::string(60000, 'x') + "\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 50000",
       2,
       {"r.csv:2", "'" + std::string(60, 'x') + "... (60000 bytes)'"}},
      {"RandomPosesHuge",
       {{"s.yaml", "experiments: {intrinsic: {poses: {random: 1e9}}}\n"}},
       {},
       v,
       2,
       {"s.yaml:1:", "experiments.intrinsic.poses.random", "must be in [1, 100000]"}},
      {"RandomPosesFraction",
       {{"s.yaml", "experiments: {intrinsic: {poses: {random: 2.5}}}\n"}},
       {},
       v,
       2,
       {"poses.random", "whole number"}},
      {"RunRandomPosesHuge",
       {{"s.yaml", "experiments: {intrinsic: {poses: {random: 1e9}}}\n"}},
       {},
       "run --quiet {d}/s.yaml --out {d}/o",
       2,
       {"poses.random", "must be in [1, 100000]"}},
      {"StepTooFine",
       {{"s.yaml", "experiments: {intrinsic: {poses: {step_deg: 1e-6}}}\n"}},
       {},
       v,
       2,
       {"experiments.intrinsic.poses", "poses; at most 100000"}},
      {"TrialsWrapAround", {{"s.yaml", "trials: 4294967296\n"}}, {}, v, 2, {"s.yaml:1:", "trials", "too large"}},
      {"TrialsOverLimit", {{"s.yaml", "trials: 20000000\n"}}, {}, v, 2, {"trials", "must be in [1, 1e+07]"}},
      {"SeedWrapAround", {{"s.yaml", "seed: 4294967296\n"}}, {}, v, 2, {"seed", "must be in [0, 4294967295]"}},
      {"TooManySensors",
       {{"s.yaml", "array: {positions_m: [" +
                       [] {
                         std::string p;
                         for (int i = 0; i < 65; ++i)
                           p += (i ? ", " : "") + std::string("[") + std::to_string(i) + ", 0, 0]";
                         return p;
                       }() +
                       "]}\n"}},
       {},
       v,
       2,
       {"array.positions_m", "at most 64"}},
      {"PerTrialOverLimit",
       {{"s.yaml", "trials: 2000000\noutputs: {per_trial_csv: true}\n"}},
       {},
       v,
       2,
       {"s.yaml:2:", "outputs", "per-trial output"}},
      {"PerTrialOverLimitFromCommandLine",
       {{"s.yaml", kSmall}},
       {},
       "run --quiet --per-trial --trials 2000000 {d}/s.yaml --out {d}/o",
       2,
       {"per-trial output"}},
      // Physically absurd values.
      {"ZeroField", {{"s.yaml", "field: {B_nav_nT: [0, 0, 0]}\n"}}, {}, v, 2, {"field.B_nav_nT", "magnitude"}},
      {"HugeField", {{"s.yaml", "field: {B_nav_nT: [1e300, 0, 0]}\n"}}, {}, v, 2, {"field.B_nav_nT", "magnitude"}},
      {"HugeDuration",
       {{"s.yaml", "experiments: {intrinsic: {seconds_per_pose: 1e300}}\n"}},
       {},
       v,
       2,
       {"experiments.intrinsic.seconds_per_pose", "must be in"}},
      {"HugeGap", {{"s.yaml", "seconds_between_experiments: 1e300\n"}}, {}, v, 2, {"seconds_between_experiments"}},
      {"HugeMoment",
       {{"s.yaml", "anomalies: [{position_nav_m: [30, 0, 0], moment_nav_Am2: [1e300, 0, 0]}]\n"}},
       {},
       v,
       2,
       {"anomalies.0.moment_nav_Am2.0", "must be in"}},
      {"HugeNoise", {{"s.yaml", "fluxgates: {noise_nT: 1e300}\n"}}, {}, v, 2, {"fluxgates.noise_nT", "must be in"}},
      {"HugePosition",
       {{"s.yaml", "scalar: {position_nav_m: [1e300, 0, 0]}\n"}},
       {},
       v,
       2,
       {"scalar.position_nav_m.0", "must be in"}},
      {"OptionWrapAround",
       {{"s.yaml", "estimators: {inter_sensor: [{name: paper_lm, options: {max_iterations: 4294967296}}]}\n"}},
       {},
       v,
       2,
       {"s.yaml:1:", "estimators.inter_sensor.0", "max_iterations is out of range"}},
      {"NameEscapesRuns", {{"s.yaml", "name: ../../tmp/x\n"}}, {}, v, 2, {"s.yaml:1:", "name", "plain folder name"}},
      // Output folders.
      {"OutHoldsOtherFiles",
       {{"s.yaml", kSmall}, {"o/mine.txt", "keep me"}},
       {},
       "run --quiet {d}/s.yaml --out {d}/o",
       2,
       {"is not empty", "--force"},
       {},
       "o/mine.txt"},
      {"OutHoldsAnotherRun",
       {{"s.yaml", kSmall}},
       {"run --quiet {d}/s.yaml --out {d}/o"},
       "run --quiet --seed 9 {d}/s.yaml --out {d}/o",
       2,
       {"is not empty", "--resume"}},
      {"ForceOverNonRun",
       {{"s.yaml", kSmall}, {"o/mine.txt", "keep me"}},
       {},
       "run --quiet --force {d}/s.yaml --out {d}/o",
       2,
       {"not an mgtcal run"},
       {},
       "o/mine.txt"},
      {"ResumeCorruptRunFile",
       {{"s.yaml", kSmallSweep}, {"o/run.json", "{\"program\": \"mgt"}},
       {},
       "sweep --quiet --resume {d}/s.yaml --out {d}/o",
       2,
       {"o/run.json", "not a JSON object"}},
      {"MergeCorruptManifest",
       {{"s.yaml", kSmall}},
       {"run --quiet {d}/s.yaml --out {d}/a"},
       "merge {d}/a --out {d}/m",
       2,
       {"a/manifest.json is not a JSON object"},
       {{"a/manifest.json", "[1, 2"}}},
      {"MergeCorruptMarker",
       {{"s.yaml", kSmall}},
       {"run --quiet {d}/s.yaml --out {d}/a"},
       "merge {d}/a --out {d}/m",
       2,
       {"point_000000.json is not a JSON object"},
       {{"a/points/point_000000.json", "{\"point\": 0, \"tri"}}},
      // Units of shards: whatever is not exactly the run's own refused, naming the file.
      {"MergeDamagedUnit",
       {{"s.yaml", kSmall}},
       kTwoShards,
       "merge {d}/a {d}/b --out {d}/m",
       2,
       {"{d}/a/units/" + kFirstUnit + ": a damaged unit (its checksum does not match its bytes)"},
       {{"a/units/" + kFirstUnit, kDamagedUnit}}},
      {"MergeUnitOfOldFormat",
       {{"s.yaml", kSmall}},
       kTwoShards,
       "merge {d}/a {d}/b --out {d}/m",
       2,
       {"{d}/b/units/point_000000.trials_0000000001.unit: a unit of another format (MGTUNIT1"},
       {{"b/units/point_000000.trials_0000000001.unit", "MGTUNIT1" + std::string(200, '\0')}}},
      {"MergeNotAUnit",
       {{"s.yaml", kSmall}},
       kTwoShards,
       "merge {d}/a {d}/b --out {d}/m",
       2,
       {"{d}/a/units/" + kFirstUnit + ": not an mgtcal unit"},
       {{"a/units/" + kFirstUnit, "point,trial\n0,0\n"}}},
      {"MergeEditedScenarioCopy",
       {{"s.yaml", kSmall}},
       kTwoShards,
       "merge {d}/a {d}/b --out {d}/m",
       2,
       {"{d}/a/scenario.yaml is not the scenario of its run"},
       {{"a/scenario.yaml", "name: small\ntrials: 2\nseed: 6\n" + kSmallExperiments}}},
      {"ShardResumeDamagedUnit",
       {{"s.yaml", kSmall}},
       kTwoShards,
       "run --quiet --resume --shard 0/2 --unit-trials 1 {d}/s.yaml --out {d}/a",
       2,
       {"{d}/a/units/" + kFirstUnit + ": a damaged unit"},
       {{"a/units/" + kFirstUnit, kDamagedUnit}}},
      // 10^6 trials of about 1 kB or more in one unit: over 256 MiB, refused at its first trial.
      {"UnitTooLarge",
       {{"s.yaml", kSmall}},
       {},
       "run --quiet --trials 2000000 --unit-trials 1000000 --shard 0/2 {d}/s.yaml --out {d}/o",
       2,
       {"a unit of 1000000 trials of this scenario would take", "more than the limit of 256 MiB a unit",
        "use --unit-trials "}},
      // An output equal to an input (compared resolved: "{d}/./a" is "{d}/a"), or a folder holding one.
      {"MergeIntoShard",
       {{"s.yaml", kSmall}},
       {"run --quiet {d}/s.yaml --out {d}/a"},
       "merge {d}/a --out {d}/./a",
       2,
       {"merge: --out " + std::string("{d}/./a"), "is the shard folder {d}/a"}},
      {"MergeOutHoldsShard",
       {{"s.yaml", kSmall}},
       {"run --quiet {d}/s.yaml --out {d}/m/a"},
       "merge {d}/m/a --force --out {d}/m",
       2,
       {"--out {d}/m holds the shard folder {d}/m/a"}},
      {"RunOutIsScenario",
       {{"s.yaml", kSmall}},
       {},
       "run --quiet {d}/s.yaml --out {d}/s.yaml",
       2,
       {"run: --out {d}/s.yaml is the scenario file {d}/s.yaml"},
       {},
       "s.yaml"},
      {"SweepForceOutHoldsScenario",
       {{"s.yaml", kSmallSweep}},
       {"sweep --quiet {d}/s.yaml --out {d}/o"},
       "sweep --quiet --force {d}/o/scenario.yaml --out {d}/o/",
       2,
       {"sweep: --out {d}/o/ holds the scenario file {d}/o/scenario.yaml"}},
      {"SweepResumeFromItsOwnCopy",
       {{"s.yaml", kSmallSweep}},
       {"sweep --quiet {d}/s.yaml --out {d}/o"},
       "sweep --quiet --resume {d}/o/scenario.yaml --out {d}/o",
       0,
       {"0 point(s) run, 2 resumed"}},
      {"SimulateOutIsScenario",
       {{"s.yaml", kSmall}},
       {},
       "simulate --scenario {d}/s.yaml --out {d}/s.yaml",
       2,
       {"simulate: --out {d}/s.yaml is the scenario file {d}/s.yaml"},
       {},
       "s.yaml"},
      {"SimulateOutHoldsScenario",
       {{"s.yaml", kSmall}},
       {"simulate --out {d}/ds"},
       "simulate --scenario {d}/ds/s.yaml --out {d}/ds",
       2,
       {"--out {d}/ds holds the scenario file {d}/ds/s.yaml"},
       {{"ds/s.yaml", kSmall}}},
      {"CalibrateOutIsInputFile",
       {{"r.csv", "1,2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 5e4 --out {d}/r.csv",
       2,
       {"calibrate: --out {d}/r.csv is the input file {d}/r.csv"},
       {},
       "r.csv"},
      {"CalibrateOutIsInputDataset",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds --out {d}/ds/",
       2,
       {"--out {d}/ds/ is the input dataset {d}/ds"}},
      {"CalibrateOutIsDatasetFile",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds --out {d}/ds/intrinsic.csv",
       2,
       {"--out {d}/ds/intrinsic.csv is the input dataset file {d}/ds/intrinsic.csv"},
       {},
       "ds/intrinsic.csv"},
      {"CalibrateOutIsDatasetHeader",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds --out {d}/ds/dataset.yaml",
       2,
       {"is the input dataset file {d}/ds/dataset.yaml"},
       {},
       "ds/dataset.yaml"},
      {"CalibrateOutHoldsInput",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds --out {d}",
       2,
       {"--out {d} holds the input dataset {d}/ds"}},
      // Command-line numbers.
      {"ThreadsNegative", {{"s.yaml", kSmall}}, {}, "run --threads -1 {d}/s.yaml --out {d}/o", 2, {"--threads"}},
      {"ThreadsOverflow",
       {{"s.yaml", kSmall}},
       {},
       "run --threads 99999999999 {d}/s.yaml --out {d}/o",
       2,
       {"--threads"}},
      {"TrialsZero", {{"s.yaml", kSmall}}, {}, "run --trials 0 {d}/s.yaml --out {d}/o", 2, {"--trials"}},
      {"TrialsOverflow", {{"s.yaml", kSmall}}, {}, "run --trials 4294967297 {d}/s.yaml --out {d}/o", 2, {"--trials"}},
      {"SeedNegative", {{"s.yaml", kSmall}}, {}, "run --seed -1 {d}/s.yaml --out {d}/o", 2, {"--seed"}},
      {"SeedOverflow", {{"s.yaml", kSmall}}, {}, "run --seed 4294967296 {d}/s.yaml --out {d}/o", 2, {"--seed"}},
      {"ShardOutOfRange", {{"s.yaml", kSmall}}, {}, "sweep --shard 3/2 {d}/s.yaml --out {d}/o", 2, {"--shard"}},
      {"ShardOverflow",
       {{"s.yaml", kSmall}},
       {},
       "sweep --shard 1/99999999999999999999 {d}/s.yaml --out {d}/o",
       2,
       {"--shard"}},
      {"ShardNegative", {{"s.yaml", kSmall}}, {}, "sweep --shard -1/2 {d}/s.yaml --out {d}/o", 2, {"--shard"}},
      {"SimulateTrialNegative", {}, {}, "simulate --trial -1 --out {d}/x", 2, {"--trial"}},
      {"SimulateTrialOverflow", {}, {}, "simulate --trial 18446744073709551616 --out {d}/x", 2, {"--trial"}},
      {"TrialsInHex", {{"s.yaml", kSmall}}, {}, "run --trials 0x10 {d}/s.yaml --out {d}/o", 2, {"--trials"}},
      {"ApplySensorNegative",
       {{"r.csv", "1,2,3\n"}, {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/r.csv --sensor -1 --out {d}/o.csv",
       2,
       {"--sensor"}},
      {"SimulatePointNegative", {}, {}, "simulate --point -1 --out {d}/x", 2, {"--point"}},
      {"LatitudeOutOfRange", {}, {}, "field --lat 91 --lon 0 --height 0 --date 2025.5", 2, {"--lat"}},
      {"LatitudeNaN", {}, {}, "field --lat nan --lon 0 --height 0 --date 2025.5", 2, {"--lat"}},
      {"LongitudeOutOfRange", {}, {}, "field --lat 0 --lon 400 --height 0 --date 2025.5", 2, {"--lon"}},
      {"HeightHuge", {}, {}, "field --lat 0 --lon 0 --height 1e300 --date 2025.5", 2, {"--height"}},
      {"DateHuge", {}, {}, "field --lat 0 --lon 0 --height 0 --date 1e300", 2, {"field:"}},
      {"DateNoSuchDay", {}, {}, "field --lat 0 --lon 0 --height 0 --date 2025-02-30", 2, {"day 30"}},
      {"FieldMagnitudeZero",
       {{"r.csv", "1,2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 0",
       2,
       {"--field-magnitude"}},
      {"FieldMagnitudeNegative",
       {{"r.csv", "1,2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude -5e4",
       2,
       {"--field-magnitude"}},
      {"FieldMagnitudeNaN",
       {{"r.csv", "1,2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude nan",
       2,
       {"--field-magnitude"}},
      {"FieldMagnitudeInfinite",
       {{"r.csv", "1,2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude inf",
       2,
       {"--field-magnitude"}},
      // Datasets and calibrations.
      {"DatasetDuplicateKey",
       {{"ds/dataset.yaml", kOneSensorYaml + "version: 1\n"}, {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds",
       2,
       {"dataset.yaml:7", "duplicate key 'version'"}},
      {"DatasetDuplicatePositions",
       {{"ds/dataset.yaml",
         "format: mgtcal-dataset\nversion: 1\nsensor_positions_array_m:\n  - [0, 0, 0]\n  - [0, 0, 0]\n"
         "experiments:\n  - {name: intrinsic, kind: intrinsic}\n"},
        {"ds/intrinsic.csv", "s1_x_nT,s1_y_nT,s1_z_nT,s2_x_nT,s2_y_nT,s2_z_nT\n1,2,3,4,5,6\n"}},
       {},
       "calibrate {d}/ds",
       2,
       {"dataset.yaml:5", "sensors 1 and 2 are at the same position"}},
      {"TruthOutOfRange",
       {},
       {"simulate --out {d}/ds"},
       "calibrate {d}/ds --out {d}/c.json",
       2,
       {"truth.json: bad JSON", "number overflow"},
       {{"ds/truth.json", truth_json("[1e400, 0, 0]")}}},
      {"ApplyNavWithoutAttitude",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --frame nav --out {d}/o",
       2,
       {"--frame nav", "'intrinsic' sample 1"}},
      {"ApplyFailedStage",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + ", \"stages\": {\"ins\": {\"solve\": {\"status\": \"NotConverged\"}}}}"}},
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json", "stage ins is not usable", "stages.ins.solve (NotConverged)", "--accept-identity"}},
      {"ApplyFailedStageAccepted",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + ", \"stages\": {\"ins\": {\"solve\": {\"status\": \"NotConverged\"}}}}"}},
       {},
       "apply {d}/c.json {d}/ds --accept-identity --out {d}/o",
       0,
       {"stage ins", "using the identity"}},
      {"ApplyNullStage",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", "{\"sensors\": [{\"Q\": [[null, 0, 0], [0, 1, 0], [0, 0, 1]], \"h\": [0, 0, 0], \"R_inter\": " +
                       kIdentity + "}], \"R_ins\": " + kIdentity + "}"}},
       {},
       "apply {d}/c.json {d}/ds --frame array --out {d}/o",
       2,
       {"stage intrinsic is not usable", "null"}},
      {"ApplySensorCount",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", "{\"sensors\": [" + sensor + ", " + sensor + "], \"R_ins\": " + kIdentity + "}"}},
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"calibration has 2 sensors, the dataset 1"}},
      {"ApplyOutIsInput",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --out {d}/ds/.",
       2,
       {"apply: --out {d}/ds/. is the input dataset {d}/ds"}},
      {"ApplyOutHoldsInput",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --out {d}",
       2,
       {"--out {d} holds the input dataset {d}/ds"}},
      {"ApplyOutIsInputFile",
       {{"r.csv", "1,2,3\n"}, {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/r.csv --out {d}/r.csv",
       2,
       {"apply: --out {d}/r.csv is the input file {d}/r.csv"},
       {},
       "r.csv"},
      {"ApplyOutIsCalibration",
       {{"r.csv", "1,2,3\n"}, {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/r.csv --out {d}/c.json",
       2,
       {"apply: --out {d}/c.json is the calibration file {d}/c.json"},
       {},
       "c.json"},
      {"ApplyCorruptCalibration",
       {{"ds/dataset.yaml", kOneSensorYaml}, {"ds/intrinsic.csv", kNoAttitudeCsv}, {"c.json", "{\"sensors\": [{\"Q\""}},
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: bad JSON", "(not a calibration)"}},
      {"ApplyCalibrationOutOfRange",
       {{"ds/dataset.yaml", kOneSensorYaml},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"c.json", "{\"sensors\": [{\"Q\": " + kIdentity + ", \"h\": [1e400, 0, 0]}]}"}},
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: bad JSON", "number overflow"}},
      // Calibrations that are no calibration of a sensor, and their readings.
      {"ApplyHugeQ",
       one_sensor_apply(calibration_with({{"Q", "[[1e307, 0, 0], [0, 1e307, 0], [0, 0, 1e307]]"}})),
       {},
       "apply {d}/c.json {d}/ds --frame array --out {d}/o",
       2,
       {"experiment 'intrinsic' sample 1", "sensor 1's corrected reading is not finite", "sensors[0].Q",
        "sensors[0].h"},
       {},
       "c.json"},
      {"ApplyHugeOffsetPlain",
       {{"r.csv", "1,2,3\n"},
        {"c.json", calibration_with({{"Q", "[[1, 1, 0], [0, 1, 0], [0, 0, 1]]"}, {"h", "[1.7e308, 1.7e308, 0]"}})}},
       {},
       "apply {d}/c.json {d}/r.csv --frame array --out {d}/o.csv",
       2,
       {"reading 1", "sensors[0].h"}},
      {"ApplySingularQ",
       one_sensor_apply(calibration_with({{"Q", "[[1, 0, 0], [0, 1, 0], [0, 0, 0]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: sensors[0].Q is singular or nearly so", "condition number"}},
      {"ApplyIllConditionedQ",
       one_sensor_apply(calibration_with({{"Q", "[[1, 0, 0], [0, 1, 0], [0, 0, 1e-9]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"sensors[0].Q is singular or nearly so", "condition number 1e+09"}},
      {"ApplyInterNotRotation",
       one_sensor_apply(calibration_with({{"R_inter", "[[2, 0, 0], [0, 2, 0], [0, 0, 2]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: sensors[0].R_inter is not a rotation", "7 significant digits"}},
      {"ApplyInsReflection",
       one_sensor_apply(calibration_with({{"R_ins", "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: R_ins is a reflection"}},
      {"ApplyInsRotationTo7Digits",
       one_sensor_apply(calibration_with({{"R_ins", "[[0.8660254, -0.5, 0], [0.5, 0.8660254, 0], [0, 0, 1]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       0,
       {}},
      {"ApplyInsRotationTo4Digits",
       one_sensor_apply(calibration_with({{"R_ins", "[[0.8660, -0.5, 0], [0.5, 0.8660, 0], [0, 0, 1]]"}})),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"R_ins is not a rotation"}},
      {"ApplyMissingInsRotation",
       one_sensor_apply(calibration_without("R_ins")),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: missing R_ins", "\"stages\": {\"ins\": {\"status\": \"NotRun\"}}"}},
      {"ApplyMissingInterRotation",
       one_sensor_apply(calibration_without("R_inter")),
       {},
       "apply {d}/c.json {d}/ds --accept-identity --out {d}/o",
       2,
       {"c.json: missing sensors[0].R_inter"}},
      {"ApplyStagesNotRun",
       one_sensor_apply("{\"sensors\": [{\"Q\": " + kIdentity + ", \"h\": [1, 2, 3]}], \"stages\": {" +
                        not_run_stage("inter_sensor") + ", " + not_run_stage("ins") + "}}"),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       0,
       {"stage inter_sensor was not run", "stage ins was not run", "using the identity"}},
      {"ApplyNotRunButGiven",
       one_sensor_apply(kOneSensorCalibration + ", \"stages\": {" + not_run_stage("ins") + "}}"),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: R_ins is given, but stages.ins.status is NotRun"}},
      {"ApplyDuplicateKey",
       one_sensor_apply(kOneSensorCalibration + ", \"R_ins\": " + kIdentity + "}"),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: duplicate key \"R_ins\" at R_ins"}},
      {"ApplyDuplicateNestedKey",
       one_sensor_apply("{\"sensors\": [{\"Q\": " + kIdentity + ", \"h\": [0, 0, 0], \"h\": [1, 1, 1], \"R_inter\": " +
                        kIdentity + "}], \"R_ins\": " + kIdentity + "}"),
       {},
       "apply {d}/c.json {d}/ds --out {d}/o",
       2,
       {"c.json: duplicate key \"h\" at sensors[0].h"}},
      {"TruthDuplicateKey",
       {},
       {"simulate --out {d}/ds"},
       "calibrate {d}/ds --out {d}/c.json",
       2,
       {"truth.json: duplicate key \"description\" at description"},
       {{"ds/truth.json", truth_json("[1, 0, 0], \"description\": \"twice\"")}}},
      // A dataset is its folder.
      {"DatasetFileLeavesFolder",
       {{"ds/dataset.yaml", kOneSensorYaml + "  - {name: other, kind: validation, file: ../x.csv}\n"},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"x.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds",
       2,
       {"dataset.yaml:7", "file '../x.csv' must not leave the dataset's folder"}},
      {"DatasetFileAbsolute",
       {{"ds/dataset.yaml", kOneSensorYaml + "  - {name: other, kind: validation, file: /etc/hostname}\n"},
        {"ds/intrinsic.csv", kNoAttitudeCsv}},
       {},
       "calibrate {d}/ds",
       2,
       {"dataset.yaml:7", "must be a path relative to the dataset's folder"}},
      {"DatasetFileDotDotInside",  // '..' is refused even where the path comes back
       {{"ds/dataset.yaml", kOneSensorYaml + "  - {name: other, kind: validation, file: sub/../sub/x.csv}\n"},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"ds/sub/x.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --frame array --out {d}/o",
       2,
       {"must not leave the dataset's folder ('..')"}},
      {"DatasetFileInSubfolder",
       {{"ds/dataset.yaml", kOneSensorYaml + "  - {name: other, kind: validation, file: sub/x.csv}\n"},
        {"ds/intrinsic.csv", kNoAttitudeCsv},
        {"ds/sub/x.csv", kNoAttitudeCsv},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --frame array --out {d}/o",
       0,
       {}},
      // Plain tables.
      {"ColumnsTwice",
       {{"r.csv", "x,y,z,t\n1,2,3,4\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 5 --columns x,x,z",
       2,
       {"r.csv:2", "--columns 'x,x,z' names column 1 twice"}},
      {"ColumnsTwiceByNameAndPosition",
       {{"r.csv", "x,y,z,t\n1,2,3,4\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 5 --columns 3,y,z",
       2,
       {"names column 3 twice"}},
      {"PlainUnclosedQuote",
       {{"r.csv", "x,y,z\n1,\"2,3\n"}},
       {},
       "calibrate {d}/r.csv --field-magnitude 5",
       2,
       {"r.csv:2", "the quote opened in column 3 does not close on its line"}},
      {"PlainQuotedCellsByteOrderMarkAndCr",
       {{"r.csv", "\xEF\xBB\xBF\"x\";\"y\";\"z\"\r\"1.5\";2;3\r4;\"5\";6\r"}, {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/r.csv --frame array --out {d}/o.csv",
       0,
       {}},
      {"DatasetQuotedCellsByteOrderMarkAndCr",
       {{"ds/dataset.yaml", "\xEF\xBB\xBF" + cr_only(kOneSensorYaml)},
        {"ds/intrinsic.csv", "\xEF\xBB\xBF\"s1_x_nT\",s1_y_nT,\"s1_z_nT\"\r\"100\",200,300\r-100, \"50\" ,300\r"},
        {"c.json", kOneSensorCalibration + "}"}},
       {},
       "apply {d}/c.json {d}/ds --frame array --out {d}/o",
       0,
       {}},
      {"SimulateOverNonDataset",
       {{"x/mine.txt", "keep me"}},
       {},
       "simulate --out {d}/x",
       2,
       {"not a dataset folder"},
       {},
       "x/mine.txt"},
  };
}

// The test's name is enough in listings (gtest would print the struct's bytes).
void PrintTo(const BadInput& c, std::ostream* out) { *out << c.name; }

class BadInputs : public testing::TestWithParam<BadInput> {};

std::string substitute(std::string text, const std::string& dir) {
  for (std::size_t at = text.find("{d}"); at != std::string::npos; at = text.find("{d}", at + dir.size()))
    text.replace(at, 3, dir);
  return text;
}

TEST_P(BadInputs, ExitCodeAndMessage) {
  const BadInput& c = GetParam();
  const fs::path dir = fresh_dir("bad_" + c.name);
  const auto write_all = [&](const std::map<std::string, std::string>& files) {
    for (const auto& [name, text] : files) {
      fs::create_directories((dir / name).parent_path());
      write(dir / name, text);
    }
  };
  write_all(c.files);
  for (const auto& setup : c.setup) {
    ASSERT_EQ(run_mgtcal(substitute(setup, dir.string())).exit_code, 0) << setup;
  }
  write_all(c.damage);
  const Outcome outcome = run_mgtcal(substitute(c.command, dir.string()));
  EXPECT_EQ(outcome.exit_code, c.exit_code) << outcome.output;
  for (const auto& fragment : c.fragments) {
    const std::string text = substitute(fragment, dir.string());
    EXPECT_NE(outcome.output.find(text), std::string::npos) << "'" << text << "' not in:\n" << outcome.output;
  }
  if (!c.kept.empty()) {
    EXPECT_EQ(read_text(dir / c.kept), c.files.at(c.kept));
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInputs, testing::ValuesIn(catalogue()),
                         [](const testing::TestParamInfo<BadInput>& info) { return info.param.name; });

}  // namespace

namespace {

// A symbolic link inside the dataset's folder that points out of it leaves the folder as much as
// '../' does (the catalogue writes files only).
TEST(BadInputs, DatasetFileLinkLeavesFolder) {
  const fs::path dir = fresh_dir("bad_DatasetFileLinkLeavesFolder");
  fs::create_directories(dir / "ds");
  write(dir / "ds/dataset.yaml", kOneSensorYaml + "  - {name: other, kind: validation, file: link.csv}\n");
  write(dir / "ds/intrinsic.csv", kNoAttitudeCsv);
  write(dir / "x.csv", kNoAttitudeCsv);
  fs::create_symlink("../x.csv", dir / "ds/link.csv");
  const Outcome outcome = run_mgtcal("calibrate " + (dir / "ds").string());
  EXPECT_EQ(outcome.exit_code, 2) << outcome.output;
  EXPECT_NE(outcome.output.find("file 'link.csv' leaves the dataset's folder (a symbolic link to " +
                                fs::canonical(dir / "x.csv").string() + ")"),
            std::string::npos)
      << outcome.output;
}

}  // namespace

namespace {

/// Replaces `file` (after `setup` made it) with what `make` puts at its path.
struct SpecialFile {
  std::string name;
  std::function<void(const fs::path&)> make;
  std::string problem;  ///< what the message says of it
};

void make_fifo(const fs::path& path) {
  fs::remove_all(path);
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << path;
}

void make_folder(const fs::path& path) {
  fs::remove_all(path);
  fs::create_directories(path / "x");
}

/// A sparse file of 128 GiB, beyond every input's limit: huge to read, nothing on disk.
void make_huge(const fs::path& path) {
  fs::remove_all(path);
  write(path, "");
  fs::resize_file(path, std::uintmax_t{128} << 30);
}

const std::vector<SpecialFile> kSpecialFiles = {
    {"fifo", make_fifo, "is not a regular file (a device, FIFO or socket)"},
    {"folder", make_folder, "is a folder, not a file"},
    {"huge", make_huge, "is larger than the limit of"},
};

// Every file of a run folder that merge reads goes through the bounded reader: a FIFO (which would
// hang a reader), a folder or a huge file in a shard is refused with exit 2 naming it, before
// anything is written.
TEST(BadInputs, RunFolderFileThatIsNoRegularFileOrTooLarge) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> runs = {
      {{"run --quiet {d}/s.yaml --out {d}/a"}, "merge {d}/a --out {d}/m"},
      {kTwoShards, "merge {d}/a {d}/b --out {d}/m"}};
  // Of the first run (a finished point) or the shards (units only).
  const std::vector<std::pair<int, std::string>> files = {{0, "a/run.json"},
                                                          {0, "a/manifest.json"},
                                                          {0, "a/scenario.yaml"},
                                                          {0, "a/points/point_000000.json"},
                                                          {0, "a/points/point_000000.summary.csv"},
                                                          {1, "a/scenario.yaml"},
                                                          {1, "a/units/" + kFirstUnit}};
  for (const auto& [run, file] : files) {
    for (const SpecialFile& special : kSpecialFiles) {
      SCOPED_TRACE(file + " as a " + special.name);
      const fs::path dir = fresh_dir("bad_RunFolderFile");
      write(dir / "s.yaml", kSmall);
      for (const std::string& setup : runs[run].first)
        ASSERT_EQ(run_mgtcal(substitute(setup, dir.string())).exit_code, 0);
      special.make(dir / file);
      const Outcome outcome = run_mgtcal(substitute(runs[run].second, dir.string()));
      EXPECT_EQ(outcome.exit_code, 2) << outcome.output;
      EXPECT_NE(outcome.output.find((dir / file).string() + ": " + special.problem), std::string::npos)
          << outcome.output;
      EXPECT_FALSE(fs::exists(dir / "m" / "manifest.json"));
    }
  }
}

// A GeographicLib model's two files are checked before GeographicLib reads them: a FIFO would hang
// it, a folder or a huge file would be read or fail with a message that does not say why.
TEST(BadInputs, ModelFileThatIsNoRegularFileOrTooLarge) {
  const std::string field = "field --lat 30 --lon 110 --height 0 --date 2025.5 --model m";
  for (const std::string suffix : {".wmm", ".wmm.cof"}) {
    for (const SpecialFile& special : kSpecialFiles) {
      SCOPED_TRACE("m" + suffix + " as a " + special.name);
      const fs::path dir = fresh_dir("bad_ModelFile");
      write(dir / "m.wmm", "WMMF-2\nName m\n");
      write(dir / "m.wmm.cof", "x");
      special.make(dir / ("m" + suffix));
      ::setenv("GEOGRAPHICLIB_MAGNETIC_PATH", dir.c_str(), 1);  // CTest runs this test in a process of its own
      const Outcome outcome = run_mgtcal(field);
      ::unsetenv("GEOGRAPHICLIB_MAGNETIC_PATH");
      EXPECT_EQ(outcome.exit_code, 2) << outcome.output;
      EXPECT_NE(outcome.output.find((dir / ("m" + suffix)).string() + ": " + special.problem), std::string::npos)
          << outcome.output;
    }
  }
}

}  // namespace
