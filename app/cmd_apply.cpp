// `mgtcal apply`: corrects recorded readings with a calibration file.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/plain_csv.hpp"
#include "core/dataset_io.hpp"

namespace mgtcal::cli {
namespace {

struct ApplyOptions {
  std::string calibration_file;
  std::string input;
  std::string out;
  std::string frame = "ins";
  std::size_t sensor = 1;
};

Calibration read_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CommandError{kExitBadInput, "apply: cannot open " + path};
  try {
    return calibration_from_json(nlohmann::json::parse(in));
  } catch (const std::exception& e) {
    throw CommandError{kExitBadInput, "apply: " + path + ": " + e.what()};
  }
}

/// Sensor v's corrected reading in the chosen frame.
Vec3 corrected(const Calibration& c, std::size_t v, const Sample& s, const std::string& frame) {
  if (frame == "array") return c.to_array(v, s.raw_nT[v]);
  if (frame == "ins") return c.to_ins(v, s.raw_nT[v]);
  return c.to_nav(v, s.raw_nT[v], s.ins_deg);
}

/// A dataset whose readings are the corrected ones. The truth is dropped: it described the raw
/// readings' errors, which are gone.
void apply_to_dataset(const Calibration& c, const ApplyOptions& o) {
  Dataset d = read_dataset(o.input);
  if (c.sensor_count() != d.geometry.sensor_count())
    throw CommandError{kExitBadInput, "apply: the calibration has " + std::to_string(c.sensor_count()) +
                                          " sensors, the dataset " + std::to_string(d.geometry.sensor_count())};
  for (Experiment& e : d.experiments) {
    for (Sample& s : e.samples) {
      std::vector<Vec3> out(s.raw_nT.size());
      for (std::size_t v = 0; v < out.size(); ++v) out[v] = corrected(c, v, s, o.frame);
      s.raw_nT = out;
    }
  }
  d.truth.reset();
  write_dataset(d, o.out);
}

void apply_to_plain(const Calibration& c, const ApplyOptions& o) {
  if (o.frame == "nav") throw CommandError{kExitBadInput, "apply: a plain x,y,z file has no attitudes, so no nav frame"};
  if (o.sensor < 1 || o.sensor > c.sensor_count())
    throw CommandError{kExitBadInput, "apply: --sensor must be between 1 and " + std::to_string(c.sensor_count())};
  std::vector<Vec3> xyz = app::read_plain_xyz(o.input);
  for (Vec3& b : xyz) b = o.frame == "array" ? c.to_array(o.sensor - 1, b) : c.to_ins(o.sensor - 1, b);
  app::write_plain_xyz(o.out, xyz);
}

void run_apply(const ApplyOptions& o) {
  const Calibration c = read_calibration(o.calibration_file);
  if (std::filesystem::is_directory(o.input)) {
    apply_to_dataset(c, o);
  } else {
    apply_to_plain(c, o);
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
  cmd->add_option("--out", o->out, "Output dataset folder or CSV file")->required();
  cmd->add_option("--frame", o->frame, "Frame of the corrected readings: array, ins or nav (datasets only)")
      ->check(CLI::IsMember({"array", "ins", "nav"}))
      ->capture_default_str();
  cmd->add_option("--sensor", o->sensor, "For a plain CSV: which sensor's calibration to apply (1-based)")
      ->capture_default_str();
  cmd->callback([o] { run_apply(*o); });
}

}  // namespace mgtcal::cli
