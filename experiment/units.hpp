#pragma once
// Units of a run's work: (sweep point, block of trials). A run's units are listed point by
// point, each point's trials cut into blocks of `unit_trials` (the last one shorter), so that a
// shard (--shard i/n: units i, i + n, ...) or an MPI rank can take part of one point's trials.
//
// A unit's results are the trials' TrialResults in trial order, encoded exactly (every double
// bit for bit), so that folding decoded units into a PointAccumulator in trial order gives what
// a run on one machine gives: the statistics depend on the order of the values (Welford's mean,
// the quantile buffer), never on where a trial ran. The same bytes are a unit file
// (units/ in an output folder) and an MPI message. The encoding is the machine's own (little-endian
// doubles on x86-64 and ARM64 alike); the header checks it.
//
// Layout of a unit: "MGTUNIT1", a u32 byte-order mark, then u64 point, first trial, trial
// count, the point's trial total, f64 wall time of the unit, u32 threads it ran on (those two
// not reproducible), u64 solve count S and metric count M; the layout (S solve
// keys, M metric keys, as in the first TrialResult); then per trial: u64 trial index, S status
// bytes, S wall times, M values, M bound variances (f64).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiment/scoring.hpp"

namespace mgtcal::experiment {

/// A malformed, truncated or mismatched unit (a file of another run or another machine).
class UnitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Trials [first, first + count) of sweep point `point`, which has `point_trials` in all.
struct Unit {
  std::size_t point = 0;
  std::size_t first = 0;
  std::size_t count = 0;
  std::size_t point_trials = 0;
  /// Scheduling facts, not part of the unit's identity.
  double wall_time_s = 0.0;
  int threads = 0;
  bool operator==(const Unit& o) const {
    return point == o.point && first == o.first && count == o.count && point_trials == o.point_trials;
  }
};

/// Default trials per unit: small enough that 8 shards or ranks share a 1000-trial point, large
/// enough that a unit's overhead (a message, a file) is small against its trials.
constexpr std::size_t kDefaultUnitTrials = 100;
constexpr std::size_t kMaxUnitTrials = 1000000;

/// The units of the points `points` (sweep indices) with `trials[i]` trials each, in order.
std::vector<Unit> plan_units(const std::vector<std::size_t>& points, const std::vector<std::size_t>& trials,
                             std::size_t unit_trials);
/// Shard i of n of `units`: units i, i + n, ... (empty when i >= the unit count).
std::vector<Unit> shard_units(const std::vector<Unit>& units, std::size_t shard, std::size_t shards);

/// Encodes a unit's trials, appended one by one in trial order.
class UnitEncoder {
 public:
  explicit UnitEncoder(const Unit& unit);
  /// Appends the next trial (first + the number appended so far). Throws std::logic_error for
  /// a trial out of order or with another layout than the first.
  void add(std::size_t trial, const TrialResult& result);
  /// Records the unit's wall time and threads in the header.
  void set_timing(double wall_time_s, int threads);
  /// The encoded unit; all `count` trials must have been added (std::logic_error otherwise).
  const std::string& bytes() const;

 private:
  Unit unit_;
  std::size_t added_ = 0;
  std::size_t solves_ = 0;
  std::size_t metrics_ = 0;
  std::string bytes_;
};

/// Decodes an encoded unit trial by trial (the layout read once).
class UnitDecoder {
 public:
  /// `bytes` must outlive the decoder. Throws UnitError for a bad header; `where` names the
  /// source (a file) in messages.
  UnitDecoder(const std::string& bytes, std::string where);
  const Unit& unit() const { return unit_; }
  /// The next trial into `trial` (its index) and `result`; false after the last. Throws UnitError.
  /// Every result shares the unit's layout (keys), which is the same for every trial.
  bool next(std::size_t* trial, TrialResult* result);

 private:
  template <class T>
  T read();
  std::string read_string();
  const std::string& bytes_;
  std::string where_;
  std::size_t pos_ = 0;
  Unit unit_;
  std::size_t decoded_ = 0;
  std::vector<SolveRecord> solves_;
  std::shared_ptr<const std::vector<MetricKey>> keys_;  ///< shared by every decoded result
};

/// A unit file's header only (point, trials, timing), without reading its trials. Throws UnitError.
Unit read_unit_file_header(const std::filesystem::path& file);

/// The file of a unit in an output folder: units/point_NNNNNN.trials_FFFFFFFFFF.unit.
std::filesystem::path unit_file(const std::filesystem::path& out, const Unit& unit);
/// The units folder of an output folder.
std::filesystem::path units_folder(const std::filesystem::path& out);
/// The unit files of `point` (any first trial) in `out`, sorted by first trial.
std::vector<std::filesystem::path> point_unit_files(const std::filesystem::path& out, std::size_t point);
/// Every unit file in `out` (none when there is no units folder), sorted by name.
std::vector<std::filesystem::path> all_unit_files(const std::filesystem::path& out);
/// The point a unit file's name gives; throws UnitError for a name that is not a unit file's.
std::size_t unit_file_point(const std::filesystem::path& file);

}  // namespace mgtcal::experiment
