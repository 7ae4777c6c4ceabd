// `mgtcal simulate`: one trial of the paper's scenario written as a dataset folder.
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "core/dataset_io.hpp"
#include "sim/generator.hpp"

namespace mgtcal::cli {

namespace {

struct SimulateOptions {
  std::filesystem::path out;
  std::uint32_t seed = 1;
  std::uint64_t trial = 0;
};

void run_simulate(const SimulateOptions& options) {
  const sim::TrialGenerator generator{sim::SimConfig{}};
  const Dataset dataset = generator.generate(sim::StreamId{options.seed, 0, options.trial});
  write_dataset(dataset, options.out);
  std::size_t samples = 0;
  for (const auto& e : dataset.experiments) samples += e.samples.size();
  std::cout << "wrote " << dataset.experiments.size() << " experiments (" << samples << " samples) and the truth to "
            << options.out.string() << "\n";
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Write one simulated trial of the paper's scenario as a dataset folder");
  cmd->add_option("--out", options->out, "Output dataset folder")->required();
  cmd->add_option("--seed", options->seed, "Random seed")->capture_default_str();
  cmd->add_option("--trial", options->trial, "Trial index")->capture_default_str();
  cmd->callback([options] { run_simulate(*options); });
}

}  // namespace mgtcal::cli
