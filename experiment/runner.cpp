#include "experiment/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <deque>
#include <exception>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "experiment/fnv.hpp"
#include "experiment/limits.hpp"
#include "experiment/outputs.hpp"
#include "experiment/progress.hpp"
#include "experiment/run_folder.hpp"
#include "experiment/scoring.hpp"
#include "experiment/tbb_hand_off.hpp"
#include "sim/generator.hpp"

namespace mgtcal::experiment {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::ostringstream out;
  out << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Output folder

std::vector<std::string> axis_keys(const Scenario& s, bool sweep) {
  std::vector<std::string> keys;
  if (sweep) {
    for (const auto& a : s.sweep.axes) keys.push_back(a.key);
  }
  return keys;
}

SweepSpec effective_sweep(const Scenario& s, bool sweep) { return sweep ? s.sweep : SweepSpec{}; }

/// What identifies a run: a resume must match it exactly, shards of one sweep but for the shard.
json run_identity(const Scenario& s, const RunOptions& o) {
  const SweepSpec sweep = effective_sweep(s, o.sweep);
  json axes = json::array();
  for (const auto& a : sweep.axes) axes.push_back({{"key", a.key}, {"labels", a.labels}});
  return {{"program", "mgtcal"},
          {"version", MGTCAL_VERSION},
          {"scenario_name", s.name},
          {"scenario_hash", text_hash(s.source->text)},
          {"trials", o.trials.value_or(s.trials)},
          {"seed", o.seed.value_or(s.seed)},
          {"sweep", o.sweep},
          {"mode", sweep.mode == SweepSpec::Mode::Zip ? "zip" : "grid"},
          {"axes", axes},
          {"points", point_count(sweep)},
          {"per_trial_csv", s.per_trial_csv},
          {"shard", o.shard},
          {"shards", o.shards}};
}

/// A shard's identity also has the unit size: its units must tile the run with the others'.
json shard_identity(const Scenario& s, const RunOptions& o) {
  json identity = run_identity(s, o);
  if (o.shards > 1) identity["unit_trials"] = o.unit_trials;
  return identity;
}

/// The identity of the whole run that a shard's identity is part of: what every shard, rank and
/// unit of one run share.
json whole_run_identity(json identity) {
  identity["shard"] = 0;
  identity["shards"] = 1;
  identity.erase("unit_trials");
  return identity;
}

/// The stamp of the units of the run of `identity` (run.json's, read from `file`). Throws RunError
/// naming the file for an identity without a scenario hash or seed.
RunStamp run_stamp(const json& identity, const fs::path& file) {
  const json whole = whole_run_identity(identity);
  RunStamp stamp;
  stamp.run_hash = fnv1a_64(whole.dump());
  try {
    const std::string hash = whole.at("scenario_hash").get<std::string>();
    std::size_t used = 0;
    stamp.scenario_hash = std::stoull(hash, &used, 16);
    if (used != hash.size()) throw std::invalid_argument(hash);
    stamp.seed = whole.at("seed").get<std::uint64_t>();
  } catch (const std::exception& e) {
    throw RunError(file.string() + ": not the identity of an mgtcal run (scenario_hash, seed): " + e.what());
  }
  return stamp;
}

// ---------------------------------------------------------------------------------------------
// Trials, units and points

/// What scores the trials of one point (the scorer holds references to the others).
struct PointEngine {
  explicit PointEngine(const Scenario& s)
      : generator(s.sim), estimators(make_estimators(s)), scorer(s, estimators, generator) {}
  sim::TrialGenerator generator;
  EstimatorSet estimators;
  TrialScorer scorer;
};

/// Reads a sweep point's scenario (point_scenario with the run's options).
using PointReader = std::function<Scenario(std::size_t point)>;

/// The scenario and engine of the point being computed, made again when a unit of another point
/// comes: one point's at a time, so that a run's memory does not grow with its sweep's points.
class CurrentPoint {
 public:
  explicit CurrentPoint(PointReader read) : read_(std::move(read)) {}
  const Scenario& scenario(std::size_t point) { return load(point), *scenario_; }
  PointEngine& engine(std::size_t point) { return load(point), *engine_; }

 private:
  void load(std::size_t point) {
    if (scenario_ && point == point_) return;
    engine_.reset();  // it refers to the scenario
    scenario_ = std::make_unique<const Scenario>(read_(point));
    engine_ = std::make_unique<PointEngine>(*scenario_);
    point_ = point;
  }
  PointReader read_;
  std::size_t point_ = 0;
  std::unique_ptr<const Scenario> scenario_;
  std::unique_ptr<PointEngine> engine_;
};

/// Scores trials [first, first + count) of point `point` on the arena's threads and hands each
/// result to `sink` in trial order: indices are issued in order, scored in parallel and passed on
/// by a serial in-order stage, with a few trials per thread in flight. Only the trial index goes
/// through TBB's pipeline (by value, inside its token); the results wait in `slots`.
template <class Sink>
void score_trials(const Scenario& s, const TrialScorer& scorer, std::size_t point, std::size_t first, std::size_t count,
                  tbb::task_arena& arena, Sink&& sink) {
  const std::size_t end = first + count;
  const sim::StreamId base{s.seed, static_cast<std::uint32_t>(point), 0};
  const auto tokens = static_cast<std::size_t>(4 * arena.max_concurrency());
  // At most `tokens` trials are in flight and they are issued in order: trial % tokens is free.
  std::vector<std::optional<TrialResult>> slots(tokens);
  std::size_t next = first;
  const auto filters = tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                                           [&](tbb::flow_control& control) -> std::size_t {
                                                             const tbb_hand_off::Stage stage;
                                                             if (next == end) control.stop();
                                                             return next++;
                                                           }) &
                       tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                                  [&](std::size_t trial) {
                                                                    const tbb_hand_off::Stage stage;
                                                                    sim::StreamId id = base;
                                                                    id.trial = trial;
                                                                    slots[trial % tokens] = scorer.score(id);
                                                                    return trial;
                                                                  }) &
                       tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t trial) {
                         const tbb_hand_off::Stage stage;
                         std::optional<TrialResult>& r = slots[trial % tokens];
                         sink(trial, *r);
                         r.reset();
                       });
  tbb_hand_off::release();
  arena.execute([&] { tbb::parallel_pipeline(tokens, filters); });
  tbb_hand_off::acquire();
}

