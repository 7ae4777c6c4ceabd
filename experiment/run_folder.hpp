#pragma once
// The output folder of `mgtcal run`, `sweep` and `merge` as one object, built once from --out: its
// layout (below; the files' contents are experiment/outputs.hpp's), its lock, readying it for a run (a new one, a resume, or
// --force over an mgtcal run it recognises), the point markers, the combined files and the
// manifest. What writes into it holds the RunFolder, so the folder is locked for as long.
//
// An output folder holds
//   run.json            what was run (scenario text hash, trials, seed, points, shard): --resume
//                       and merge check it
//   scenario.yaml       the scenario as read
//   points/point_NNNNNN.{summary,failures,timing,trials}.csv and point_NNNNNN.json: each sweep
//                       point's results; the .json is written last and marks the point finished
//   units/point_NNNNNN.trials_FFFFFFFFFF.unit: per-trial results of a block of trials (experiment/units.hpp),
//                       written by shards (their only results) and by mpirun runs until the point
//                       is folded
//   summary.csv         tidy statistics, one row per point, estimator and metric
//   failures.csv        failures per point, estimator and status
//   timing.csv          estimate() wall times (not reproducible, so kept apart)
//   trials.csv          one row per trial, estimator and metric (only with per_trial_csv)
//   manifest.json       scenario copy, seed, version, timing, threads, points, outputs; written
//                       last (and removed first by a new run): a folder with one is finished
//   .lock               held (flock) by the run writing the folder, so that a second is
//                       refused; removed when the run ends
// summary.csv, failures.csv and trials.csv are byte for byte the same whatever the thread count,
// the shards and the interruptions: numbers are written in their shortest round-trip form.
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/atomic_output.hpp"
#include "experiment/runner.hpp"
#include "experiment/scenario.hpp"

namespace mgtcal::experiment {

namespace fs = std::filesystem;

inline constexpr const char* kRunFile = "run.json";
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kScenarioCopy = "scenario.yaml";
inline constexpr const char* kLockFile = ".lock";
/// The per-trial rows of a point, and the file that combines every point's.
inline const std::pair<std::string, std::string> kTrialsCombined = {".trials.csv", "trials.csv"};

/// JSON text as the folder's files hold it: two-space indent and a final newline.
std::string json_text(const nlohmann::json& j);
/// A JSON file of an output folder; a missing or corrupt one, or one that is not a regular file of
/// at most kMaxRunJsonBytes (experiment/outputs.hpp), is a RunError naming it.
nlohmann::json read_json(const fs::path& file);
/// `key` of a JSON file's object, as T; a missing or mistyped value is a RunError naming the file.
template <class T>
T json_value(const nlohmann::json& j, const char* key, const fs::path& file) {
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw RunError(file.string() + ": " + key + ": " + e.what());
  }
}

/// The scenario.yaml of the output folder `out`; a missing one, or one that is not a regular file
/// of at most limits::kMaxScenarioBytes, is a RunError naming it.
std::string read_scenario_copy(const fs::path& out);

/// What the manifest records about one invocation.
struct Invocation {
  std::string command;
  std::string started_utc;
  double wall_time_s = 0.0;
  nlohmann::json threads;  ///< a count, or for a merge the shards' counts
  std::size_t points_run = 0;
  std::size_t points_resumed = 0;
};

class RunFolder {
 public:
  /// Creates `out` if needed and takes its lock (a second command writing into it is refused).
  /// Throws OutputTargetError for an `out` that is not a folder, RunError if another mgtcal holds
  /// the lock, IoError.
  explicit RunFolder(fs::path out);

  const fs::path& path() const { return out_; }

  /// Readies the folder for the run `identity` of the scenario text `scenario_text`. A resume
  /// needs the same run there; otherwise the folder must be empty, or, with `force`, hold an
  /// mgtcal run it recognises (its own run.json and nothing but a run's files: anything else may
  /// be the user's, and is refused with a RunError naming it), whose files go first, so that the
  /// folder never mixes two runs. The manifest is removed before anything else is written (a
  /// folder with one is a finished run); temporaries of a killed run's files are removed.
  void prepare(const nlohmann::json& identity, const std::string& scenario_text, bool resume, bool force) const;
  /// Creates the units folder and removes the temporaries an interrupted run left there.
  void prepare_units() const;

  /// Those of `points` whose marker (the point's .json, written last) is there.
  std::vector<std::size_t> finished_points(const std::vector<std::size_t>& points) const;
  /// summary.csv, failures.csv, timing.csv (and trials.csv with `per_trial_csv`) of `points`.
  void write_combined(const std::vector<std::size_t>& points, bool per_trial_csv) const;
  /// The manifest of the run `identity` of `s`, with `points` in the folder.
  nlohmann::json manifest(const Scenario& s, const nlohmann::json& identity, const std::vector<std::size_t>& points,
                          const Invocation& invocation) const;
  /// Writes the manifest, last: the folder is then a finished run.
  void write_manifest(const nlohmann::json& manifest) const;

 private:
  fs::path out_;
  FolderLock lock_;
};

}  // namespace mgtcal::experiment
