#include "estimators/stage2/paper_lm_skew.hpp"

#include <chrono>
#include <cmath>

#include "estimators/stage2/kabsch.hpp"
#include "estimators/time_series.hpp"

namespace mgtcal::paper_lm_skew {

SkewedObjective17::SkewedObjective17(const InterSensorData& data, std::vector<Vec3> dB_sensor_nT_s)
    : data_(data),
      dB_sensor_nT_s_(std::move(dB_sensor_nT_s)),
      scale_nT_(rotation_fit::rms_norm(data.B_sensor_nT)),
      weight_(std::sqrt(2.0 / static_cast<double>(data.B_sensor_nT.size())) / scale_nT_),
      seconds_per_unit_(scale_nT_ / rotation_fit::rms_norm(dB_sensor_nT_s_)) {}

bool SkewedObjective17::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const Vec3& dB = dB_sensor_nT_s_[block];
  const Vec3 c = p.euler.R * (data_.B_sensor_nT[block] - p.tau_s * dB);
  Eigen::Map<Vec3> residual(r);
  residual = weight_ * (c - data_.B_reference_nT[block]);
  if (J_row_major == nullptr) return true;
  Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J(J_row_major);
  for (int k = 0; k < 3; ++k) J.col(k) = weight_ * p.euler.G.col(k).cross(c);
  J.col(kOffsetIndex) = -weight_ * seconds_per_unit_ * (p.euler.R * dB);
  return true;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (!(max_step_deg > 0.0 && max_step_deg < 180.0)) return "max_step_deg must be in (0, 180)";
  return ProcrustesOptions::validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("max_step_deg", &max_step_deg);
  ProcrustesOptions::read(reader);
}

RotationResult estimate(const InterSensorData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  if (const auto problem = kabsch::input_problem(data)) return rotation_fit::failure(*problem);
  if (data.sweep.size() != data.B_sensor_nT.size())
    return rotation_fit::failure(Status::BadInput, "sweep has " + std::to_string(data.sweep.size()) + " entries for " +
                                                       std::to_string(data.B_sensor_nT.size()) + " samples");
  const time_series::Segments segments = time_series::segments(data.sweep);
  if (std::string problem = time_series::time_problem(data.time_s, segments); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  const Mat3 H = rotation_fit::cross_covariance(data.B_sensor_nT, data.B_reference_nT);
  if (std::string problem = rotation_fit::rank_problem(H, options.rank_tolerance); !problem.empty())
    return rotation_fit::failure(Status::Unobservable, problem);
  const double step_deg = time_series::largest_step_deg(data.B_sensor_nT, segments);
  if (step_deg > options.max_step_deg)
    return rotation_fit::failure(
        Status::Unobservable, "consecutive readings turn by up to " + std::to_string(step_deg) + " deg (max_step_deg " +
                                  std::to_string(options.max_step_deg) +
                                  "): static poses or a record too sparse to differentiate carry no skew");
  std::vector<Vec3> dB = time_series::rate_of_change(data.B_sensor_nT, data.time_s, segments);
  if (!(rotation_fit::rms_norm(dB) > 0.0))
    return rotation_fit::failure(Status::Unobservable, "the readings never change between samples: no skew");

  const SkewedObjective17 objective(data, std::move(dB));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  x.head<3>() = rotation_fit::euler_vector(nearest_rotation(H));
  RotationResult result = rotation_fit::minimize_rotation(
      objective, objective.scale_nT(), options.solver, &x,
      rotation_fit::TimeOffsetParameter{SkewedObjective17::kOffsetIndex, objective.seconds_per_unit()});
  rotation_fit::check_condition(options.max_condition_number, &result.summary);
  result.summary.reason = "start at the Kabsch answer and tau = 0; " + result.summary.reason;
  result.summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::paper_lm_skew
