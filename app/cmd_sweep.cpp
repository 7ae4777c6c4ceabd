// `mgtcal sweep FILE`: every point of the scenario's sweep, resumable and shardable.
#include <memory>

#include "app/commands.hpp"
#include "app/run_command.hpp"

namespace mgtcal::cli {

void add_sweep_command(CLI::App& app) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run every point of a scenario's sweep section");
  add_run_options(cmd, options.get());
  cmd->add_flag("--resume", options->resume, "Continue an interrupted sweep in --out, skipping finished points");
  cmd->add_option("--shard", options->shard,
                  "Run slice i of n (0 <= i < n): points i, i+n, ...; combine the slices with mgtcal merge");
  cmd->callback([options] { execute_run(*options, true); });
}

}  // namespace mgtcal::cli
