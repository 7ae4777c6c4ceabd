#include "estimators/stage3/wahba_latency.hpp"

#include <chrono>
#include <cmath>

#include "estimators/stage3/wahba.hpp"

namespace mgtcal::wahba_latency {

LatentField::LatentField(std::vector<Mat3> C_nav_ins, std::vector<Vec3> rate_ins_rad_s, std::vector<Vec3> B_array_nT)
    : C_(std::move(C_nav_ins)),
      rate_rad_s_(std::move(rate_ins_rad_s)),
      B_array_nT_(std::move(B_array_nT)),
      scale_nT_(rotation_fit::rms_norm(B_array_nT_)),
      weight_(std::sqrt(2.0 / static_cast<double>(B_array_nT_.size())) / scale_nT_),
      seconds_per_unit_(1.0 / rotation_fit::rms_norm(rate_rad_s_)) {}

bool LatentField::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const std::size_t i = static_cast<std::size_t>(block);
  const Vec3& w_i = rate_rad_s_[i];
  const Mat3 C = C_[i] * so3_exp(w_i * p.delta_s);
  const Vec3 c = p.euler.R * B_array_nT_[i];
  Eigen::Map<Vec3> residual(r);
  residual = weight_ * (C * c - scale_nT_ * p.x_n);
  if (J_row_major == nullptr) return true;
  Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(J_row_major);
  for (int a = 0; a < 3; ++a) J.col(a) = weight_ * C * p.euler.G.col(a).cross(c);
  J.block<3, 3>(0, 3) = -weight_ * scale_nT_ * Mat3::Identity();
  J.col(kOffsetIndex) = weight_ * seconds_per_unit_ * C * w_i.cross(c);
  return true;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (!(max_latency_s > 0.0 && std::isfinite(max_latency_s))) return "max_latency_s must be positive and finite";
  if (!(min_correlation >= 0.0 && min_correlation <= 1.0)) return "min_correlation must be in [0, 1]";
  if (!(max_step_deg > 0.0 && max_step_deg < 180.0)) return "max_step_deg must be in (0, 180)";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (!(max_relative_residual > 0.0)) return "max_relative_residual must be positive";
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("max_latency_s", &max_latency_s);
  reader.read("min_correlation", &min_correlation);
  reader.read("max_step_deg", &max_step_deg);
  reader.read("max_condition_number", &max_condition_number);
  reader.read("max_relative_residual", &max_relative_residual);
  observability.read(reader);
}

namespace {

std::vector<double> norms(const std::vector<Vec3>& values) {
  std::vector<double> out;
  for (const Vec3& v : values) out.push_back(v.norm());
  return out;
}

/// The largest rotation between consecutive rows of a segment (deg).
double largest_attitude_step_deg(const std::vector<Mat3>& C, const time_series::Segments& segments) {
  double largest = 0.0;
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    for (std::size_t k = segments.begin[s] + 1; k < segments.end(s); ++k)
      largest = std::max(largest, rad_to_deg(rotation_angle_rad(C[k - 1].transpose() * C[k])));
  }
  return largest;
}

}  // namespace

time_series::Correlation latency_start(const InsData& data, const std::vector<Mat3>& C_nav_ins,
                                       const time_series::Segments& segments, double max_latency_s) {
  Vec3 b_nav = Vec3::Zero();
  std::vector<Vec3> b_array, b_ins;
  for (std::size_t i = 0; i < C_nav_ins.size(); ++i) {
    b_array.push_back(data.B_array_nT[i].normalized());
    b_nav += C_nav_ins[i] * b_array.back();
  }
  b_nav.normalize();
  for (const Mat3& C : C_nav_ins) b_ins.push_back(C.transpose() * b_nav);
  const std::vector<double> early = norms(time_series::rate_of_change(b_array, data.time_s, segments));
  const std::vector<double> late = norms(time_series::rate_of_change(b_ins, data.time_s, segments));
  return time_series::best_delay(early, late, segments, time_series::median_interval_s(data.time_s, segments),
                                 max_latency_s);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Mat3> C = observability::ins_rotations(data);
  if (auto failed = observability::early_failure(data, C, options, observability::Needs::TwoRotationAxes, 4))
    return *failed;
  const time_series::Segments segments = time_series::segments(data.sweep);
  if (std::string problem = time_series::time_problem(data.time_s, segments); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  const double step_deg = largest_attitude_step_deg(C, segments);
  if (step_deg > options.max_step_deg)
    return rotation_fit::failure(Status::Unobservable,
                                 "consecutive samples are up to " + std::to_string(step_deg) +
                                     " deg apart (max_step_deg " + std::to_string(options.max_step_deg) +
                                     "): static poses or a record too sparse to interpolate carry no latency");
  const bool gyro = data.gyro_ins_rad_s.size() == C.size();
  std::vector<Vec3> rates = gyro ? data.gyro_ins_rad_s : time_series::body_rate_rad_s(C, data.time_s, segments);
  if (gyro) {
    if (std::string problem = rotation_fit::non_finite(rates, "gyro_ins_rad_s"); !problem.empty())
      return rotation_fit::failure(Status::BadInput, problem);
  }
  if (!(rotation_fit::rms_norm(rates) > 0.0))
    return rotation_fit::failure(Status::Unobservable, "the attitude never changes between samples: no latency");

  const time_series::Correlation correlation = latency_start(data, C, segments, options.max_latency_s);
  const bool correlated = correlation.peak >= options.min_correlation;
  const double delta0_s = correlated ? correlation.delay_s : 0.0;
  const std::string start_note = correlated ? "start at the cross-correlation's latency " + std::to_string(delta0_s) +
                                                  " s (peak " + std::to_string(correlation.peak) + ")"
                                            : "start at latency 0 (cross-correlation peak " +
                                                  std::to_string(correlation.peak) + " below min_correlation)";

  Vec3 B_n = Vec3::Zero();
  for (std::size_t i = 0; i < C.size(); ++i) B_n += C[i] * so3_exp(rates[i] * delta0_s) * data.B_array_nT[i];
  B_n /= static_cast<double>(C.size());
  const LatentField model(C, std::move(rates), data.B_array_nT);
  Eigen::VectorXd x(7);
  x << Vec3::Zero(), B_n / model.scale_nT(), delta0_s / model.seconds_per_unit();
  RotationResult result = rotation_fit::minimize_rotation(
      model, model.scale_nT(), options.solver, &x,
      rotation_fit::TimeOffsetParameter{LatentField::kOffsetIndex, model.seconds_per_unit()});
  SolveSummary& summary = result.summary;
  summary.reason =
      start_note + (gyro ? "; the gyro's rates" : "; rates from the attitudes (no gyro)") + "; " + summary.reason;
  wahba::check_local_minimum(model.scale_nT(), options.max_relative_residual, "", &summary);
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::wahba_latency
