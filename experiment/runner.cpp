#include "experiment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include "experiment/limits.hpp"
#include "experiment/outputs.hpp"
#include "experiment/scoring.hpp"
#include "sim/generator.hpp"

namespace mgtcal::experiment {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr const char* kRunFile = "run.json";
constexpr const char* kManifestFile = "manifest.json";
constexpr const char* kScenarioCopy = "scenario.yaml";
constexpr const char* kLockFile = ".lock";
// Files that combine the points' files of the same suffix.
const std::vector<std::pair<std::string, std::string>> kCombined = {
    {".summary.csv", "summary.csv"}, {".failures.csv", "failures.csv"}, {".timing.csv", "timing.csv"}};
const std::pair<std::string, std::string> kTrialsCombined = {".trials.csv", "trials.csv"};

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::ostringstream out;
  out << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
  return out.str();
}

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  std::ostringstream out;
  out << s / 3600 << ':' << std::setw(2) << std::setfill('0') << (s / 60) % 60 << ':' << std::setw(2) << s % 60;
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Progress

class Progress {
 public:
  Progress(ProgressStyle style, std::ostream* out, std::size_t total_trials)
      : style_(style), out_(out), total_(total_trials), start_(Clock::now()), last_(start_) {
    if (style_ == ProgressStyle::Auto) {
      style_ = out_ == &std::cerr && ::isatty(::fileno(stderr)) ? ProgressStyle::Bar : ProgressStyle::Lines;
    }
  }

  void start_point(const SweepPoint& point, std::size_t ordinal, std::size_t count) {
    point_text_ = "point " + std::to_string(ordinal + 1) + "/" + std::to_string(count);
    if (style_ == ProgressStyle::Lines && count > 1) {
      std::string labels;
      for (const auto& l : point.labels) labels += (labels.empty() ? "" : ", ") + l;
      *out_ << "mgtcal: " << point_text_ << " (sweep point " << point.index << ": " << labels << ")\n" << std::flush;
    }
  }

  void trial_done() {
    ++done_;
    const double since_last = seconds_since(last_);
    const bool due = (style_ == ProgressStyle::Bar && since_last > 0.1) || (style_ == ProgressStyle::Lines && since_last > 10.0);
    if (due || (style_ == ProgressStyle::Bar && done_ == total_)) {
      last_ = Clock::now();
      print();
    }
  }

  void point_done(double wall_s, std::size_t trials) {
    if (style_ == ProgressStyle::Quiet) return;
    if (style_ == ProgressStyle::Bar) *out_ << "\n";
    *out_ << "mgtcal: " << point_text_ << " done: " << trials << " trials in " << std::fixed << std::setprecision(1)
          << wall_s << " s\n"
          << std::defaultfloat << std::flush;
  }

 private:
  void print() {
    const double elapsed = seconds_since(start_);
    const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
    const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
    const double fraction = total_ == 0 ? 1.0 : static_cast<double>(done_) / static_cast<double>(total_);
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << 100.0 * fraction << "%  " << done_ << "/" << total_ << " trials  "
         << rate << " trials/s  " << clock_text(left) << " left  " << point_text_;
    if (style_ == ProgressStyle::Bar) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(fraction * kWidth);
      *out_ << "\r[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] " << line.str() << std::flush;
    } else {
      *out_ << "mgtcal: " << line.str() << "\n" << std::flush;
    }
  }

  ProgressStyle style_;
  std::ostream* out_;
  std::size_t total_;
  std::size_t done_ = 0;
  Clock::time_point start_;
  Clock::time_point last_;
  std::string point_text_;
};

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
          {"scenario_hash", text_hash(s.source_text)},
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

std::string json_text(const json& j) { return j.dump(2) + "\n"; }

/// A JSON file of an output folder; a missing or corrupt one is a RunError naming it.
json read_json(const fs::path& file) {
  if (!fs::exists(file)) throw RunError(file.string() + " is missing: not a finished mgtcal run");
  const json j = json::parse(read_file(file), nullptr, false);
  if (!j.is_object()) throw RunError(file.string() + " is not a JSON object (an interrupted or damaged run?)");
  return j;
}

/// `key` of a JSON file's object, as T; a missing or mistyped value is a RunError naming the file.
template <class T>
T json_value(const json& j, const char* key, const fs::path& file) {
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw RunError(file.string() + ": " + key + ": " + e.what());
  }
}

bool is_temporary(const fs::path& p) { return p.filename().string().find(".tmp-") != std::string::npos; }

/// The folder's entries but the lock.
std::vector<fs::path> folder_entries(const fs::path& out) {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(out)) {
    if (entry.path().filename() != kLockFile) entries.push_back(entry.path());
  }
  return entries;
}

