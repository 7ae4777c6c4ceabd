#include "estimators/stage2/paper_lm.hpp"

#include <chrono>
#include <cmath>

#include "estimators/stage2/kabsch.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::paper_lm {

Objective17::Objective17(const InterSensorData& data)
    : data_(data),
      scale_nT_(rotation_fit::rms_norm(data.B_sensor_nT)),
      weight_(std::sqrt(2.0 / static_cast<double>(data.B_sensor_nT.size())) / scale_nT_) {}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return ProcrustesOptions::validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("start_from_kabsch", &start_from_kabsch);
  ProcrustesOptions::read(reader);
}

RotationResult estimate(const InterSensorData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  if (const auto problem = kabsch::input_problem(data)) return rotation_fit::failure(*problem);
  const Mat3 H = rotation_fit::cross_covariance(data.B_sensor_nT, data.B_reference_nT);
  if (std::string problem = rotation_fit::rank_problem(H, options.rank_tolerance); !problem.empty())
    return rotation_fit::failure(Status::Unobservable, problem);

  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  if (options.start_from_kabsch) x = rotation_fit::euler_vector(nearest_rotation(H));
  const Objective17 objective(data);
  RotationResult result = rotation_fit::minimize_rotation(objective, objective.scale_nT(), options.solver, &x);
  SolveSummary& summary = result.summary;
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::paper_lm