/// One unit's results, encoded (experiment/units.hpp).
std::string compute_unit(const Scenario& s, const PointEngine& engine, const Unit& unit, tbb::task_arena& arena,
                         Progress* progress) {
  const auto start = Clock::now();
  UnitEncoder encoder(unit);
  score_trials(s, engine.scorer, unit.point, unit.first, unit.count, arena,
               [&](std::size_t trial, const TrialResult& r) {
                 encoder.add(trial, r);
                 if (progress != nullptr) progress->trial_done();
               });
  return encoder.finish(seconds_since(start), arena.max_concurrency());
}

/// Folds a point's trials in trial order and writes its files; the .json marker last.
class PointFolder {
 public:
  /// Folds units of the run `run` alone.
  PointFolder(const fs::path& out, const SweepPoint& point, const std::vector<std::string>& keys, bool per_trial,
              const RunStamp& run)
      : out_(out), point_(point), keys_(keys), run_(run), start_(Clock::now()) {
    if (per_trial) {
      trials_file_.emplace(point_file(out, point.index, kTrialsCombined.first));
      trials_file_->stream() << trials_csv_header();
    }
  }

  void add(std::size_t trial, const TrialResult& r) {
    acc_.add(r);
    if (trials_file_) trials_file_->stream() << trials_csv_rows(point_.index, trial, r);
  }

  /// Folds an encoded unit, which must be of the folder's run, hold the point's next trials and
  /// have the layout of the units before it. Throws UnitError.
  void add_unit(const std::string& bytes, const std::string& where, Progress* progress) {
    UnitDecoder decoder(bytes, where);
    const Unit& u = decoder.unit();
    if (const std::string why = run_mismatch(u, run_); !why.empty()) throw UnitError(where + ": " + why);
    if (u.point != point_.index || u.first != acc_.trials()) {
      throw UnitError(where + ": not the unit that follows trial " + std::to_string(acc_.trials()) + " of point " +
                      std::to_string(point_.index));
    }
    if (acc_.trials() > 0 && u.layout_hash != layout_hash_) {
      throw UnitError(where + ": a unit of another metric layout than the point's units before it");
    }
    layout_hash_ = u.layout_hash;
    std::size_t trial = 0;
    TrialResult r;
    while (decoder.next(&trial, &r)) {
      add(trial, r);
      if (progress != nullptr) progress->trial_done();
    }
    unit_wall_s_ += decoder.unit().wall_time_s;
    threads_ = std::max(threads_, decoder.unit().threads);
  }

  std::size_t trials() const { return acc_.trials(); }
  const PointAccumulator& accumulator() const { return acc_; }

  /// Writes the point's files. `threads` <= 0: the largest thread count of the units added, and
  /// their summed wall time as the point's.
  double finish(int threads) {
    write_file_atomically(point_file(out_, point_.index, ".summary.csv"), summary_csv(keys_, point_, acc_));
    write_file_atomically(point_file(out_, point_.index, ".failures.csv"), failures_csv(keys_, point_, acc_));
    write_file_atomically(point_file(out_, point_.index, ".timing.csv"), timing_csv(keys_, point_, acc_));
    if (trials_file_) trials_file_->commit();
    const double wall_s = threads > 0 ? seconds_since(start_) : unit_wall_s_;
    const json marker = {{"point", point_.index},
                         {"labels", point_.labels},
                         {"trials", acc_.trials()},
                         {"wall_time_s", wall_s},
                         {"threads", threads > 0 ? threads : threads_},
                         {"finished_utc", utc_now()}};
    write_file_atomically(point_file(out_, point_.index, ".json"), json_text(marker));
    return wall_s;
  }

 private:
  fs::path out_;
  SweepPoint point_;
  std::vector<std::string> keys_;
  RunStamp run_;
  std::uint64_t layout_hash_ = 0;
  Clock::time_point start_;
  PointAccumulator acc_;
  std::optional<AtomicFile> trials_file_;
  double unit_wall_s_ = 0.0;
  int threads_ = 0;
};

/// Removes a point's unit files (once its results are written).
void remove_units(const fs::path& out, std::size_t point) {
  for (const fs::path& f : point_unit_files(out, point)) fs::remove(f);
}