/// Readies `out` (locked by the caller) for a run with `identity`. A resume needs the same run
/// there; otherwise the folder must be empty, or hold an mgtcal run and `force` be given, and
/// then its contents go first, so that the folder never mixes two runs' files. The manifest is
/// removed before anything else is written: a folder with a manifest is a finished run.
void prepare_folder(const fs::path& out, const json& identity, const Scenario& s, bool resume, bool force) {
  const fs::path run_file = out / kRunFile;
  if (resume) {
    if (!fs::exists(run_file)) throw RunError(out.string() + " holds no run to resume (no " + kRunFile + ")");
    if (read_json(run_file) != identity) {
      throw RunError(out.string() + " holds a different run (scenario, trials, seed, sweep or shard differ); "
                     "resume it with the same settings or use another --out");
    }
  } else if (!folder_entries(out).empty()) {
    if (!force) {
      throw RunError(out.string() + " is not empty; use --resume to continue the run it holds, --force to replace "
                     "it, or another --out");
    }
    if (!fs::exists(run_file)) throw RunError(out.string() + " holds files that are not an mgtcal run; not replacing them");
    for (const fs::path& entry : folder_entries(out)) fs::remove_all(entry);
  }
  fs::remove(out / kManifestFile);
  std::error_code error;
  fs::create_directories(out / "points", error);
  if (error) throw RunError("cannot create " + (out / "points").string() + ": " + error.message());
  // Leftovers of an interrupted run of this process or another: temporary files.
  for (const fs::path& folder : {out, out / "points"}) {
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (is_temporary(entry.path())) fs::remove(entry.path());
    }
  }
  write_file_atomically(run_file, json_text(identity));
  write_file_atomically(out / kScenarioCopy, s.source_text);
}

/// Creates `out` and takes its lock for the rest of the run.
FolderLock lock_folder(const fs::path& out) {
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw RunError("cannot create " + out.string() + ": " + error.message());
  try {
    return FolderLock(out / kLockFile);
  } catch (const FolderLockBusy& e) {
    throw RunError(std::string(e.what()) + ": another mgtcal is writing into " + out.string());
  }
}

std::vector<std::size_t> finished_points(const fs::path& out, const std::vector<std::size_t>& points) {
  std::vector<std::size_t> done;
  for (std::size_t p : points) {
    if (fs::exists(point_file(out, p, ".json"))) done.push_back(p);
  }
  return done;
}

/// What the manifest records about one invocation.
struct Invocation {
  std::string command;
  std::string started_utc;
  double wall_time_s = 0.0;
  json threads;  ///< a count, or for a merge the shards' counts
  std::size_t points_run = 0;
  std::size_t points_resumed = 0;
};

json manifest(const Scenario& s, const json& identity, const std::vector<std::size_t>& points, const fs::path& out,
              const Invocation& invocation) {
  double point_seconds = 0.0;
  std::size_t trials = 0;
  for (std::size_t p : points) {
    const fs::path file = point_file(out, p, ".json");
    const json marker = read_json(file);
    point_seconds += json_value<double>(marker, "wall_time_s", file);
    trials += json_value<std::size_t>(marker, "trials", file);
  }
  std::vector<std::string> outputs{kRunFile, kScenarioCopy, "points/"};
  for (const auto& [suffix, name] : kCombined) outputs.push_back(name);
  if (s.per_trial_csv) outputs.push_back(kTrialsCombined.second);
  return {{"program", "mgtcal"},
          {"version", MGTCAL_VERSION},
          {"command", invocation.command},
          {"scenario", {{"file", s.file}, {"name", s.name}, {"description", s.description}, {"text", s.source_text}}},
          {"run", identity},
          {"threads", invocation.threads},
          {"started_utc", invocation.started_utc},
          {"wall_time_s", invocation.wall_time_s},
          {"points_in_folder", points},
          {"points_run_now", invocation.points_run},
          {"points_resumed", invocation.points_resumed},
          {"trials_in_folder", trials},
          {"point_wall_time_s_total", point_seconds},
          {"trials_per_s", point_seconds > 0 ? static_cast<double>(trials) / point_seconds : 0.0},
          {"outputs", outputs},
          {"statistics",
           {{"sample", "over trials where the estimator converged and the value is finite"},
            {"quantiles", "exact up to 1024 values, then a 2048-bin histogram over the first 1024 values' "
                          "0.5-99.5% span widened by that span each side; error at most one bin (quantile_error)"},
            {"scoring", "each stage's estimators on the same data with the true calibration of the earlier stages; "
                        "pipelines end to end"},
            {"bound", "Cramer-Rao lower bound at the true parameters; bound_sd = sqrt(mean over trials of the "
                      "bound variance); efficiency = rmse / bound_sd"}}}};
}

