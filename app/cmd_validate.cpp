// `mgtcal validate FILE...`: reads each scenario and every point of its sweep; runs nothing.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/runner.hpp"

namespace mgtcal::cli {

namespace {

void validate_file(const std::string& file) {
  try {
    const app::Scenario scenario = app::load_scenario(file);
    const std::size_t points = app::point_count(scenario.sweep);
    for (std::size_t p = 0; p < points && !scenario.sweep.axes.empty(); ++p) {
      app::point_scenario(scenario, app::sweep_point(scenario.sweep, p), app::RunOptions{});
    }
    std::cout << file << ": ok (" << scenario.trials << " trials, " << scenario.intrinsic.size() << " + "
              << scenario.inter_sensor.size() << " + " << scenario.ins.size() << " estimators, "
              << scenario.pipelines.size() << " pipeline(s), " << (scenario.sweep.axes.empty() ? 0 : points)
              << " sweep point(s))\n";
  } catch (const app::ScenarioError& e) {
    throw CommandError{kExitBadInput, e.what()};
  }
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("validate", "Check scenario files (every sweep point too) without running them");
  cmd->add_option("FILE", *files, "Scenario files")->required();
  cmd->callback([files] {
    for (const auto& f : *files) validate_file(f);
  });
}

}  // namespace mgtcal::cli
