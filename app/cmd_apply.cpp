// `mgtcal apply`: corrects recorded readings with a calibration file.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/apply.hpp"
#include "app/commands.hpp"
#include "app/plain_csv.hpp"
#include "core/dataset_io.hpp"
#include "experiment/limits.hpp"
#include "experiment/outputs.hpp"

namespace mgtcal::cli {
namespace {

struct ApplyOptions {
  std::string calibration_file;
  std::string input;
  std::string out;
  std::string frame = "ins";
  std::size_t sensor = 1;
  bool accept_identity = false;  ///< use the identity for failed or null stages instead of refusing
};

/// Writing over an input would destroy what is being read.
void check_output_is_not_input(const ApplyOptions& o) {
  refuse_output_over_input("apply", o.out, o.input,
                           std::filesystem::is_directory(o.input) ? "input dataset" : "input file");
  refuse_output_over_input("apply", o.out, o.calibration_file, "calibration file");
  refuse_bad_output_target("apply", o.out, std::filesystem::is_directory(o.input));
}

void run_apply(const ApplyOptions& o) {
  check_output_is_not_input(o);
  try {
    std::vector<std::string> notices;
    const Calibration c = app::read_calibration_file(o.calibration_file, o.accept_identity, &notices);
    for (const auto& n : notices) std::cerr << "mgtcal: apply: " << n << "\n";
    if (std::filesystem::is_directory(o.input)) {
      const Dataset dataset = read_dataset(o.input);
      for (const auto& file : dataset_files(o.input))
        refuse_output_over_input("apply", o.out, file.string(), "input dataset file");
      experiment::write_dataset_atomically(app::apply_calibration(c, dataset, o.frame, o.input), o.out);
    } else {
      app::check_plain_target(c, o.frame, o.sensor);  // before the file is read, so these are reported first
      app::write_plain_xyz(o.out, app::apply_calibration(c, app::read_plain_xyz(o.input), o.frame, o.sensor));
    }
  } catch (const std::invalid_argument& e) {
    throw CommandError{kExitBadInput, std::string("apply: ") + e.what()};
  }
}

}  // namespace

void add_apply_command(CLI::App& app) {
  auto o = std::make_shared<ApplyOptions>();
  CLI::App* cmd = app.add_subcommand("apply", "Correct a dataset folder or a plain x,y,z CSV with a calibration");
  cmd->add_option("calibration", o->calibration_file, "Calibration JSON (from mgtcal calibrate)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("input", o->input, "Dataset folder, or a CSV of one sensor's raw x,y,z readings (nT)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--out", o->out,
                  std::string("Output dataset folder (replaced only if empty or a dataset folder holding nothing but "
                              "its own files) or CSV file") +
                      kOutputTargetHelp)
      ->required();
  cmd->add_option("--frame", o->frame, "Frame of the corrected readings: array, ins or nav (datasets only)")
      ->check(CLI::IsMember({"array", "ins", "nav"}))
      ->capture_default_str();
  cmd->add_option("--sensor", o->sensor, "For a plain CSV: which sensor's calibration to apply (1-based)")
      ->capture_default_str()
      ->check(whole_number_in_range(1, experiment::limits::kMaxSensors));
  cmd->add_flag("--accept-identity", o->accept_identity,
                "Apply the identity for a stage that failed or holds nulls (default: refuse such a calibration)");
  cmd->callback([o] { run_apply(*o); });
}

}  // namespace mgtcal::cli
