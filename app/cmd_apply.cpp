// `mgtcal apply`: corrects recorded readings with a calibration file.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/limits.hpp"
#include "app/outputs.hpp"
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
  bool accept_identity = false;  ///< use the identity for failed or null stages instead of refusing
};

using nlohmann::json;

const std::vector<std::string> kStages = {"intrinsic", "inter_sensor", "ins"};

/// Where under `report` a solve's "status" says it did not converge: "path (Status)".
void find_failures(const json& report, const std::string& path, std::vector<std::string>* failures) {
  if (report.is_object()) {
    const auto status = report.find("status");
    if (status != report.end() && status->is_string() && *status != "Converged")
      failures->push_back(path + " (" + status->get<std::string>() + ")");
    for (const auto& [key, value] : report.items()) find_failures(value, path + "." + key, failures);
  } else if (report.is_array()) {
    for (std::size_t i = 0; i < report.size(); ++i) find_failures(report[i], path + "[" + std::to_string(i) + "]", failures);
  }
}

bool has_nan(const Mat3& m) { return m.array().isNaN().any(); }

/// Whether stage `stage` holds a NaN (a null in the file) for any sensor.
bool stage_holds_nulls(const Calibration& c, const std::string& stage) {
  if (stage == "ins") return has_nan(c.R_ins_array);
  for (std::size_t v = 0; v < c.sensor_count(); ++v) {
    const bool bad = stage == "intrinsic" ? has_nan(c.intrinsic[v].Q) || c.intrinsic[v].h_nT.array().isNaN().any()
                                          : has_nan(c.R_array_sensor[v]);
    if (bad) return true;
  }
  return false;
}

void set_stage_to_identity(Calibration* c, const std::string& stage) {
  const Calibration identity = Calibration::identity(c->sensor_count());
  if (stage == "intrinsic") c->intrinsic = identity.intrinsic;
  if (stage == "inter_sensor") c->R_array_sensor = identity.R_array_sensor;
  if (stage == "ins") c->R_ins_array = identity.R_ins_array;
}

/// A stage that failed (by its report in "stages") or holds nulls is refused, or with
/// --accept-identity replaced by the identity, which is said on stderr.
void check_stages(const json& file, const std::string& path, bool accept_identity, Calibration* c) {
  for (const std::string& stage : kStages) {
    std::vector<std::string> failures;
    if (file.contains("stages") && file["stages"].contains(stage))
      find_failures(file["stages"][stage], "stages." + stage, &failures);
    if (stage_holds_nulls(*c, stage)) failures.push_back(stage + " values (null)");
    if (failures.empty()) continue;
    std::string problem = "apply: " + path + ": stage " + stage + " is not usable:";
    for (const auto& f : failures) problem += " " + f;
    if (!accept_identity) throw CommandError{kExitBadInput, problem + "; --accept-identity applies the identity for it"};
    std::cerr << "mgtcal: " << problem << "; using the identity for it (--accept-identity)\n";
    set_stage_to_identity(c, stage);
  }
}

Calibration read_calibration(const std::string& path, bool accept_identity) {
  std::ifstream in(path);
  if (!in) throw CommandError{kExitBadInput, "apply: cannot open " + path};
  const json file = json::parse(in, nullptr, false);
  if (!file.is_object()) {
    throw CommandError{kExitBadInput,
                       "apply: " + path + ": not a calibration (not valid JSON, a number out of range, or not an object)"};
  }
  Calibration c;
  try {
    c = calibration_from_json(file);
  } catch (const std::exception& e) {
    throw CommandError{kExitBadInput, "apply: " + path + ": " + e.what()};
  }
  check_stages(file, path, accept_identity, &c);
  return c;
}

/// The nav frame needs every sample's INS attitude.
void check_attitudes(const Dataset& d, const std::string& input) {
  for (const Experiment& e : d.experiments) {
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const InsAttitudeDeg& a = e.samples[i].ins_deg;
      if (std::isnan(a.roll_deg) || std::isnan(a.pitch_deg) || std::isnan(a.yaw_deg))
        throw CommandError{kExitBadInput, "apply: --frame nav needs the INS attitude, and " + input + " experiment '" +
                                              e.name + "' sample " + std::to_string(i + 1) + " has none"};
    }
  }
}

/// Writing over the input would destroy what is being read.
void check_output_is_not_input(const ApplyOptions& o) {
  std::error_code error;
  for (const std::string& input : {o.input, o.calibration_file}) {
    if (std::filesystem::equivalent(o.out, input, error))
      throw CommandError{kExitBadInput, "apply: --out " + o.out + " is an input; write somewhere else"};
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
  if (o.frame == "nav") check_attitudes(d, o.input);
  for (Experiment& e : d.experiments) {
    for (Sample& s : e.samples) {
      std::vector<Vec3> out(s.raw_nT.size());
      for (std::size_t v = 0; v < out.size(); ++v) out[v] = corrected(c, v, s, o.frame);
      s.raw_nT = out;
    }
  }
  d.truth.reset();
  app::write_dataset_atomically(d, o.out);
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
  check_output_is_not_input(o);
  const Calibration c = read_calibration(o.calibration_file, o.accept_identity);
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
      ->capture_default_str()
      ->check(whole_number_in_range(1, app::limits::kMaxSensors));
  cmd->add_flag("--accept-identity", o->accept_identity,
                "Apply the identity for a stage that failed or holds nulls (default: refuse such a calibration)");
  cmd->callback([o] { run_apply(*o); });
}

}  // namespace mgtcal::cli
