#include "experiment/run_folder.hpp"

#include <algorithm>
#include <regex>

#include "core/input_file.hpp"
#include "experiment/limits.hpp"
#include "experiment/outputs.hpp"
#include "experiment/units.hpp"

namespace mgtcal::experiment {

using nlohmann::json;

namespace {

// Files that combine the points' files of the same suffix.
const std::vector<std::pair<std::string, std::string>> kCombined = {
    {".summary.csv", "summary.csv"}, {".failures.csv", "failures.csv"}, {".timing.csv", "timing.csv"}};

/// `name` without AtomicFile's temporary tail (`.tmp-` and a random or, from older versions, a
/// process id tail); `*temporary` says whether it had one.
std::string without_temporary_tail(const std::string& name, bool* temporary) {
  static const std::regex tail(R"(\.tmp-[0-9A-Za-z]+$)");
  std::smatch m;
  *temporary = std::regex_search(name, m, tail);
  return *temporary ? name.substr(0, static_cast<std::size_t>(m.position(0))) : name;
}

/// Whether `name`, in the subfolder `where` of an output folder ("" its top), is a file that a
/// run writes there.
bool is_run_file(const std::string& where, const std::string& name) {
  if (where.empty()) {
    std::vector<std::string> names{kRunFile, kScenarioCopy, kManifestFile, kLockFile, kTrialsCombined.second};
    for (const auto& [suffix, combined] : kCombined) names.push_back(combined);
    return std::find(names.begin(), names.end(), name) != names.end();
  }
  if (where == "points") {
    // point_ and at least six digits (point_file), then one of a point's suffixes.
    std::vector<std::string> suffixes{".json", kTrialsCombined.first};
    for (const auto& [suffix, combined] : kCombined) suffixes.push_back(suffix);
    const std::size_t end = name.find_first_not_of("0123456789", 6);
    if (name.rfind("point_", 0) != 0 || end == std::string::npos || end < 12) return false;
    return std::find(suffixes.begin(), suffixes.end(), name.substr(end)) != suffixes.end();
  }
  if (where == units_folder("").filename().string()) {
    try {
      unit_file_point(name);
      return true;
    } catch (const UnitError&) {
      return false;
    }
  }
  return false;
}

/// The text of a JSON file of an output folder; a folder, a FIFO, a device or a file beyond
/// kMaxRunJsonBytes is a RunError naming it.
std::string run_json_text(const fs::path& file) {
  try {
    return read_input_file(file, kMaxRunJsonBytes);
  } catch (const InputFileError& e) {
    throw RunError(e.what());
  }
}

/// Whether `file` is a run.json that mgtcal wrote: the identity of a run (run_identity).
bool is_run_identity_file(const fs::path& file) {
  if (!fs::is_regular_file(fs::symlink_status(file))) return false;
  const json j = json::parse(run_json_text(file), nullptr, false);
  return j.is_object() && j.contains("program") && j["program"] == "mgtcal" && j.contains("scenario_hash") &&
         j["scenario_hash"].is_string() && j.contains("seed") && j["seed"].is_number_unsigned() &&
         j.contains("trials") && j["trials"].is_number_unsigned() && j.contains("points") &&
         j["points"].is_number_unsigned();
}

/// The folder's entries but the lock.
std::vector<fs::path> folder_entries(const fs::path& out) {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(out)) {
    if (entry.path().filename() != kLockFile) entries.push_back(entry.path());
  }
  return entries;
}

/// The files of the mgtcal run that `out` holds, which --force replaces: `out` must hold a run's
/// own run.json and nothing but files of a run's layout (and their temporaries), or it may hold
/// the user's files and a RunError refuses it, naming what is foreign.
std::vector<fs::path> replaceable_run_files(const fs::path& out) {
  if (!is_run_identity_file(out / kRunFile)) {
    throw RunError(out.string() + " holds files that are not an mgtcal run (no run.json of one); not replacing them");
  }
  const auto foreign = [&](const fs::path& entry) {
    return RunError(out.string() + " holds " + entry.lexically_relative(out).string() +
                    ", which is not a file of an mgtcal run; --force replaces only a run's own files (move it out "
                    "of the folder, or use another --out)");
  };
  const auto is_own = [](const fs::path& entry, const std::string& where) {
    bool temporary = false;
    const std::string name = without_temporary_tail(entry.filename().string(), &temporary);
    return fs::is_regular_file(fs::symlink_status(entry)) && is_run_file(where, name);
  };
  std::vector<fs::path> files;
  for (const fs::path& entry : folder_entries(out)) {
    const std::string name = entry.filename().string();
    if (fs::is_directory(fs::symlink_status(entry)) && (name == "points" || name == units_folder("").filename())) {
      for (const auto& inner : fs::directory_iterator(entry)) {
        if (!is_own(inner.path(), name)) throw foreign(inner.path());
        files.push_back(inner.path());
      }
    } else if (!is_own(entry, "")) {
      throw foreign(entry);
    }
    files.push_back(entry);  // a subfolder after its files, so that it is empty when removed
  }
  return files;
}

/// Removes the temporaries of a run's files that an interrupted run left in `folder` (the top of
/// `out`, its points or its units): only names of the run's layout, in a folder that is a run's.
void remove_leftover_temporaries(const fs::path& out, const std::string& where) {
  for (const auto& entry : fs::directory_iterator(where.empty() ? out : out / where)) {
    bool temporary = false;
    const std::string name = without_temporary_tail(entry.path().filename().string(), &temporary);
    if (temporary && is_run_file(where, name) && fs::is_regular_file(fs::symlink_status(entry.path()))) {
      fs::remove(entry.path());
    }
  }
}

/// Creates `out` and takes its lock.
FolderLock lock_folder(const fs::path& out) {
  std::error_code error;
  fs::create_directories(output_target(out, OutputKind::Folder), error);
  if (error) throw IoError("cannot create " + out.string(), error.value());
  try {
    return FolderLock(out / kLockFile);
  } catch (const FolderLockBusy& e) {
    throw RunError(std::string(e.what()) + ": another mgtcal is writing into " + out.string());
  }
}

}  // namespace

