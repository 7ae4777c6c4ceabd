#include "estimators/stage1/ml.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "estimators/stage1/ellipsoid.hpp"
#include "estimators/stage1/paper_ls.hpp"

namespace mgtcal::ml {

bool MagnitudeModel::jacobian(const Point& p, int i, double* r, double* J) const {
  const Vec3 u = (*raw_nT)[i] - p.h_nT;
  const Vec3 v = p.Q * u;
  const double norm = v.norm();
  r[0] = (norm - (*F_nT)[i]) / unit_nT;
  if (J != nullptr) {
    Eigen::Map<stage1::ParameterVector> gradient(J);
    gradient = stage1::half_squared_norm_gradient(p.Q, u, v, unit_nT) / (norm * unit_nT);
  }
  return norm > 0.0;
}

std::string to_string(Start start) { return start == Start::Ellipsoid ? "ellipsoid" : "paper_ls"; }

Start start_from_string(const std::string& text) {
  for (auto s : {Start::Ellipsoid, Start::PaperLs}) {
    if (to_string(s) == text) return s;
  }
  throw std::invalid_argument("unknown start '" + text + "' (expected ellipsoid or paper_ls)");
}

std::string Options::validate() const {
  if (field_source == stage1::FieldSource::Option && !(std::isfinite(field_magnitude_nT) && field_magnitude_nT > 0.0))
    return "field_magnitude_nT must be positive when field_source is option";
  if (start == Start::PaperLs && field_source == stage1::FieldSource::Option)
    return "start paper_ls needs the scalar readings, field_source option says there are none";
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (std::string problem = conditioning.validate(); !problem.empty()) return problem;
  return outliers.validate();
}

void Options::read(OptionReader& reader) {
  stage1::read_field_source(reader, "field_source", &field_source);
  reader.read("field_magnitude_nT", &field_magnitude_nT);
  std::string start_name = to_string(start);
  reader.read("start", &start_name);
  try {
    start = start_from_string(start_name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("start: ") + e.what());
  }
  reader.read(&solver);
  conditioning.read(reader);
  outliers.read(reader);
}

namespace {

/// The start's options are its defaults but for the settings ml hands it (start_of).
IntrinsicResult start_point(const IntrinsicData& data, const Options& options) {
  if (options.start == Start::PaperLs) {
    paper_ls::Options start;
    start.conditioning = options.conditioning;
    return paper_ls::estimate(data, start);
  }
  ellipsoid::Options start;
  start.conditioning = options.conditioning;
  if (options.field_source == stage1::FieldSource::Option) {
    start.field_source = stage1::FieldSource::Option;
    start.field_magnitude_nT = options.field_magnitude_nT;
  }
  return ellipsoid::estimate(data, start);
}

/// An ill-conditioned start is still a calibration to start from; ml's own verdicts judge the answer.
bool has_start(const IntrinsicResult& start) {
  return start.summary.status == Status::Converged || start.summary.status == Status::IllConditioned;
}

/// The start (`given`, or computed when null), then the refinement, on data whose field
/// magnitudes are F_nT.
IntrinsicResult fit(const IntrinsicData& data, const std::vector<double>& F_nT, const Options& options,
                    const IntrinsicResult* given) {
  std::optional<IntrinsicResult> computed;
  const IntrinsicResult& start = given != nullptr ? *given : computed.emplace(start_point(data, options));
  if (!has_start(start)) {
    IntrinsicResult failed = stage1::failure(start.summary.status, "the start failed: " + start.summary.reason);
    failed.summary.condition_number = start.summary.condition_number;
    failed.advice = start.advice;
    return failed;
  }
  const MagnitudeModel model{&data.raw_nT, &F_nT, stage1::rms(F_nT)};
  IntrinsicResult result = stage1::refine(model, start.params, options.solver, options.conditioning, data.raw_nT, F_nT);
  result.summary.reason =
      "from " + to_string(options.start) + " (" + to_string(start.summary.status) + "): " + result.summary.reason;
  return result;
}

/// `start_on_data`: the start's answer on `data` itself, or null. The shared estimate fits
/// `data` first, so only its first fit takes that start.
IntrinsicResult estimate_from(const IntrinsicData& data, const Options& options, const IntrinsicResult* start_on_data) {
  const IntrinsicResult* start = start_on_data;
  return stage1::estimate("ml", data, options.validate(), options.field_source, options.field_magnitude_nT,
                          options.outliers, stage1::kParameters,
                          [&](const IntrinsicData& d, const std::vector<double>& F) {
                            return fit(d, F, options, std::exchange(start, nullptr));
                          });
}

}  // namespace

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return estimate_from(data, options, nullptr);
}

StartSpec start_of(const nlohmann::json& ml_settings) {
  const Options options = options_from_json<Options>(ml_settings, "ml");
  StartSpec spec{to_string(options.start), nlohmann::json::object()};
  // What start_point hands the start: the conditioning limits and a given field.
  for (const char* key : {"max_condition", "max_parameter_sd", "max_misfit"}) {
    if (ml_settings.is_object() && ml_settings.contains(key)) spec.settings[key] = ml_settings[key];
  }
  if (options.field_source == stage1::FieldSource::Option) {
    spec.settings["field_source"] = stage1::to_string(options.field_source);
    spec.settings["field_magnitude_nT"] = options.field_magnitude_nT;
  }
  return spec;
}

IntrinsicResult estimate(const IntrinsicData& data, const Options& options, const IntrinsicResult& start) {
  return estimate_from(data, options, &start);
}

}  // namespace mgtcal::ml
