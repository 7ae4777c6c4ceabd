#pragma once
// The Monte-Carlo runner: every trial of every sweep point, in parallel, reproducibly.
//
// Trial t of sweep point p draws its random numbers from Philox keyed by (seed, p, t)
// (sim/random.hpp), so a trial's data do not depend on threads or scheduling. Trials run in a
// TBB pipeline: trial indices are issued in order, scored in parallel, and folded into the
// point's statistics in index order by a serial stage, so the statistics (whose quantile
// estimates depend on the order of the values) are the same bit for bit for any thread count;
// at most a few trials per thread are in flight, so memory does not grow with the trial count.
//
// Each finished point is written at once (experiment/outputs.hpp), its .json marker last; --resume
// skips the points that have one. A shard i/n runs points i, i + n, ...; merge_runs() combines
// shard folders into what one run would have written.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiment/aggregate.hpp"
#include "experiment/scenario.hpp"

namespace mgtcal::experiment {

/// A problem with the output folder (a resume of a different run, shards that do not fit).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ProgressStyle {
  Auto,   ///< a bar on a terminal, periodic lines otherwise
  Bar,    ///< one line rewritten in place, with rate and time remaining
  Lines,  ///< a line every ten seconds and one per finished point
  Quiet,  ///< nothing
};

struct RunOptions {
  std::filesystem::path out_dir;         ///< required
  int threads = 0;                       ///< 0 (default): every core
  std::optional<int> trials;             ///< replaces the scenario's trials; default unset
  std::optional<std::uint32_t> seed;     ///< replaces the scenario's seed; default unset
  bool sweep = false;                    ///< false (default): the scenario alone, its sweep section unused
  bool resume = false;                   ///< skip finished points of the same run; default false
  /// Replace what out_dir holds (another run, or files that are no run's); default false:
  /// refuse a folder that is not empty unless resuming.
  bool force = false;
  bool per_trial_csv = false;            ///< also write trials.csv at every point; default false: the scenario's
  std::size_t shard = 0;                 ///< this shard, 0-based; default 0
  std::size_t shards = 1;                ///< number of shards; default 1
  ProgressStyle progress = ProgressStyle::Auto;
  std::ostream* log = nullptr;           ///< progress goes here; default null: std::cerr
  std::string command = "run";           ///< recorded in the manifest
  /// Called after each point is written, with its statistics (a callback that throws
  /// interrupts the run, as a kill would: finished points stay written).
  std::function<void(const SweepPoint&, const PointAccumulator&)> on_point;
  std::string validate() const;
};

struct RunReport {
  std::size_t points_total = 0;    ///< points of the sweep (1 without one)
  std::size_t points_run = 0;      ///< run by this call
  std::size_t points_resumed = 0;  ///< found finished and skipped
  std::size_t trials_run = 0;
  int threads = 0;
  double wall_time_s = 0.0;
};

/// Runs `scenario` (read by load_scenario) into options.out_dir. Throws ScenarioError for a
/// sweep point that does not read, RunError for an output folder that does not fit, and
/// std::runtime_error for I/O failures.
RunReport run_scenario(const Scenario& scenario, const RunOptions& options);

/// Combines shard folders (all shards of one sweep, each point exactly once) into `out`, which
/// then holds what a single run would have written (the timing and manifest aside). `out` must
/// be new or empty unless `force`. Throws RunError.
void merge_runs(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out,
                bool force = false);

/// The effective scenario of one sweep point: the file read with the point's overrides and the
/// options' trials, seed and per-trial output.
Scenario point_scenario(const Scenario& scenario, const SweepPoint& point, const RunOptions& options);

}  // namespace mgtcal::experiment
