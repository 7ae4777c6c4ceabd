// `mgtcal report RUN_DIR [--html] [--out DIR]`: the report of a run or sweep folder, written by
// the project's Python script (scripts/report.py, matplotlib for the figures), which this
// command runs in its place so that its exit code and messages are the command's own.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.hpp"

namespace mgtcal::cli {

namespace {

struct ReportOptions {
  std::string run_dir;
  std::string out;
  std::string trials_csv;
  bool html = false;
};

/// `name`'s value in the environment, or `fallback` when unset or empty.
std::string environment_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

[[noreturn]] void run_report_script(const ReportOptions& o) {
  // MGTCAL_REPORT_SCRIPT and MGTCAL_PYTHON: for an installed program away from its sources.
  const std::string script = environment_or("MGTCAL_REPORT_SCRIPT", MGTCAL_REPORT_SCRIPT);
  const std::string python = environment_or("MGTCAL_PYTHON", "/usr/bin/python3");
  if (!std::filesystem::exists(script)) {
    throw CommandError{kExitFailure, "report: the report script " + script +
                                         " is missing (set MGTCAL_REPORT_SCRIPT to scripts/report.py)"};
  }
  std::vector<std::string> args{python, script, o.run_dir};
  if (o.html) args.emplace_back("--html");
  if (!o.out.empty()) args.insert(args.end(), {"--out", o.out});
  if (!o.trials_csv.empty()) args.insert(args.end(), {"--trials-csv", o.trials_csv});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(python.c_str(), argv.data());
  throw CommandError{kExitFailure, "report: cannot run " + python + ": " + std::strerror(errno) +
                                       " (install python3-matplotlib, or set MGTCAL_PYTHON)"};
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cmd =
      app.add_subcommand("report",
                         "Write the report of a run or sweep folder: report.md and figures/ (and with --html one "
                         "self-contained report.html); runs scripts/report.py with /usr/bin/python3");
  cmd->add_option("RUN_DIR", options->run_dir, "Folder written by mgtcal run or mgtcal sweep")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--html", options->html,
                "Also write report.html, every figure embedded (no network needed to view it)");
  cmd->add_option("--out", options->out, "Folder for the report (default: RUN_DIR)");
  cmd->add_option("--trials-csv", options->trials_csv,
                  "The run's per-trial values (default: RUN_DIR/trials.csv, written by --per-trial): "
                  "bootstrap intervals and paired comparisons need them")
      ->check(CLI::ExistingFile);
  cmd->callback([options] { run_report_script(*options); });
}

}  // namespace mgtcal::cli
