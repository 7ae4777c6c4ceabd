#pragma once
// Output files of a run. Every file appears atomically: it is written to a temporary file in
// the same folder, then renamed, so a reader (or an interrupted run) never sees half a file.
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
//   .lock               held (flock) by the run writing the folder, so that a second is refused
// summary.csv, failures.csv and trials.csv are byte for byte the same whatever the thread count,
// the shards and the interruptions: numbers are written in their shortest round-trip form.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.hpp"
#include "experiment/aggregate.hpp"
#include "experiment/sweep.hpp"

namespace mgtcal::experiment {

namespace fs = std::filesystem;

/// A file being written: to `<path>.tmp-<pid>` until commit() flushes it to disk (fsync) and
/// renames it to `path`, then flushes the folder, so that a file that is there after a crash is
/// whole, and a marker written after other files is on disk only after them. Destroyed without
/// commit(), it removes the temporary file. Throws std::runtime_error on I/O failure.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  void commit();

 private:
  fs::path path_;
  fs::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

void write_file_atomically(const fs::path& path, const std::string& text);

/// An exclusive advisory lock (flock) on `path`, created if needed, held until destruction; the
/// kernel drops it when the process dies, so a killed run leaves no stale lock.
class FolderLock {
 public:
  /// Throws FolderLockBusy if another process holds it, std::runtime_error if it cannot be made.
  explicit FolderLock(const fs::path& path);
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;

 private:
  int fd_ = -1;
};
class FolderLockBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
void copy_file_atomically(const fs::path& from, const fs::path& to);
std::string read_file(const fs::path& path);

/// Writes a dataset folder whole or not at all: into the sibling `<folder>.tmp-<pid>`, flushed
/// to disk, then renamed into place. A dataset already at `folder` is first renamed to
/// `<folder>.old-<pid>` and removed after, so a kill leaves the old dataset, the new one or,
/// between the two renames, the old one under its .old name; never a mix. Leftover siblings of
/// killed writes are removed first. Throws DatasetError if `folder` exists and is not a dataset.
void write_dataset_atomically(const Dataset& dataset, const fs::path& folder);

/// File names inside an output folder.
fs::path point_file(const fs::path& out, std::size_t point, const std::string& suffix);

/// The CSV of one point's statistics, failures and timings, each with its header. `axis_keys`
/// and `labels` give the sweep columns (empty for a single run).
std::string summary_csv(const std::vector<std::string>& axis_keys, const SweepPoint& point, const PointAccumulator& acc);
std::string failures_csv(const std::vector<std::string>& axis_keys, const SweepPoint& point, const PointAccumulator& acc);
std::string timing_csv(const std::vector<std::string>& axis_keys, const SweepPoint& point, const PointAccumulator& acc);
/// Per-trial rows: the header, then rows appended trial by trial.
std::string trials_csv_header();
std::string trials_csv_rows(std::size_t point, std::size_t trial, const TrialResult& result);

/// Concatenates the point files with `suffix` of `points` (in that order) under one header.
void combine_point_files(const fs::path& out, const std::vector<std::size_t>& points, const std::string& suffix,
                         const fs::path& target);

/// 64-bit FNV-1a of a text, as 16 hex digits: identifies a scenario's text in run.json.
std::string text_hash(const std::string& text);

}  // namespace mgtcal::experiment