/// One point on this process's threads. Units of the point that an interrupted distributed run
/// wrote (trials 0 .. k in order) are folded first, and only the trials after them are scored.
PointAccumulator run_point(const Scenario& s, const SweepPoint& point, const std::vector<std::string>& keys,
                           const fs::path& out, const RunStamp& run, tbb::task_arena& arena, Progress* progress) {
  const PointEngine engine(s);
  PointFolder folder(out, point, keys, s.per_trial_csv, run);
  const auto trials = static_cast<std::size_t>(s.trials);
  for (const fs::path& f : point_unit_files(out, point.index)) {
    const std::string bytes = read_unit_bytes(f);
    if (UnitDecoder(bytes, f.string()).unit().first != folder.trials()) break;
    folder.add_unit(bytes, f.string(), progress);  // refuses a unit of another run
  }
  score_trials(s, engine.scorer, point.index, folder.trials(), trials - folder.trials(), arena,
               [&](std::size_t trial, const TrialResult& r) {
                 folder.add(trial, r);
                 progress->trial_done();
               });
  const double wall_s = folder.finish(arena.max_concurrency());
  remove_units(out, point.index);
  progress->point_done(wall_s, folder.trials());
  return folder.accumulator();
}

/// True if the finished unit `unit` is in `out` (a unit file of another unit size does not count,
/// its trials are computed again). Throws UnitError for a damaged unit or one of another run.
bool unit_written(const fs::path& out, const Unit& unit) {
  const fs::path f = unit_file(out, unit);
  if (!fs::exists(f)) return false;
  const Unit found = read_unit_file(f);
  if (!(found.run == unit.run) || found.point_trials != unit.point_trials) {
    throw UnitError(f.string() + ": " + unit_mismatch(found, unit) + "; not resuming from it");
  }
  return found.count == unit.count;
}

/// Throws UnitError for a unit file in `out` that is not one of a shard's `units` (copied in from
/// another shard or run: the merge would find its trials twice).
void refuse_foreign_unit_files(const fs::path& out, const std::vector<Unit>& units) {
  std::vector<fs::path> mine;
  for (const Unit& u : units) mine.push_back(unit_file(out, u));
  std::sort(mine.begin(), mine.end());
  for (const fs::path& f : all_unit_files(out)) {
    if (!std::binary_search(mine.begin(), mine.end(), f)) {
      throw UnitError(f.string() + ": not a unit of this shard; not resuming a folder that holds it");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The distributed run's coordinator (process 0)

/// Units handed out in plan order, to the processes and the local thread alike; a unit handed out
/// again (its process is presumed stopped) goes before the plan's next.
class Dispenser {
 public:
  /// `order`: the plan indices (below `units`) of the units to compute.
  Dispenser(std::vector<std::size_t> order, std::size_t units)
      : order_(std::move(order)), arrived_(units, false), queued_(units, false) {}
  /// The next unit to compute, or nullopt when none is waiting.
  std::optional<std::size_t> next() {
    std::lock_guard<std::mutex> lock(mutex_);
    while (!again_.empty()) {
      const std::size_t k = again_.front();
      again_.pop_front();
      queued_[k] = false;
      if (!arrived_[k]) return k;
    }
    if (next_ == order_.size()) return std::nullopt;
    return order_[next_++];
  }
  /// Hands unit k out again, unless it has arrived or waits already.
  void again(std::size_t k) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (arrived_[k] || queued_[k]) return;
    again_.push_back(k);
    queued_[k] = true;
  }
  /// Unit k (one of `order`) has arrived.
  void arrived(std::size_t k) {
    std::lock_guard<std::mutex> lock(mutex_);
    arrived_[k] = true;
    ++arrivals_;
  }
  /// Every unit of `order` has arrived.
  bool finished() {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_ == order_.size();
  }

 private:
  std::mutex mutex_;
  std::vector<std::size_t> order_;
  std::size_t next_ = 0;
  std::deque<std::size_t> again_;
  std::vector<bool> arrived_;
  std::vector<bool> queued_;
  std::size_t arrivals_ = 0;
};

/// Pauses of process 0 between polls while nothing arrives, growing from the first to the last:
/// polling then costs no CPU to speak of, and the workers do not wait for it (each has its next unit).
constexpr auto kFirstPause = std::chrono::microseconds(50);
constexpr auto kLastPause = std::chrono::microseconds(2000);

/// Computes units on this process's threads while the coordinator's thread talks to the others.
class LocalWorker {
 public:
  LocalWorker(const std::vector<Unit>& plan, const PointReader& read_point, Dispenser& dispenser, int threads)
      : plan_(plan), point_(read_point), dispenser_(dispenser), arena_(threads) {
    thread_ = std::thread([this] { work(); });
  }
  ~LocalWorker() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  LocalWorker(const LocalWorker&) = delete;
  LocalWorker& operator=(const LocalWorker&) = delete;

  /// A finished unit's bytes, if one is ready; rethrows the thread's exception.
  std::optional<std::string> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_) std::rethrow_exception(error_);
    if (done_.empty()) return std::nullopt;
    std::string bytes = std::move(done_.front());
    done_.pop_front();
    return bytes;
  }

 private:
  void work() {
    try {
      // Until every unit has arrived: a unit may be handed out again (a process presumed stopped).
      auto pause = kFirstPause;
      while (!stop_ && !dispenser_.finished()) {
        const std::optional<std::size_t> index = dispenser_.next();
        if (!index) {
          std::this_thread::sleep_for(pause);
          pause = std::min(2 * pause, kLastPause);
          continue;
        }
        pause = kFirstPause;
        const Unit& unit = plan_[*index];
        std::string bytes = compute_unit(point_.scenario(unit.point), point_.engine(unit.point), unit, arena_, nullptr);
        std::lock_guard<std::mutex> lock(mutex_);
        done_.push_back(std::move(bytes));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
    }
  }

  const std::vector<Unit>& plan_;
  CurrentPoint point_;
  Dispenser& dispenser_;
  tbb::task_arena arena_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::deque<std::string> done_;
  std::exception_ptr error_;
  std::thread thread_;
};

/// What process 0 knows of a worker process.
struct WorkerState {
  std::vector<std::size_t> held;  ///< plan indices of the units handed to it and not returned
  Clock::time_point owing_since;  ///< since when it has held units without answering
  bool silent = false;            ///< presumed stopped: its units handed out again, no more for it
  bool stopped = false;           ///< told there are no more units
};

/// A worker that has owed a unit for this many times the longest any unit has taken (and at least
/// RunOptions::unit_timeout_s) is presumed stopped. Units of one run take about the same time,
/// but a machine shared with other work can slow one process several times over.
constexpr double kSilenceFactor = 10.0;

/// What differs between two run identities, in words ("seed: 7 against 3; ..."), or "".
std::string identity_difference(const json& theirs, const json& ours) {
  if (!theirs.is_object()) return "it sent no run identity";
  std::string text;
  for (const auto& [key, value] : ours.items()) {
    const json other = theirs.contains(key) ? theirs.at(key) : json();
    if (other != value) text += (text.empty() ? "" : "; ") + key + ": " + other.dump() + " against " + value.dump();
  }
  for (const auto& [key, value] : theirs.items()) {
    if (!ours.contains(key)) text += (text.empty() ? "" : "; ") + key + ": " + value.dump() + " against none";
  }
  return text;
}

/// Process 0: every worker computes the run of `identity` (the same scenario text, trials, seed,
/// sweep and program version), or the run is refused naming the first that does not.
void check_processes(UnitTransport& transport, const json& identity) {
  for (int worker = 1; worker < transport.size(); ++worker) {
    const json theirs = json::parse(transport.receive_identity(worker), nullptr, false);
    if (const std::string difference = identity_difference(theirs, identity); !difference.empty()) {
      throw RunError("process " + std::to_string(worker) + " of " + std::to_string(transport.size()) +
                     " runs another run than process 0 (" + difference +
                     "): every process must read the same scenario file with the same options");
    }
  }
}

/// Threads per process of a distributed run: the option, or 1 (a process per core is the usual
/// layout; several processes on one machine would otherwise each take every core).
int distributed_threads(const RunOptions& o) { return o.threads > 0 ? o.threads : 1; }

/// Worker: tells process 0 which run it computes, then computes the units it is given, stamped
/// with that run, until told there are no more.
RunReport run_worker(UnitTransport& transport, const Scenario& file_scenario, const RunOptions& options,
                     const SweepSpec& sweep, const json& identity) {
  transport.send_identity(identity.dump());
  const RunStamp stamp = run_stamp(identity, "process " + std::to_string(transport.rank()) + "'s run");
  RunReport report;
  report.worker = true;
  tbb::task_arena arena(distributed_threads(options));
  report.threads = arena.max_concurrency();
  std::map<std::size_t, std::pair<Scenario, std::unique_ptr<PointEngine>>> engines;  // the last point's
  while (const std::optional<Unit> unit = transport.receive_unit()) {
    auto it = engines.find(unit->point);
    if (it == engines.end()) {
      engines.clear();
      if (unit->point >= point_count(sweep)) throw RunError("a unit of a point the sweep does not have");
      Scenario s = point_scenario(file_scenario, sweep_point(sweep, unit->point), options);
      it = engines.emplace(unit->point, std::make_pair(std::move(s), nullptr)).first;
      it->second.second = std::make_unique<PointEngine>(it->second.first);
    }
    if (static_cast<std::size_t>(it->second.first.trials) != unit->point_trials) {
      throw RunError("a unit of another trial count than this process's scenario (different files on the ranks?)");
    }
    Unit stamped = *unit;
    stamped.run = stamp;
    transport.send_result(compute_unit(it->second.first, *it->second.second, stamped, arena, nullptr));
    ++report.units_run;
    report.trials_run += unit->count;
  }
  return report;
}

}  // namespace

