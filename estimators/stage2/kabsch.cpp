#include "estimators/stage2/kabsch.hpp"

#include <chrono>

namespace mgtcal::kabsch {

std::optional<rotation_fit::InputProblem> input_problem(const InterSensorData& data) {
  return rotation_fit::pair_problem(data.B_sensor_nT, "B_sensor_nT", data.B_reference_nT, "B_reference_nT", 2);
}

RotationResult estimate(const InterSensorData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  if (const auto problem = input_problem(data)) return rotation_fit::failure(*problem);
  RotationResult result = rotation_fit::procrustes_fit(data.B_sensor_nT, data.B_reference_nT, options);
  result.summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::kabsch