std::string json_text(const json& j) { return j.dump(2) + "\n"; }

json read_json(const fs::path& file) {
  if (!fs::exists(file)) throw RunError(file.string() + " is missing: not a finished mgtcal run");
  const json j = json::parse(run_json_text(file), nullptr, false);
  if (!j.is_object()) throw RunError(file.string() + " is not a JSON object (an interrupted or damaged run?)");
  return j;
}

std::string read_scenario_copy(const fs::path& out) {
  const fs::path file = out / kScenarioCopy;
  if (!fs::exists(fs::symlink_status(file))) throw RunError(file.string() + " is missing: not an mgtcal run");
  try {
    return read_input_file(file, limits::kMaxScenarioBytes);
  } catch (const InputFileError& e) {
    throw RunError(e.what());
  }
}

RunFolder::RunFolder(fs::path out) : out_(std::move(out)), lock_(lock_folder(out_)) {}

void RunFolder::prepare(const json& identity, const std::string& scenario_text, bool resume, bool force) const {
  const fs::path run_file = out_ / kRunFile;
  if (resume) {
    if (!fs::exists(run_file)) throw RunError(out_.string() + " holds no run to resume (no " + kRunFile + ")");
    if (read_json(run_file) != identity) {
      throw RunError(out_.string() +
                     " holds a different run (scenario, trials, seed, sweep or shard differ); "
                     "resume it with the same settings or use another --out");
    }
  } else if (!folder_entries(out_).empty()) {
    if (!force) {
      throw RunError(out_.string() +
                     " is not empty; use --resume to continue the run it holds, --force to replace "
                     "it, or another --out");
    }
    for (const fs::path& entry : replaceable_run_files(out_)) fs::remove(entry);
  }
  fs::remove(out_ / kManifestFile);
  std::error_code error;
  fs::create_directories(out_ / "points", error);
  if (error) throw IoError("cannot create " + (out_ / "points").string(), error.value());
  for (const std::string where : {"", "points"}) remove_leftover_temporaries(out_, where);
  write_file_atomically(run_file, json_text(identity));
  write_file_atomically(out_ / kScenarioCopy, scenario_text);
}

void RunFolder::prepare_units() const {
  std::error_code error;
  fs::create_directories(units_folder(out_), error);
  if (error) throw IoError("cannot create " + units_folder(out_).string(), error.value());
  remove_leftover_temporaries(out_, units_folder("").filename().string());
}

std::vector<std::size_t> RunFolder::finished_points(const std::vector<std::size_t>& points) const {
  std::vector<std::size_t> done;
  for (std::size_t p : points) {
    if (fs::exists(point_file(out_, p, ".json"))) done.push_back(p);
  }
  return done;
}

void RunFolder::write_combined(const std::vector<std::size_t>& points, bool per_trial_csv) const {
  for (const auto& [suffix, name] : kCombined) combine_point_files(out_, points, suffix, out_ / name);
  if (per_trial_csv) combine_point_files(out_, points, kTrialsCombined.first, out_ / kTrialsCombined.second);
}

json RunFolder::manifest(const Scenario& s, const json& identity, const std::vector<std::size_t>& points,
                         const Invocation& invocation) const {
  double point_seconds = 0.0;
  std::size_t trials = 0;
  for (std::size_t p : points) {
    const fs::path file = point_file(out_, p, ".json");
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
          {"scenario", {{"file", s.file}, {"name", s.name}, {"description", s.description}, {"text", s.source->text}}},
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
            {"quantiles",
             "exact up to 1024 values, then a 2048-bin histogram over the first 1024 values' "
             "0.5-99.5% span widened by that span each side; error at most one bin (quantile_error)"},
            {"scoring",
             "each stage's estimators on the same data with the true calibration of the earlier stages; "
             "pipelines end to end"},
            {"bound",
             "Cramer-Rao lower bound at the true parameters; bound_sd = sqrt(mean over trials of the "
             "bound variance); efficiency = rmse / bound_sd"}}}};
}

void RunFolder::write_manifest(const json& manifest) const {
  write_file_atomically(out_ / kManifestFile, json_text(manifest));
}

}  // namespace mgtcal::experiment