UnitTransport*& process_transport() {
  static UnitTransport* transport = nullptr;
  return transport;
}

std::string RunOptions::validate() const {
  if (out_dir.empty()) return "out_dir is empty";
  if (threads < 0) return "threads must not be negative";
  if (trials && *trials < 1) return "trials must be at least 1";
  if (shards < 1) return "shards must be at least 1";
  if (shard >= shards) return "shard must be below shards";
  if (unit_trials < 1 || unit_trials > kMaxUnitTrials)
    return "unit_trials must be in 1 .. " + std::to_string(kMaxUnitTrials);
  if (transport != nullptr && shards > 1) return "a distributed run is not sharded";
  return {};
}

Scenario point_scenario(const Scenario& scenario, const SweepPoint& point, const RunOptions& options) {
  Scenario s = point.overrides.empty() ? scenario : reread_scenario(scenario, point.overrides);
  if (options.trials) s.trials = *options.trials;
  if (options.seed) s.seed = *options.seed;
  if (options.per_trial_csv) s.per_trial_csv = true;
  return s;
}

namespace {

/// One invocation of run or sweep on process 0, run one of three ways (local, a shard, or the
/// coordinator of a distributed run) that share what is built here: the scenario with the
/// options' overrides, the points and what plans them (every point is read before anything runs,
/// so a bad sweep value stops the run at once, and read again when it runs: only its trial count
/// and per-trial flag are kept, so that memory does not grow with the points), the output folder,
/// the report, and how a run ends (the combined files and the manifest).
struct Run {
  Run(const Scenario& file_scenario, const RunOptions& o, Scenario overridden, SweepSpec point_sweep)
      : options(o),
        scenario(std::move(overridden)),
        sweep(std::move(point_sweep)),
        keys(axis_keys(scenario, o.sweep)),
        identity(shard_identity(scenario, o)),
        stamp(run_stamp(identity, o.out_dir / kRunFile)),
        // Every point is this run's (a shard takes every n-th unit of them).
        mine(shard_points(point_count(sweep), 0, 1)),
        read_point([&file_scenario, &o, this](std::size_t p) {
          return point_scenario(file_scenario, sweep_point(sweep, p), o);
        }),
        shapes(point_shapes(read_point, mine)),
        point_trials(trials_of(shapes)),
        out(o.out_dir),
        run_folder(out) {
    run_folder.prepare(identity, scenario.source->text, o.resume, o.force);
    report.points_total = point_count(sweep);
  }

