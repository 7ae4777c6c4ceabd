#include <exception>
#include <iostream>

#include "app/commands.hpp"
#include "estimators/solver/least_squares.hpp"
#include "experiment/process.hpp"

int main(int argc, char** argv) {
  mgtcal::quiet_solver_logging(argv[0]);
  mgtcal::experiment::keep_freed_memory();
  CLI::App app{"mgtcal: Monte-Carlo calibration suite for magnetic gradient tensor systems"};
  app.require_subcommand(1);
  app.set_version_flag("--version", MGTCAL_VERSION);
  mgtcal::cli::add_field_command(app);
  mgtcal::cli::add_simulate_command(app);
  mgtcal::cli::add_run_command(app);
  mgtcal::cli::add_sweep_command(app);
  mgtcal::cli::add_validate_command(app);
  mgtcal::cli::add_merge_command(app);
  mgtcal::cli::add_calibrate_command(app);
  mgtcal::cli::add_apply_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : mgtcal::cli::kExitBadInput;
  } catch (const mgtcal::cli::CommandError& e) {
    std::cerr << "mgtcal: " << e.message << "\n";
    return e.exit_code;
  } catch (const std::exception& e) {
    std::cerr << "mgtcal: error: " << e.what() << "\n";
    return mgtcal::cli::kExitBadInput;
  }
  return mgtcal::cli::kExitOk;
}
