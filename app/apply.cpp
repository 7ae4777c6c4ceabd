#include "app/apply.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

#include <nlohmann/json.hpp>

#include "core/dataset_io.hpp"
#include "core/input_file.hpp"

namespace mgtcal::app {
namespace {

using nlohmann::json;

const std::vector<std::string> kStages = {"intrinsic", "inter_sensor", "ins"};
/// The "status" of a stage's report that says the stage was not run (a plain table has one
/// sensor's readings: no stage 2 or 3).
const std::string kNotRun = "NotRun";

/// A rotation in a calibration file is exact to its printed digits. mgtcal prints the shortest
/// form that reads back to the same double; a person or another tool must print at least
/// kRotationDigits significant digits (single precision's), which puts each entry (at most 1 in
/// size) within half a unit of the last digit, and each entry of R^T R - I, a sum of three
/// products of two entries, within 3 * 2 times that.
constexpr int kRotationDigits = 7;
const double kRotationTolerance = 3 * 2 * 0.5 * std::pow(10.0, 1 - kRotationDigits);
/// Beyond this condition number, B = Q (raw - h) loses more than half of a double's digits to
/// rounding: such a Q is no calibration of a sensor (a real one is within a few percent of 1).
const double kMaxConditionQ = 1.0 / std::sqrt(std::numeric_limits<double>::epsilon());

/// Where under `report` a solve's "status" says it did not converge: "path (Status)".
void find_failures(const json& report, const std::string& path, std::vector<std::string>* failures) {
  if (report.is_object()) {
    const auto status = report.find("status");
    if (status != report.end() && status->is_string() && *status != "Converged")
      failures->push_back(path + " (" + status->get<std::string>() + ")");
    for (const auto& [key, value] : report.items()) find_failures(value, path + "." + key, failures);
  } else if (report.is_array()) {
    for (std::size_t i = 0; i < report.size(); ++i)
      find_failures(report[i], path + "[" + std::to_string(i) + "]", failures);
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

/// The report of `stage` under "stages", or null.
const json& stage_report(const json& file, const std::string& stage) {
  static const json none;
  const auto stages = file.find("stages");
  if (stages == file.end() || !stages->is_object()) return none;
  const auto report = stages->find(stage);
  return report == stages->end() ? none : *report;
}

bool not_run(const json& file, const std::string& stage) {
  const json& report = stage_report(file, stage);
  return report.is_object() && report.contains("status") && report["status"] == kNotRun;
}

/// Where a stage's rotations are in a calibration file: each sensor's "R_inter", or "R_ins".
struct RotationPlace {
  json* object;
  const char* key;
  std::string name;  ///< for messages: "sensors[1].R_inter"
};

std::vector<RotationPlace> rotation_places(json* file, const std::string& stage) {
  if (stage == "ins") return {{file, "R_ins", "R_ins"}};
  std::vector<RotationPlace> places;
  const auto sensors = file->find("sensors");
  if (sensors == file->end() || !sensors->is_array()) return places;  // calibration_from_json names that
  for (std::size_t v = 0; v < sensors->size(); ++v) {
    json& sensor = (*sensors)[v];
    if (sensor.is_object()) places.push_back({&sensor, "R_inter", "sensors[" + std::to_string(v) + "].R_inter"});
  }
  return places;
}

/// The file with the identity for the rotations of each stage it says was not run, which must
/// then be absent; the rotations of a stage that was run must be there. An absent rotation is
/// never silently the identity: a calibration of stage 1 alone says that it is one.
json with_stages_not_run(json file, const std::string& path, std::vector<std::string>* notices) {
  for (const std::string stage : {"inter_sensor", "ins"}) {
    const bool stated = not_run(file, stage);
    for (const RotationPlace& place : rotation_places(&file, stage)) {
      const bool present = place.object->contains(place.key);
      if (stated && present)
        throw std::invalid_argument(path + ": " + place.name + " is given, but stages." + stage + ".status is " +
                                    kNotRun);
      if (!stated && !present)
        throw std::invalid_argument(path + ": missing " + place.name + " (a calibration that did not run stage " +
                                    stage + " says so: \"stages\": {\"" + stage + "\": {\"status\": \"" + kNotRun +
                                    "\"}})");
      if (stated) (*place.object)[place.key] = matrix_to_json(Mat3::Identity());
    }
    if (stated && notices != nullptr)
      notices->push_back(path + ": stage " + stage + " was not run (stages." + stage + ".status " + kNotRun +
                         "); using the identity for it");
  }
  return file;
}

void check_stages(const json& file, const std::string& path, bool accept_identity, Calibration* c,
                  std::vector<std::string>* notices) {
  for (const std::string& stage : kStages) {
    std::vector<std::string> failures;
    if (not_run(file, stage)) continue;
    find_failures(stage_report(file, stage), "stages." + stage, &failures);
    if (stage_holds_nulls(*c, stage)) failures.push_back(stage + " values (null)");
    if (failures.empty()) continue;
    std::string problem = path + ": stage " + stage + " is not usable:";
    for (const auto& f : failures) problem += " " + f;
    if (!accept_identity) throw std::invalid_argument(problem + "; --accept-identity applies the identity for it");
    if (notices) notices->push_back(problem + "; using the identity for it (--accept-identity)");
    set_stage_to_identity(c, stage);
  }
}

std::string short_number(double x) {
  std::ostringstream out;
  out << std::setprecision(3) << x;
  return out.str();
}

/// Empty if `R` is a rotation to the precision of its printed digits, else what it is instead.
std::string rotation_problem(const Mat3& R) {
  const double error = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kRotationTolerance)) {
    return "is not a rotation: R^T R - I has an entry of " + short_number(error) + ", more than the " +
           short_number(kRotationTolerance) + " of entries printed to " + std::to_string(kRotationDigits) +
           " significant digits";
  }
  if (R.determinant() < 0) return "is a reflection (determinant " + short_number(R.determinant()) + "), not a rotation";
  return {};
}

/// Empty if Q is well-conditioned, else its condition number.
std::string conditioning_problem(const Mat3& Q) {
  const Vec3 s = Eigen::JacobiSVD<Mat3>(Q).singularValues();  // in decreasing order
  const double condition = s(2) > 0 ? s(0) / s(2) : std::numeric_limits<double>::infinity();
  if (condition <= kMaxConditionQ) return {};
  return "is singular or nearly so (condition number " + short_number(condition) + ", at most " +
         short_number(kMaxConditionQ) + ")";
}

/// Every rotation must be one and every Q well-conditioned (after check_stages: no NaN is left).
void check_values(const Calibration& c, const std::string& path) {
  const auto refuse = [&](const std::string& key, const std::string& problem) {
    if (!problem.empty()) throw std::invalid_argument(path + ": " + key + " " + problem);
  };
  for (std::size_t v = 0; v < c.sensor_count(); ++v) {
    const std::string sensor = "sensors[" + std::to_string(v) + "]";
    refuse(sensor + ".Q", conditioning_problem(c.intrinsic[v].Q));
    refuse(sensor + ".R_inter", rotation_problem(c.R_array_sensor[v]));
  }
  refuse("R_ins", rotation_problem(c.R_ins_array));
}

/// Sensor v's corrected reading is not finite: a Q or h too large for the readings overflows (the
/// rotations cannot: they keep a vector's length). `where` names the reading.
[[noreturn]] void refuse_not_finite(const Vec3& raw_nT, std::size_t v, const std::string& frame,
                                    const std::string& where) {
  const std::string sensor = std::to_string(v + 1);
  if (!raw_nT.allFinite())
    throw std::invalid_argument(where + ": sensor " + sensor +
                                "'s raw reading is not a finite number, so neither is its correction");
  throw std::invalid_argument(where + ": sensor " + sensor +
                              "'s corrected reading is not finite: the calibration's sensors[" + std::to_string(v) +
                              "].Q and sensors[" + std::to_string(v) + "].h are too large for it" +
                              (frame == "nav" ? ", or the sample's INS attitude is not finite" : ""));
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

nlohmann::json read_calibration_document(const std::string& path) {
  std::string text;
  try {
    text = read_input_file(path, kMaxCalibrationBytes);
  } catch (const InputFileError& e) {
    throw std::invalid_argument(e.what());
  }
  json file;
  try {
    file = parse_json(text, path);  // nlohmann's parser skips a byte-order mark; CR is white space
  } catch (const DatasetError& e) {
    throw std::invalid_argument(std::string(e.what()) + " (not a calibration)");
  }
  return file;
}

Calibration read_calibration_file(const std::string& path, bool accept_identity, std::vector<std::string>* notices) {
  return calibration_from_document(read_calibration_document(path), path, accept_identity, notices);
}

PlainLayout plain_layout(const nlohmann::json& document) {
  PlainLayout layout;
  const json* unit = document.is_object() && document.contains("unit") ? &document["unit"] : nullptr;
  const auto text_of = [&](const char* key, std::string* field) {
    if (unit != nullptr && unit->is_object() && unit->contains(key)) {
      if (!(*unit)[key].is_string()) throw std::invalid_argument(std::string("\"unit\".") + key + " is not a string");
      *field = (*unit)[key].get<std::string>();
    }
  };
  text_of("calibrated", &layout.unit);
  text_of("readings", &layout.readings_unit);
  const json input = document.is_object() ? document.value("input", json()) : json();
  const json columns = input.is_object() ? input.value("columns", json()) : json();
  if (!columns.is_object()) return layout;
  const json names = columns.value("names", json()), positions = columns.value("positions", json());
  const auto all_named = [](const json& list) {
    return list.is_array() && list.size() == 3 &&
           std::all_of(list.begin(), list.end(), [](const json& n) { return n.is_string() && !n.empty(); });
  };
  if (all_named(names)) {
    for (const json& n : names) layout.columns.push_back(n.get<std::string>());
  } else if (positions.is_array() && positions.size() == 3) {
    for (const json& p : positions)
      if (p.is_number_integer()) layout.columns.push_back(std::to_string(p.get<int>()));
    if (layout.columns.size() != 3) layout.columns.clear();
  }
  return layout;
}

Calibration calibration_from_document(const json& document, const std::string& source, bool accept_identity,
                                      std::vector<std::string>* notices) {
  if (!document.is_object())
    throw std::invalid_argument(source + ": not a calibration (a JSON object with \"sensors\" and \"R_ins\")");
  const json file = with_stages_not_run(document, source, notices);
  Calibration c;
  try {
    c = calibration_from_json(file);
  } catch (const DatasetError& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  check_stages(file, source, accept_identity, &c, notices);
  check_values(c, source);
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
      for (std::size_t v = 0; v < out.size(); ++v) {
        out[v] = corrected(c, v, s, frame);
        if (!out[v].allFinite()) {
          refuse_not_finite(s.raw_nT[v], v, frame,
                            name + " experiment '" + e.name + "' sample " + std::to_string(&s - e.samples.data() + 1));
        }
      }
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
  for (std::size_t i = 0; i < raw_nT.size(); ++i) {
    const Vec3 b = frame == "array" ? c.to_array(sensor - 1, raw_nT[i]) : c.to_ins(sensor - 1, raw_nT[i]);
    if (!b.allFinite()) refuse_not_finite(raw_nT[i], sensor - 1, frame, "reading " + std::to_string(i + 1));
    raw_nT[i] = b;
  }
  return raw_nT;
}

}  // namespace mgtcal::app