  /// A shard: its units, each written as it finishes; the merge folds them.
  RunReport shard();
  /// Process 0 of a distributed run: every unit of the unfinished points, those written to
  /// units/ by an interrupted run excepted, handed out; the results folded in trial order.
  RunReport coordinator(const std::function<bool(std::size_t)>& is_done);
  /// A run on this process's threads alone, point by point.
  RunReport local(const std::function<bool(std::size_t)>& is_done);

  /// The manifest of the run so far, the combined files first unless `by_units` (a shard).
  json finish(const std::vector<std::size_t>& points_in_folder, const json& threads, bool by_units) {
    if (!by_units) run_folder.write_combined(points_in_folder, scenario.per_trial_csv);
    report.wall_time_s = seconds_since(start);
    const Invocation invocation{options.command, started_utc,       report.wall_time_s,
                                threads,         report.points_run, report.points_resumed};
    return run_folder.manifest(scenario, identity, points_in_folder, invocation);
  }

  /// What plans a run from a point's scenario.
  struct PointShape {
    std::size_t trials;
    bool per_trial_csv;
  };
  static std::vector<PointShape> point_shapes(const PointReader& read_point, const std::vector<std::size_t>& points) {
    std::vector<PointShape> shapes;
    for (std::size_t p : points) {
      const Scenario s = read_point(p);
      shapes.push_back({static_cast<std::size_t>(s.trials), s.per_trial_csv});
    }
    return shapes;
  }
  static std::vector<std::size_t> trials_of(const std::vector<PointShape>& shapes) {
    std::vector<std::size_t> trials;
    for (const PointShape& s : shapes) trials.push_back(s.trials);
    return trials;
  }

