// `mgtcal merge DIR... --out OUT`: combines the shard folders of one sweep into what a single
// run would have written.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "experiment/runner.hpp"

namespace mgtcal::cli {

namespace {

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
  bool force = false;
};

void run_merge(const MergeOptions& o) {
  std::vector<std::filesystem::path> dirs(o.dirs.begin(), o.dirs.end());
  try {
    experiment::merge_runs(dirs, o.out, o.force);
  } catch (const experiment::RunError& e) {
    throw CommandError{kExitBadInput, e.what()};
  } catch (const std::runtime_error& e) {
    throw CommandError{kExitFailure, e.what()};
  }
  std::cout << "mgtcal: merged " << dirs.size() << " folder(s) into " << o.out << "\n";
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto options = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand("merge", "Combine the shard folders of one sweep (mgtcal sweep --shard i/n)");
  cmd->add_option("DIR", options->dirs, "Shard output folders")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", options->out, "Merged output folder")->required();
  cmd->add_flag("--force", options->force, "Replace the mgtcal run that --out holds (default: refuse a folder that is not empty)");
  cmd->callback([options] { run_merge(*options); });
}

}  // namespace mgtcal::cli
