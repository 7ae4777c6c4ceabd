// `mgtcal calibrate`: runs one chosen estimator per stage on recorded (or simulated) data and
// writes the calibration as JSON, with each stage's status and a short residual report.
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/calibration_report.hpp"
#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "app/paper_metrics.hpp"
#include "app/plain_csv.hpp"
#include "core/dataset_io.hpp"
#include "estimators/pipeline.hpp"
#include "sim/geomagnetic.hpp"

namespace mgtcal::cli {
namespace {

using json = nlohmann::ordered_json;

struct CalibrateOptions {
  std::string input;
  std::string intrinsic = "paper_ls";
  std::string inter_sensor = "paper_lm";
  std::string ins = "plane_normal";
  std::string intrinsic_settings, inter_sensor_settings, ins_settings;  // JSON objects
  std::optional<double> field_magnitude_nT;
  std::optional<double> latitude_deg, longitude_deg, height_m;
  std::string date;
  std::string model = sim::GeomagneticModel::kBuiltinName;
  std::vector<std::string> columns;  // of a plain file: three names or positions from 1
  std::string out;
};

nlohmann::json parse_settings(const std::string& text, const char* flag) {
  if (text.empty()) return nullptr;
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw CommandError{kExitBadInput, std::string("calibrate: ") + flag + " is not valid JSON: " + e.what()};
  }
}

KnownField known_field(const CalibrateOptions& o) {
  KnownField known;
  known.magnitude_nT = o.field_magnitude_nT;
  const bool any_site = o.latitude_deg || o.longitude_deg || o.height_m || !o.date.empty();
  if (!any_site) return known;
  if (!(o.latitude_deg && o.longitude_deg && o.height_m && !o.date.empty()))
    throw CommandError{kExitBadInput, "calibrate: a site needs all of --lat, --lon, --height and --date"};
  sim::Site site{*o.latitude_deg, *o.longitude_deg, *o.height_m};
  try {
    known.B_nav_nT = sim::GeomagneticModel(o.model).evaluate(site, sim::parse_decimal_year(o.date)).B_enu_nT;
  } catch (const std::exception& e) {
    throw CommandError{kExitBadInput, std::string("calibrate: ") + e.what()};
  }
  return known;
}

using app::summary_json;
using app::vec_json;

json intrinsic_report(const Experiment* e, const PipelineResult& r, const KnownField& known, const std::string& name) {
  json sensors = json::array();
  for (std::size_t v = 0; v < r.intrinsic.size(); ++v) {
    if (e == nullptr) {
      sensors.push_back(summary_json(r.intrinsic[v].summary));
      continue;
    }
    const IntrinsicData data = intrinsic_data(*e, v, known);
    json s = app::intrinsic_fit_report(r.intrinsic[v], data.raw_nT, data.scalar_nT);
    s["total_field_sd_before_nT"] = app::total_field_sd_nT(*e, IntrinsicParams{}, v);
    s["total_field_sd_after_nT"] = app::total_field_sd_nT(*e, r.calibration.intrinsic[v], v);
    sensors.push_back(s);
  }
  return {{"estimator", name}, {"experiment", e ? e->name : ""}, {"sensors", sensors}};
}

json inter_sensor_report(const Experiment* e, const PipelineResult& r, const Calibration& intrinsic_only,
                         const std::string& name) {
  json sensors = json::array();
  for (std::size_t v = 1; v < r.inter_sensor.size(); ++v) {
    json s = summary_json(r.inter_sensor[v].summary);
    if (e != nullptr) {
      s["rmsd_before_nT"] = vec_json(app::rmsd_to_sensor1_nT(*e, intrinsic_only, v));
      s["rmsd_after_nT"] = vec_json(app::rmsd_to_sensor1_nT(*e, r.calibration, v));
    }
    sensors.push_back(s);
  }
  return {{"estimator", name}, {"experiment", e ? e->name : ""}, {"sensors", sensors}};
}

json ins_report(const Experiment* e, const PipelineResult& r, const std::string& name) {
  json j = summary_json(r.ins.summary);
  j = {{"estimator", name}, {"experiment", e ? e->name : ""}, {"solve", j}};
  if (e != nullptr) {
    Calibration before = r.calibration;
    before.R_ins_array = Mat3::Identity();
    j["common_frame_sd_before_nT"] = vec_json(app::common_frame_sd_nT(*e, before));
    j["common_frame_sd_after_nT"] = vec_json(app::common_frame_sd_nT(*e, r.calibration));
  }
  return j;
}

/// Calibration JSON ("sensors": Q, h[, R_inter], "R_ins") plus "stages" with the reports.
json calibrate_dataset(const CalibrateOptions& o, const KnownField& known, bool* usable) {
  const Dataset dataset = read_dataset(o.input);
  const PipelineChoice choice{make_intrinsic_estimator(o.intrinsic, parse_settings(o.intrinsic_settings, "--intrinsic-options")),
                              make_inter_sensor_estimator(o.inter_sensor, parse_settings(o.inter_sensor_settings, "--inter-options")),
                              make_ins_estimator(o.ins, parse_settings(o.ins_settings, "--ins-options"))};
  const PipelineResult r = run_pipeline(dataset, choice, known);
  *usable = r.usable();
  Calibration intrinsic_only = Calibration::identity(dataset.geometry.sensor_count());
  intrinsic_only.intrinsic = r.calibration.intrinsic;
  json out = json::parse(to_json(r.calibration).dump());
  out["usable"] = r.usable();
  out["stages"] = {{"intrinsic", intrinsic_report(dataset.find(ExperimentKind::Intrinsic), r, known, o.intrinsic)},
                   {"inter_sensor", inter_sensor_report(dataset.find(ExperimentKind::InterSensor), r, intrinsic_only,
                                                        o.inter_sensor)},
                   {"ins", ins_report(dataset.find(ExperimentKind::InsAlignment), r, o.ins)}};
  return out;
}

/// One sensor's plain x, y, z readings: stage 1 only, against the known field magnitude.
json calibrate_plain(const CalibrateOptions& o, const KnownField& known, bool* usable) {
  const auto F = known.magnitude();
  if (!F) throw CommandError{kExitBadInput, "calibrate: a plain x,y,z file needs --field-magnitude or a site and date"};
  const app::PlainReadings input = app::read_plain_readings(o.input, o.columns);
  const IntrinsicEstimator estimator =
      make_intrinsic_estimator(o.intrinsic, parse_settings(o.intrinsic_settings, "--intrinsic-options"));
  app::PlainCalibration c = app::calibrate_plain_readings(input, *F, estimator);
  std::cerr << c.text;
  *usable = c.usable;
  return std::move(c.json);
}

void run_calibrate(const CalibrateOptions& o) {
  const KnownField known = known_field(o);
  bool usable = false;
  json out;
  try {
    out = std::filesystem::is_directory(o.input) ? calibrate_dataset(o, known, &usable) : calibrate_plain(o, known, &usable);
  } catch (const std::invalid_argument& e) {
    throw CommandError{kExitBadInput, std::string("calibrate: ") + e.what()};
  }
  const std::string text = out.dump(2) + "\n";
  if (o.out.empty()) {
    std::cout << text;
  } else {
    app::write_file_atomically(o.out, text);
  }
  if (!usable)
    throw CommandError{kExitFailure, "calibrate: at least one stage is not usable; its estimate, reason and advice are "
                                     "in \"stages\" of the output"};
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Calibrate a dataset folder (all three stages) or a plain x,y,z CSV of one sensor (stage 1)");
  cmd->add_option("input", o->input, "Dataset folder, or a plain table of one sensor's raw x,y,z readings (any unit, that of --field-magnitude)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--intrinsic", o->intrinsic, "Stage 1 estimator: paper_ls, ellipsoid, ml, twostep, diagonal, sphere")
      ->capture_default_str();
  cmd->add_option("--columns", o->columns,
                  "Plain file: the x, y, z columns by header name or position from 1 (e.g. mx,my,mz or 2,3,4)")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--inter", o->inter_sensor,
                  "Stage 2 estimator: paper_lm, paper_lm_nlopt_sbplx, paper_lm_nlopt_lbfgs, kabsch, integrated")
      ->capture_default_str();
  cmd->add_option("--ins", o->ins, "Stage 3 estimator: plane_normal, dot_product, wahba, wahba_known_field")
      ->capture_default_str();
  cmd->add_option("--intrinsic-options", o->intrinsic_settings, "Stage 1 options as a JSON object");
  cmd->add_option("--inter-options", o->inter_sensor_settings, "Stage 2 options as a JSON object");
  cmd->add_option("--ins-options", o->ins_settings, "Stage 3 options as a JSON object");
  auto* magnitude = cmd->add_option("--field-magnitude", o->field_magnitude_nT,
                                    "Known total field (nT), for missing scalar-reference readings");
  auto* lat = cmd->add_option("--lat", o->latitude_deg, "Site latitude (deg), for the geomagnetic model");
  cmd->add_option("--lon", o->longitude_deg, "Site longitude (deg)");
  cmd->add_option("--height", o->height_m, "Site height above the WGS-84 ellipsoid (m)");
  cmd->add_option("--date", o->date, "Decimal year or YYYY-MM-DD");
  cmd->add_option("--model", o->model, "Geomagnetic model")->capture_default_str();
  magnitude->excludes(lat);
  cmd->add_option("--out", o->out, "Write the calibration JSON here instead of standard output");
  cmd->callback([o] { run_calibrate(*o); });
}

}  // namespace mgtcal::cli