  const RunOptions& options;
  const Clock::time_point start = Clock::now();
  const std::string started_utc = utc_now();
  const Scenario scenario;
  const SweepSpec sweep;
  const std::vector<std::string> keys;
  const json identity;
  const RunStamp stamp;  ///< of every unit of the run
  const std::vector<std::size_t> mine;
  const PointReader read_point;
  const std::vector<PointShape> shapes;  ///< of mine[i], which is point i
  const std::vector<std::size_t> point_trials;
  const fs::path out;
  RunFolder run_folder;
  RunReport report;
};

/// The threads of a local run's or a shard's arena: options.threads, or every core.
int arena_threads(const RunOptions& options) {
  return options.threads > 0 ? options.threads : tbb::info::default_concurrency();
}

RunReport Run::shard() {
  run_folder.prepare_units();
  const std::vector<Unit> units =
      shard_units(plan_units(mine, point_trials, options.unit_trials, stamp), options.shard, options.shards);
  if (options.resume) refuse_foreign_unit_files(out, units);
  std::vector<Unit> todo;
  std::size_t total_trials = 0;
  for (const Unit& u : units) {
    if (options.resume && unit_written(out, u)) {
      ++report.units_resumed;
    } else {
      todo.push_back(u);
      total_trials += u.count;
    }
  }
  tbb::task_arena arena(arena_threads(options));
  arena.initialize();
  report.threads = arena.max_concurrency();
  Progress progress(options.progress, options.log != nullptr ? options.log : &std::cerr, total_trials, options.stop);
  CurrentPoint point(read_point);
  for (const Unit& u : todo) {
    write_file_atomically(unit_file(out, u),
                          compute_unit(point.scenario(u.point), point.engine(u.point), u, arena, &progress));
    ++report.units_run;
    report.trials_run += u.count;
  }
  json manifest = finish({}, report.threads, true);
  manifest["outputs"] = {kRunFile, kScenarioCopy, "units/"};
  manifest["units_in_folder"] = all_unit_files(out).size();
  manifest["units_run_now"] = report.units_run;
  manifest["units_resumed"] = report.units_resumed;
  run_folder.write_manifest(manifest);
  return report;
}

RunReport Run::coordinator(const std::function<bool(std::size_t)>& is_done) {
  UnitTransport& transport = *options.transport;
  run_folder.prepare_units();
  std::vector<std::size_t> pending_points, pending_trials;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (!is_done(mine[i])) pending_points.push_back(mine[i]), pending_trials.push_back(point_trials[i]);
  }
  const std::vector<Unit> plan = plan_units(pending_points, pending_trials, options.unit_trials, stamp);
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> index_of;
  std::vector<bool> arrived(plan.size(), false);
  std::vector<std::size_t> order;
  std::size_t total_trials = 0;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    index_of[{plan[k].point, plan[k].first}] = k;
    total_trials += plan[k].count;
    if (options.resume && unit_written(out, plan[k])) {
      arrived[k] = true;
      ++report.units_resumed;
    } else {
      order.push_back(k);
    }
  }
  report.threads = transport.size() * distributed_threads(options);
  std::ostream& log = options.log != nullptr ? *options.log : std::cerr;
  Progress progress(options.progress, &log, total_trials, options.stop);
  Dispenser dispenser(order, plan.size());
  // Two units in flight per worker, so that it need not wait for the next. A worker is told to
  // stop once every unit has arrived: until then a unit may be handed out again.
  const int workers = transport.size() - 1;
  std::vector<WorkerState> state(static_cast<std::size_t>(transport.size()));
  const auto hand_out = [&](int worker) {
    WorkerState& w = state[static_cast<std::size_t>(worker)];
    if (w.silent || w.stopped) return;
    if (const std::optional<std::size_t> k = dispenser.next()) {
      transport.send_unit(worker, plan[*k]);
      if (w.held.empty()) w.owing_since = Clock::now();
      w.held.push_back(*k);
    } else if (w.held.empty() && dispenser.finished()) {
      transport.send_unit(worker, std::nullopt);
      w.stopped = true;
    }
  };
  for (int w = 1; w <= workers; ++w) hand_out(w), hand_out(w);
  LocalWorker local(plan, read_point, dispenser, distributed_threads(options));

  std::size_t cursor = 0;  // the next unit to fold
  std::optional<PointFolder> folder;
  std::size_t ordinal = 0;
  const auto fold_ready = [&](const std::string* bytes_in_hand, std::size_t index_in_hand) {
    while (cursor < plan.size() && arrived[cursor]) {
      const Unit& u = plan[cursor];
      const SweepPoint point = sweep_point(sweep, u.point);
      if (u.first == 0) {
        progress.start_point(point, ordinal++, pending_points.size());
        folder.emplace(out, point, keys, shapes[u.point].per_trial_csv, stamp);  // not sharded: mine[i] == i
      }
      const fs::path file = unit_file(out, u);
      if (bytes_in_hand != nullptr && index_in_hand == cursor) {
        folder->add_unit(*bytes_in_hand, file.string(), &progress);
      } else {
        folder->add_unit(read_unit_bytes(file), file.string(), &progress);
      }
      if (u.first + u.count == u.point_trials) {
        const double wall_s = folder->finish(0);
        remove_units(out, u.point);
        ++report.points_run;
        report.trials_run += folder->trials();
        progress.point_done(wall_s, folder->trials());
        if (options.on_point) options.on_point(point, folder->accumulator());
        folder.reset();
      }
      ++cursor;
    }
  };
  std::vector<std::size_t> units_by_process(static_cast<std::size_t>(transport.size()), 0);
  double slowest_unit_s = 0.0;  // the longest any unit has taken to compute
  const auto receive = [&](const std::string& bytes, int from) {
    const std::string where = "a unit from process " + std::to_string(from);
    Unit u;
    try {
      u = UnitDecoder(bytes, where).unit();
    } catch (const UnitError& e) {
      throw RunError(e.what());
    }
    const auto it = index_of.find({u.point, u.first});
    if (it == index_of.end()) {
      throw RunError(where + " that no process was given (point " + std::to_string(u.point) + ", trial " +
                     std::to_string(u.first) + ")");
    }
    const std::size_t k = it->second;
    if (const std::string why = unit_mismatch(u, plan[k]); !why.empty()) throw RunError(where + ": " + why);
    if (from > 0) {
      WorkerState& w = state[static_cast<std::size_t>(from)];
      const auto held = std::find(w.held.begin(), w.held.end(), k);
      if (held == w.held.end()) throw RunError(where + ": a unit it was not given");
      w.held.erase(held);
      w.owing_since = Clock::now();
      w.silent = false;
    }
    slowest_unit_s = std::max(slowest_unit_s, u.wall_time_s);
    if (arrived[k]) return;  // a unit handed out twice: the first result is the one kept
    ++units_by_process[static_cast<std::size_t>(from)];
    write_file_atomically(unit_file(out, u), bytes);
    arrived[k] = true;
    dispenser.arrived(k);
    ++report.units_run;
    fold_ready(&bytes, k);
  };
  // A worker that has owed a unit for much longer than any unit takes is presumed stopped (a
  // SIGSTOP, a hung node): its units go to the others. Not before a unit has come back, which
  // gives the measure; a worker that answers later is one again, its late units ignored.
  const auto silence_timeout_s = [&] { return std::max(options.unit_timeout_s, kSilenceFactor * slowest_unit_s); };
  const auto hand_on_units_of_silent = [&] {
    if (slowest_unit_s <= 0.0) return;
    const double timeout = silence_timeout_s();
    for (int worker = 1; worker <= workers; ++worker) {
      WorkerState& w = state[static_cast<std::size_t>(worker)];
      if (w.silent || w.held.empty() || seconds_since(w.owing_since) < timeout) continue;
      w.silent = true;
      log << "mgtcal: process " << worker << " has not answered for " << std::lround(seconds_since(w.owing_since))
          << " s; its " << w.held.size() << " unit(s) go to the other processes\n"
          << std::flush;
      for (std::size_t k : w.held) dispenser.again(k);
    }
  };
  const auto poll = [&] {
    bool busy = false;
    while (std::optional<std::pair<int, std::string>> r = transport.poll_result()) {
      receive(r->second, r->first);
      hand_out(r->first);
      busy = true;
    }
    while (std::optional<std::string> bytes = local.take()) {
      receive(*bytes, 0);
      busy = true;
    }
    hand_on_units_of_silent();
    for (int w = 1; w <= workers; ++w) {
      if (state[static_cast<std::size_t>(w)].held.empty()) hand_out(w);
    }
    return busy;
  };
  fold_ready(nullptr, 0);  // units an interrupted run left
  auto idle_wait = kFirstPause;
  const auto pause_unless = [&](bool busy) {
    idle_wait = busy ? kFirstPause : std::min(2 * idle_wait, kLastPause);
    if (!busy) std::this_thread::sleep_for(idle_wait);
  };
  while (cursor < plan.size()) pause_unless(poll());
  // How many units each process computed (process 0's second thread included), for the record.
  const json threads = {{"processes", transport.size()},
                        {"threads_per_process", distributed_threads(options)},
                        {"units_by_process", units_by_process}};
  run_folder.write_manifest(finish(mine, threads, false));
  // The run is written; each worker is told to stop once it has sent what it holds (ignored now).
  // One presumed stopped has the silence timeout again to answer; one that does not (stopped for
  // good) is a SilentProcessError, on which the caller ends every process: MPI's finalisation
  // would wait for it for ever.
  const auto written = Clock::now();
  bool told = false;
  while (std::any_of(state.begin() + 1, state.end(), [](const WorkerState& w) { return !w.stopped; })) {
    std::string silent;
    for (int w = 1; w <= workers; ++w) {
      if (state[static_cast<std::size_t>(w)].silent) silent += (silent.empty() ? "" : ", ") + std::to_string(w);
    }
    if (!silent.empty() && !told) {
      log << "mgtcal: every unit is written (results in " << out.string() << "); waiting for process(es) " << silent
          << ", presumed stopped, to end (the results do not change)\n"
          << std::flush;
      told = true;
    }
    if (!silent.empty() && seconds_since(written) > silence_timeout_s()) {
      throw SilentProcessError("every unit is written and the results are complete in " + out.string() +
                               ", but process(es) " + silent + " of " + std::to_string(transport.size()) +
                               " did not answer for another " + std::to_string(std::lround(silence_timeout_s())) +
                               " s (stopped?): ending every process");
    }
    pause_unless(poll());
  }
  return report;
}