void write_combined(const fs::path& out, const Scenario& s, const std::vector<std::size_t>& points) {
  for (const auto& [suffix, name] : kCombined) combine_point_files(out, points, suffix, out / name);
  if (s.per_trial_csv) combine_point_files(out, points, kTrialsCombined.first, out / kTrialsCombined.second);
}

// ---------------------------------------------------------------------------------------------
// One point

PointAccumulator run_point(const Scenario& s, const SweepPoint& point, const std::vector<std::string>& keys,
                           const fs::path& out, tbb::task_arena& arena, Progress* progress) {
  const auto start = Clock::now();
  const sim::TrialGenerator generator(s.sim);
  const EstimatorSet estimators = make_estimators(s);
  const TrialScorer scorer(s, estimators, generator);
  PointAccumulator acc;
  std::optional<AtomicFile> trials_file;
  if (s.per_trial_csv) {
    trials_file.emplace(point_file(out, point.index, kTrialsCombined.first));
    trials_file->stream() << trials_csv_header();
  }
  const auto trials = static_cast<std::size_t>(s.trials);
  std::size_t next = 0;
  const sim::StreamId base{s.seed, static_cast<std::uint32_t>(point.index), 0};
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(4 * arena.max_concurrency()),
        tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                            [&](tbb::flow_control& control) -> std::size_t {
                                              if (next == trials) control.stop();
                                              return next++;
                                            }) &
            tbb::make_filter<std::size_t, std::pair<std::size_t, TrialResult>>(
                tbb::filter_mode::parallel,
                [&](std::size_t trial) {
                  sim::StreamId id = base;
                  id.trial = trial;
                  return std::make_pair(trial, scorer.score(id));
                }) &
            tbb::make_filter<std::pair<std::size_t, TrialResult>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::pair<std::size_t, TrialResult>& r) {
                  acc.add(r.second);
                  if (trials_file) trials_file->stream() << trials_csv_rows(point.index, r.first, r.second);
                  progress->trial_done();
                }));
  });
  write_file_atomically(point_file(out, point.index, ".summary.csv"), summary_csv(keys, point, acc));
  write_file_atomically(point_file(out, point.index, ".failures.csv"), failures_csv(keys, point, acc));
  write_file_atomically(point_file(out, point.index, ".timing.csv"), timing_csv(keys, point, acc));
  if (trials_file) trials_file->commit();
  const double wall_s = seconds_since(start);
  const json marker = {{"point", point.index},        {"labels", point.labels},
                       {"trials", acc.trials()},      {"wall_time_s", wall_s},
                       {"threads", arena.max_concurrency()}, {"finished_utc", utc_now()}};
  write_file_atomically(point_file(out, point.index, ".json"), json_text(marker));
  progress->point_done(wall_s, acc.trials());
  return acc;
}

}  // namespace

std::string RunOptions::validate() const {
  if (out_dir.empty()) return "out_dir is empty";
  if (threads < 0) return "threads must not be negative";
  if (trials && *trials < 1) return "trials must be at least 1";
  if (shards < 1) return "shards must be at least 1";
  if (shard >= shards) return "shard must be below shards";
  return {};
}

Scenario point_scenario(const Scenario& scenario, const SweepPoint& point, const RunOptions& options) {
  Scenario s = point.overrides.empty() ? scenario : parse_scenario(scenario.source_text, scenario.file, point.overrides);
  if (options.trials) s.trials = *options.trials;
  if (options.seed) s.seed = *options.seed;
  if (options.per_trial_csv) s.per_trial_csv = true;
  return s;
}

