#include "app/calibration_report.hpp"

#include <cmath>
#include <cstdio>
#include <numeric>

#include "app/calibrate_inputs.hpp"
#include "core/dataset_io.hpp"
#include "estimators/stage1/parameters.hpp"
#include "estimators/stage1/verdict.hpp"

namespace mgtcal::app {
namespace {

double sd(const std::vector<double>& values) {
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / n);
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double ss = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) ss += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(ss / static_cast<double>(a.size()));
}

std::vector<double> magnitudes(const IntrinsicParams& p, const std::vector<Vec3>& raw) {
  std::vector<double> m;
  for (const Vec3& b : raw) m.push_back(p.apply(b).norm());
  return m;
}

ordered_json spread_json(const IntrinsicParams& p, const std::vector<Vec3>& raw, const std::vector<double>& F) {
  const std::vector<double> m = magnitudes(p, raw);
  return {{"total_field_sd", sd(m)}, {"rms_residual", rms_difference(m, F)}};
}

std::string number(double value, const char* format = "%.5g") {
  char text[40];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

ordered_json summary_json(const SolveSummary& s) {
  ordered_json j = {{"status", to_string(s.status)}, {"reason", s.reason},
                    {"iterations", s.iterations},    {"initial_cost", s.initial_cost},
                    {"final_cost", s.final_cost},    {"condition_number", s.condition_number},
                    {"wall_time_s", s.wall_time_s}};
  if (s.covariance) {
    ordered_json sd = ordered_json::array();
    for (Eigen::Index i = 0; i < s.covariance->rows(); ++i) sd.push_back(std::sqrt((*s.covariance)(i, i)));
    j["parameter_sd"] = sd;
  }
  return j;
}

ordered_json vec_json(const Vec3& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

const std::vector<std::string>& intrinsic_parameter_names() {
  static const std::vector<std::string> names = {"q11", "q13", "q21", "q22", "q23", "q33", "hx", "hy", "hz"};
  return names;
}

ordered_json intrinsic_fit_report(const IntrinsicResult& r, const std::vector<Vec3>& raw, const std::vector<double>& F,
                                  const std::vector<int>* lines) {
  ordered_json j = summary_json(r.summary);
  j["usable"] = r.summary.usable();
  if (!r.summary.usable()) j["advice"] = r.advice;
  j["samples"] = raw.size();
  if (!r.estimated) {
    j["estimate"] = nullptr;
    return j;
  }
  const IntrinsicParams& p = r.params;
  j["estimate"] = {{"Q", ordered_json::parse(matrix_to_json(p.Q).dump())}, {"h", vec_json(p.h_nT)}};
  if (r.summary.covariance && r.summary.covariance->rows() >= stage1::kParameters) {  // gyro_aided: the nine come first
    ordered_json by_name = ordered_json::object();
    for (int i = 0; i < stage1::kParameters; ++i)
      by_name[intrinsic_parameter_names()[static_cast<std::size_t>(i)]] = std::sqrt((*r.summary.covariance)(i, i));
    j["parameter_sd_by_name"] = by_name;
  }
  const stage1::Coverage coverage = stage1::direction_coverage(p, raw);
  j["coverage"] = {{"fraction", coverage.fraction},
                   {"cells", stage1::kCoverageCells},
                   {"plane_rms", coverage.plane_rms},
                   {"plane_normal", vec_json(coverage.plane_normal)}};
  j["before"] = spread_json(IntrinsicParams{}, raw, F);
  j["after"] = spread_json(p, raw, F);
  ordered_json rejected = ordered_json::array();
  const std::vector<double> residual = stage1::magnitude_residuals(p, raw, F);
  for (std::size_t i : r.rejected) {
    ordered_json row = {{"sample", i}, {"residual", residual[i]}};
    if (lines != nullptr) row["line"] = (*lines)[i];
    rejected.push_back(row);
  }
  j["rejected"] = {{"rows", rejected},
                   {"why", r.rejected.empty() ? ""
                                              : "total-field residual farther than " + number(r.rejection_limit_nT) +
                                                    " from the median of the kept fit's"}};
  return j;
}

std::string intrinsic_fit_text(const ordered_json& report) {
  std::string text = "stage 1: " + report["status"].get<std::string>() + "\n";
  if (report["estimate"].is_null()) return text + "  no estimate: " + report["reason"].get<std::string>() + "\n";
  const ordered_json& c = report["coverage"];
  text += "  directions covered: " + number(100 * c["fraction"].get<double>(), "%.0f") + " % of " +
          std::to_string(c["cells"].get<int>()) + " cells of the sphere (" +
          std::to_string(report["samples"].get<std::size_t>()) + " samples, " +
          std::to_string(report["rejected"]["rows"].size()) + " rejected as outliers)\n";
  for (const char* name : {"total_field_sd", "rms_residual"}) {
    text += std::string("  ") + (std::string(name) == "rms_residual" ? "rms |B| - F   " : "sd of |B|     ") + ": " +
            number(report["before"][name].get<double>()) + " before, " + number(report["after"][name].get<double>()) +
            " after\n";
  }
  const ordered_json& Q = report["estimate"]["Q"];
  const ordered_json& h = report["estimate"]["h"];
  const std::vector<double> value = {Q[0][0], Q[0][2], Q[1][0], Q[1][1], Q[1][2], Q[2][2], h[0], h[1], h[2]};
  text += "  parameter     estimate       sd\n";
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string& name = intrinsic_parameter_names()[i];
    const double sd_i =
        report.contains("parameter_sd_by_name") ? report["parameter_sd_by_name"][name].get<double>() : kNaN;
    text +=
        "  " + name + std::string(12 - name.size(), ' ') + number(value[i], "%14.7g") + number(sd_i, "%12.3g") + "\n";
  }
  if (report.contains("advice")) text += "  what to do: " + report["advice"].get<std::string>() + "\n";
  return text;
}

std::string magnitude_warning(const std::vector<Vec3>& raw, double field_magnitude) {
  double sum = 0.0;
  for (const Vec3& b : raw) sum += b.norm();
  const double mean = sum / static_cast<double>(raw.size());
  if (mean <= 2 * field_magnitude && field_magnitude <= 2 * mean) return {};
  return "the field magnitude " + number(field_magnitude) + " differs from the readings' mean magnitude " +
         number(mean) + " by more than a factor of 2: give it in the readings' unit (counts, uT, gauss or nT)";
}

PlainCalibration calibrate_plain_readings(const PlainReadings& input, double field_magnitude,
                                          const IntrinsicEstimator& estimator) {
  const IntrinsicData data = plain_intrinsic_data(input.xyz, field_magnitude);
  const IntrinsicResult r = estimator.estimate(data);
  PlainCalibration out;
  out.usable = r.summary.usable();
  if (std::string warning = magnitude_warning(input.xyz, field_magnitude); !warning.empty())
    out.warnings.push_back(warning);
  ordered_json report = intrinsic_fit_report(r, data.raw_nT, data.scalar_nT, &input.line);
  ordered_json sensor =
      report["estimate"].is_null() ? ordered_json{{"Q", nullptr}, {"h", nullptr}} : report["estimate"];
  ordered_json columns = {{"positions", input.columns}, {"names", input.names}};
  // `apply` takes the identity for the rotations of a stage that says it was not run, and refuses
  // a calibration that leaves them out without saying so.
  const ordered_json not_run = {{"status", "NotRun"}, {"reason", "a plain table holds one sensor's readings"}};
  out.text = intrinsic_fit_text(report);
  for (const std::string& w : out.warnings) out.text += "warning: " + w + "\n";
  out.json = {
      {"sensors", ordered_json::array({sensor})},
      {"usable", out.usable},
      {"field_magnitude_nT", field_magnitude},
      {"input", {{"samples", input.xyz.size()}, {"columns", columns}}},
      {"warnings", out.warnings},
      {"stages",
       {{"intrinsic",
         {{"estimator", estimator.name}, {"experiment", "readings"}, {"sensors", ordered_json::array({report})}}},
        {"inter_sensor", not_run},
        {"ins", not_run}}}};
  return out;
}

}  // namespace mgtcal::app