RunReport Run::local(const std::function<bool(std::size_t)>& is_done) {
  std::size_t total_trials = 0;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (!is_done(mine[i])) total_trials += point_trials[i];
  }
  tbb::task_arena arena(arena_threads(options));
  arena.initialize();
  report.threads = arena.max_concurrency();
  Progress progress(options.progress, options.log != nullptr ? options.log : &std::cerr, total_trials, options.stop);
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const SweepPoint point = sweep_point(sweep, mine[i]);
    if (is_done(mine[i])) continue;
    progress.start_point(point, i, mine.size());
    const PointAccumulator acc = run_point(read_point(mine[i]), point, keys, out, stamp, arena, &progress);
    ++report.points_run;
    report.trials_run += acc.trials();
    if (options.on_point) options.on_point(point, acc);
  }
  run_folder.write_manifest(finish(mine, report.threads, false));
  return report;
}

}  // namespace

RunReport run_scenario(const Scenario& file_scenario, const RunOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw RunError("run options: " + problem);
  if (options.sweep && file_scenario.sweep.axes.empty()) throw RunError(file_scenario.file + " has no sweep section");
  // The run copies the file's text into its folder and reads sweep points from it.
  if (file_scenario.source == nullptr) throw RunError("a scenario to run must be read from text (parse_scenario)");
  // The scenario with the options' overrides, as every point gets them.
  Scenario scenario = point_scenario(file_scenario, SweepPoint{}, options);
  SweepSpec sweep = effective_sweep(scenario, options.sweep);
  if (scenario.per_trial_csv) {
    const std::string problem = limits::per_trial_problem(scenario.trials, point_count(sweep));
    if (!problem.empty()) throw RunError(problem);
  }
  const bool distributed = options.transport != nullptr;
  if (distributed) {
    const json identity = shard_identity(scenario, options);
    if (options.transport->rank() > 0) return run_worker(*options.transport, file_scenario, options, sweep, identity);
    // Every process computes this run, checked before the folder is touched.
    check_processes(*options.transport, identity);
  }

  Run run(file_scenario, options, std::move(scenario), std::move(sweep));
  if (options.shards > 1) return run.shard();
  const std::vector<std::size_t> done =
      options.resume ? run.run_folder.finished_points(run.mine) : std::vector<std::size_t>{};
  const auto is_done = [&](std::size_t p) { return std::find(done.begin(), done.end(), p) != done.end(); };
  run.report.points_resumed = done.size();
  return distributed ? run.coordinator(is_done) : run.local(is_done);
}

