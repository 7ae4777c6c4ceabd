#include "app/apply.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/dataset_io.hpp"
#include "core/input_file.hpp"

namespace mgtcal::app {
namespace {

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

void check_stages(const json& file, const std::string& path, bool accept_identity, Calibration* c,
                  std::vector<std::string>* notices) {
  for (const std::string& stage : kStages) {
    std::vector<std::string> failures;
    if (file.contains("stages") && file["stages"].contains(stage))
      find_failures(file["stages"][stage], "stages." + stage, &failures);
    if (stage_holds_nulls(*c, stage)) failures.push_back(stage + " values (null)");
    if (failures.empty()) continue;
    std::string problem = path + ": stage " + stage + " is not usable:";
    for (const auto& f : failures) problem += " " + f;
    if (!accept_identity) throw std::invalid_argument(problem + "; --accept-identity applies the identity for it");
    if (notices) notices->push_back(problem + "; using the identity for it (--accept-identity)");
    set_stage_to_identity(c, stage);
  }
}

/// The nav frame needs every sample's INS attitude.
void check_attitudes(const Dataset& d, const std::string& name) {
  for (const Experiment& e : d.experiments) {
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const InsAttitudeDeg& a = e.samples[i].ins_deg;
      if (std::isnan(a.roll_deg) || std::isnan(a.pitch_deg) || std::isnan(a.yaw_deg))
        throw std::invalid_argument("--frame nav needs the INS attitude, and " + name + " experiment '" + e.name +
                                    "' sample " + std::to_string(i + 1) + " has none");
    }
  }
}

void check_frame(const std::string& frame) {
  if (frame != "array" && frame != "ins" && frame != "nav")
    throw std::invalid_argument("the frame must be array, ins or nav, got '" + frame + "'");
}

/// Sensor v's corrected reading in the chosen frame.
Vec3 corrected(const Calibration& c, std::size_t v, const Sample& s, const std::string& frame) {
  if (frame == "array") return c.to_array(v, s.raw_nT[v]);
  if (frame == "ins") return c.to_ins(v, s.raw_nT[v]);
  return c.to_nav(v, s.raw_nT[v], s.ins_deg);
}

}  // namespace

Calibration read_calibration_file(const std::string& path, bool accept_identity, std::vector<std::string>* notices) {
  std::string text;
  try {
    text = read_input_file(path, kMaxCalibrationBytes);
  } catch (const InputFileError& e) {
    throw std::invalid_argument(e.what());
  }
  const json file = json::parse(text, nullptr, false);
  if (!file.is_object())
    throw std::invalid_argument(path + ": not a calibration (not valid JSON, a number out of range, or not an object)");
  Calibration c;
  try {
    c = calibration_from_json(file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  check_stages(file, path, accept_identity, &c, notices);
  return c;
}

Dataset apply_calibration(const Calibration& c, Dataset d, const std::string& frame, const std::string& name) {
  check_frame(frame);
  if (c.sensor_count() != d.geometry.sensor_count())
    throw std::invalid_argument("the calibration has " + std::to_string(c.sensor_count()) + " sensors, the dataset " +
                                std::to_string(d.geometry.sensor_count()));
  if (frame == "nav") check_attitudes(d, name);
  for (Experiment& e : d.experiments) {
    for (Sample& s : e.samples) {
      std::vector<Vec3> out(s.raw_nT.size());
      for (std::size_t v = 0; v < out.size(); ++v) out[v] = corrected(c, v, s, frame);
      s.raw_nT = out;
    }
  }
  d.truth.reset();
  return d;
}

void check_plain_target(const Calibration& c, const std::string& frame, std::size_t sensor) {
  check_frame(frame);
  if (frame == "nav") throw std::invalid_argument("a plain x,y,z file has no attitudes, so no nav frame");
  if (sensor < 1 || sensor > c.sensor_count())
    throw std::invalid_argument("--sensor must be between 1 and " + std::to_string(c.sensor_count()));
}

std::vector<Vec3> apply_calibration(const Calibration& c, std::vector<Vec3> raw_nT, const std::string& frame,
                                    std::size_t sensor) {
  check_plain_target(c, frame, sensor);
  for (Vec3& b : raw_nT) b = frame == "array" ? c.to_array(sensor - 1, b) : c.to_ins(sensor - 1, b);
  return raw_nT;
}

}  // namespace mgtcal::app
