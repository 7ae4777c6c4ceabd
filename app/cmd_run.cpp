// `mgtcal run FILE`: the scenario's Monte-Carlo trials (its sweep section unused), a summary
// table on stdout, the statistics in the output folder.
#include <memory>

#include "app/commands.hpp"
#include "app/run_command.hpp"

namespace mgtcal::cli {

void add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scenario's Monte-Carlo trials and print a summary table");
  add_run_options(cmd, options.get());
  cmd->callback([options] { execute_run(*options, false); });
}

}  // namespace mgtcal::cli