void merge_runs(const std::vector<fs::path>& shard_dirs, const fs::path& out, bool force) {
  const auto start = Clock::now();
  const std::string started_utc = utc_now();
  if (shard_dirs.empty()) throw RunError("merge needs at least one folder");
  for (const fs::path& dir : shard_dirs) {
    if (fs::exists(out) && fs::equivalent(dir, out)) throw RunError("the merged output cannot be one of the shards");
  }
  const fs::path first_run_file = shard_dirs.front() / kRunFile;
  const json identity = whole_run_identity(read_json(first_run_file));
  const RunStamp stamp = run_stamp(identity, first_run_file);
  const auto points = json_value<std::size_t>(identity, "points", first_run_file);
  if (points > limits::kMaxSweepPoints) throw RunError(first_run_file.string() + ": points: too many");
  std::vector<fs::path> owner(points);
  std::vector<std::vector<fs::path>> units(points);
  json threads = json::array();
  for (const fs::path& dir : shard_dirs) {
    if (whole_run_identity(read_json(dir / kRunFile)) != identity) {
      throw RunError(dir.string() + " is a shard of another run than " + shard_dirs.front().string() +
                     " (scenario, trials, seed or sweep differ)");
    }
    // The merge reads the scenario from the first folder: each copy must be the text its run.json names.
    if (text_hash(read_scenario_copy(dir)) != json_value<std::string>(identity, "scenario_hash", dir / kRunFile)) {
      throw RunError((dir / kScenarioCopy).string() +
                     " is not the scenario of its run (its hash is not run.json's "
                     "scenario_hash): edited after the run?");
    }
    threads.push_back(json_value<json>(read_json(dir / kManifestFile), "threads", dir / kManifestFile));
    for (std::size_t p = 0; p < points; ++p) {
      if (!fs::exists(point_file(dir, p, ".json"))) continue;
      if (!owner[p].empty()) {
        throw RunError("sweep point " + std::to_string(p) + " is in both " + owner[p].string() + " and " +
                       dir.string());
      }
      owner[p] = dir;
    }
    for (const fs::path& f : all_unit_files(dir)) {
      std::size_t p = 0;
      try {
        p = unit_file_point(f);
      } catch (const UnitError& e) {
        throw RunError(e.what());
      }
      if (p >= points)
        throw RunError(f.string() + ": a unit of sweep point " + std::to_string(p) + ", which the run does not have");
      units[p].push_back(f);
    }
  }
  // Each point once: as a finished point, or as units that cover its trials exactly.
  for (std::size_t p = 0; p < points; ++p) {
    if (!owner[p].empty() && !units[p].empty()) {
      throw RunError("sweep point " + std::to_string(p) + " is finished in " + owner[p].string() +
                     " and has units in " + units[p].front().parent_path().parent_path().string());
    }
    if (owner[p].empty() && units[p].empty())
      throw RunError("sweep point " + std::to_string(p) + " is in none of the folders");
    if (units[p].empty()) continue;
    std::sort(units[p].begin(), units[p].end(),
              [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
    std::size_t next = 0, total = 0;
    std::uint64_t layout_hash = 0;
    for (const fs::path& f : units[p]) {
      // Each unit checked whole before anything is written: a refused merge leaves --out alone.
      Unit u;
      try {
        u = read_unit_file(f);
      } catch (const UnitError& e) {
        throw RunError(e.what());
      }
      if (const std::string why = run_mismatch(u, stamp); !why.empty()) throw RunError(f.string() + ": " + why);
      if (next == 0) total = u.point_trials, layout_hash = u.layout_hash;
      if (u.point != p || u.point_trials != total)
        throw RunError(f.string() + ": a unit of another point or trial count");
      if (u.layout_hash != layout_hash)
        throw RunError(f.string() + ": a unit of another metric layout than " + units[p].front().string());
      if (u.first < next)
        throw RunError("trials " + std::to_string(u.first) + ".. of sweep point " + std::to_string(p) +
                       " are in more than one unit (" + f.string() + ")");
      if (u.first > next)
        throw RunError("trials " + std::to_string(next) + ".." + std::to_string(u.first - 1) + " of sweep point " +
                       std::to_string(p) + " are in none of the folders");
      next = u.first + u.count;
    }
    if (next != total)
      throw RunError("trials " + std::to_string(next) + ".." + std::to_string(total - 1) + " of sweep point " +
                     std::to_string(p) + " are in none of the folders");
  }
  const fs::path first_manifest_file = shard_dirs.front() / kManifestFile;
  const json first_scenario = json_value<json>(read_json(first_manifest_file), "scenario", first_manifest_file);
  Scenario scenario = parse_scenario(read_scenario_copy(shard_dirs.front()),
                                     json_value<std::string>(first_scenario, "file", first_manifest_file));
  scenario.per_trial_csv = json_value<bool>(identity, "per_trial_csv", first_run_file);
  const bool swept = json_value<bool>(identity, "sweep", first_run_file);
  const SweepSpec sweep = effective_sweep(scenario, swept);
  const std::vector<std::string> keys = axis_keys(scenario, swept);
  RunFolder run_folder(out);
  run_folder.prepare(identity, scenario.source->text, false, force);
  std::vector<std::size_t> all(points);
  for (std::size_t p = 0; p < points; ++p) {
    all[p] = p;
    if (!units[p].empty()) {
      PointFolder folder(out, sweep_point(sweep, p), keys, scenario.per_trial_csv, stamp);
      try {
        for (const fs::path& f : units[p]) folder.add_unit(read_unit_bytes(f), f.string(), nullptr);
      } catch (const UnitError& e) {
        throw RunError(e.what());
      }
      folder.finish(0);
      continue;
    }
    const std::string prefix = point_file("", p, ".").filename().string();
    for (const auto& entry : fs::directory_iterator(owner[p] / "points")) {
      const std::string name = entry.path().filename().string();
      if (name.compare(0, prefix.size(), prefix) == 0 && name.find(".tmp-") == std::string::npos) {
        copy_file_atomically(entry.path(), out / "points" / name);
      }
    }
  }
  run_folder.write_combined(all, scenario.per_trial_csv);
  const Invocation invocation{"merge", started_utc, seconds_since(start), threads, 0, 0};
  run_folder.write_manifest(run_folder.manifest(scenario, identity, all, invocation));
}

}  // namespace mgtcal::experiment
