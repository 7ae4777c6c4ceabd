// `mgtcal sweep FILE`: every point of the scenario's sweep, resumable and shardable (app/run_command.cpp).
#include <memory>

#include "app/commands.hpp"
#include "app/run_command.hpp"

namespace mgtcal::cli {

void add_sweep_command(CLI::App& app) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run every point of a scenario's sweep section");
  add_run_options(cmd, options.get());
  cmd->callback([options] { execute_run(*options, true); });
}

}  // namespace mgtcal::cli