RunReport run_scenario(const Scenario& file_scenario, const RunOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw RunError("run options: " + problem);
  if (options.sweep && file_scenario.sweep.axes.empty()) throw RunError(file_scenario.file + " has no sweep section");
  const auto start = Clock::now();
  const std::string started_utc = utc_now();
  const fs::path& out = options.out_dir;
  // The scenario with the options' overrides, as every point gets them.
  const Scenario scenario = point_scenario(file_scenario, SweepPoint{}, options);
  const SweepSpec sweep = effective_sweep(scenario, options.sweep);
  if (scenario.per_trial_csv) {
    const std::string problem = limits::per_trial_problem(scenario.trials, point_count(sweep));
    if (!problem.empty()) throw RunError(problem);
  }
  const std::vector<std::string> keys = axis_keys(scenario, options.sweep);
  const json identity = run_identity(scenario, options);
  const std::vector<std::size_t> mine = shard_points(point_count(sweep), options.shard, options.shards);

  // Every point reads before anything runs, so a bad sweep value stops the run at once.
  std::vector<Scenario> scenarios;
  for (std::size_t p : mine) scenarios.push_back(point_scenario(file_scenario, sweep_point(sweep, p), options));

  const FolderLock lock = lock_folder(out);
  prepare_folder(out, identity, scenario, options.resume, options.force);
  const std::vector<std::size_t> done = options.resume ? finished_points(out, mine) : std::vector<std::size_t>{};
  std::size_t total_trials = 0;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (std::find(done.begin(), done.end(), mine[i]) == done.end()) total_trials += static_cast<std::size_t>(scenarios[i].trials);
  }
  RunReport report;
  report.points_total = point_count(sweep);
  report.points_resumed = done.size();
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::info::default_concurrency());
  arena.initialize();
  report.threads = arena.max_concurrency();
  Progress progress(options.progress, options.log != nullptr ? options.log : &std::cerr, total_trials);
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const SweepPoint point = sweep_point(sweep, mine[i]);
    if (std::find(done.begin(), done.end(), mine[i]) != done.end()) continue;
    progress.start_point(point, i, mine.size());
    const PointAccumulator acc = run_point(scenarios[i], point, keys, out, arena, &progress);
    ++report.points_run;
    report.trials_run += acc.trials();
    if (options.on_point) options.on_point(point, acc);
  }
  write_combined(out, scenario, mine);
  report.wall_time_s = seconds_since(start);
  const Invocation invocation{options.command, started_utc, report.wall_time_s, report.threads, report.points_run,
                              report.points_resumed};
  write_file_atomically(out / kManifestFile, json_text(manifest(scenario, identity, mine, out, invocation)));
  return report;
}

void merge_runs(const std::vector<fs::path>& shard_dirs, const fs::path& out, bool force) {
  const auto start = Clock::now();
  const std::string started_utc = utc_now();
  if (shard_dirs.empty()) throw RunError("merge needs at least one folder");
  for (const fs::path& dir : shard_dirs) {
    if (fs::exists(out) && fs::equivalent(dir, out)) throw RunError("the merged output cannot be one of the shards");
  }
  const fs::path first_run_file = shard_dirs.front() / kRunFile;
  json identity = read_json(first_run_file);
  identity["shard"] = 0;
  identity["shards"] = 1;
  const auto points = json_value<std::size_t>(identity, "points", first_run_file);
  if (points > limits::kMaxSweepPoints) throw RunError(first_run_file.string() + ": points: too many");
  std::vector<fs::path> owner(points);
  json threads = json::array();
  for (const fs::path& dir : shard_dirs) {
    json shard = read_json(dir / kRunFile);
    shard["shard"] = 0;
    shard["shards"] = 1;
    if (shard != identity) {
      throw RunError(dir.string() + " is a shard of another run than " + shard_dirs.front().string() +
                     " (scenario, trials, seed or sweep differ)");
    }
    threads.push_back(json_value<json>(read_json(dir / kManifestFile), "threads", dir / kManifestFile));
    for (std::size_t p = 0; p < points; ++p) {
      if (!fs::exists(point_file(dir, p, ".json"))) continue;
      if (!owner[p].empty()) {
        throw RunError("sweep point " + std::to_string(p) + " is in both " + owner[p].string() + " and " + dir.string());
      }
      owner[p] = dir;
    }
  }
  for (std::size_t p = 0; p < points; ++p) {
    if (owner[p].empty()) throw RunError("sweep point " + std::to_string(p) + " is in none of the folders");
  }
  const fs::path first_manifest_file = shard_dirs.front() / kManifestFile;
  const json first_scenario = json_value<json>(read_json(first_manifest_file), "scenario", first_manifest_file);
  const Scenario scenario = parse_scenario(read_file(shard_dirs.front() / kScenarioCopy),
                                           json_value<std::string>(first_scenario, "file", first_manifest_file));
  const FolderLock lock = lock_folder(out);
  prepare_folder(out, identity, scenario, false, force);
  std::vector<std::size_t> all(points);
  for (std::size_t p = 0; p < points; ++p) {
    all[p] = p;
    const std::string prefix = point_file("", p, ".").filename().string();
    for (const auto& entry : fs::directory_iterator(owner[p] / "points")) {
      const std::string name = entry.path().filename().string();
      if (name.compare(0, prefix.size(), prefix) == 0 && name.find(".tmp-") == std::string::npos) {
        copy_file_atomically(entry.path(), out / "points" / name);
      }
    }
  }
  write_combined(out, scenario, all);
  const Invocation invocation{"merge", started_utc, seconds_since(start), threads, 0, 0};
  write_file_atomically(out / kManifestFile, json_text(manifest(scenario, identity, all, out, invocation)));
}

}  // namespace mgtcal::experiment
