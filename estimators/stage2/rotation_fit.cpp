#include "estimators/stage2/rotation_fit.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <sstream>

namespace mgtcal::rotation_fit {

Mat3 cross_covariance(const std::vector<Vec3>& source, const std::vector<Vec3>& target) {
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) H += target[i] * source[i].transpose();
  return H;
}

std::string rank_problem(const Mat3& H, double rank_tolerance) {
  const Vec3 s = Eigen::JacobiSVD<Mat3>(H).singularValues();
  if (s(1) > rank_tolerance * s(0)) return {};
  std::ostringstream out;
  out << "the readings span one direction only (singular values of the cross-covariance " << s(0) << ", " << s(1)
      << ", " << s(2) << "): the rotation about that direction is unobservable";
  return out.str();
}

Mat3 left_information(const std::vector<Vec3>& rotated_source) {
  Mat3 A = Mat3::Zero();
  for (const Vec3& c : rotated_source) A += c * c.transpose();
  return A.trace() * Mat3::Identity() - A;
}

double condition_of_information(const Mat3& information) {
  const Vec3 lambda = Eigen::SelfAdjointEigenSolver<Mat3>(information, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(lambda(0) > 0.0)) return HUGE_VAL;
  return std::sqrt(lambda(2) / lambda(0));
}

void check_condition(double max_condition_number, SolveSummary* summary) {
  if (summary->status != Status::Converged || !(summary->condition_number > max_condition_number)) return;
  std::ostringstream reason;
  reason << "; the data barely constrain a direction of the parameters: condition number " << summary->condition_number
         << " exceeds max_condition_number " << max_condition_number;
  summary->status = Status::IllConditioned;
  summary->reason += reason.str();
}

double rms_norm(const std::vector<Vec3>& values) {
  double sum = 0.0;
  for (const Vec3& v : values) sum += v.squaredNorm();
  return std::sqrt(sum / static_cast<double>(values.size()));
}

void scale_costs(double scale, SolveSummary* summary) {
  summary->initial_cost *= scale * scale;
  summary->final_cost *= scale * scale;
}

double mean_squared_residual(const Mat3& R, const std::vector<Vec3>& source, const std::vector<Vec3>& target) {
  double sum = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) sum += (R * source[i] - target[i]).squaredNorm();
  return sum / static_cast<double>(source.size());
}

std::string ProcrustesOptions::validate() const {
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return "rank_tolerance must be in (0, 1)";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  return {};
}

void ProcrustesOptions::read(OptionReader& reader) {
  reader.read("rank_tolerance", &rank_tolerance);
  reader.read("max_condition_number", &max_condition_number);
}

RotationResult procrustes_fit(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                              const ProcrustesOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Mat3 H = cross_covariance(source, target);
  if (std::string problem = rank_problem(H, options.rank_tolerance); !problem.empty())
    return failure(Status::Unobservable, problem);

  RotationResult result;
  result.R = nearest_rotation(H);
  SolveSummary& summary = result.summary;
  summary.iterations = 0;
  summary.initial_cost = mean_squared_residual(Mat3::Identity(), source, target);
  summary.final_cost = mean_squared_residual(result.R, source, target);

  std::vector<Vec3> rotated(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) rotated[i] = result.R * source[i];
  const Mat3 information = left_information(rotated);
  summary.condition_number = condition_of_information(information);
  const double n = static_cast<double>(source.size());
  const double sigma2 = summary.final_cost * n / (3.0 * n - 3.0);
  if (std::isfinite(summary.condition_number)) summary.covariance = Eigen::MatrixXd(sigma2 * information.inverse());

  summary.status = Status::Converged;
  summary.reason = "closed form (SVD)";
  check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

Mat3 euler_left_jacobian(const Vec3& e) {
  const Mat3 Rz_g = Rz(e(2));
  Mat3 G;
  G.col(0) = Rz_g * Ry(e(1)) * Vec3::UnitX();
  G.col(1) = Rz_g * Vec3::UnitY();
  G.col(2) = Vec3::UnitZ();
  return G;
}

Vec3 euler_vector(const Mat3& R) {
  const EulerZYX e = euler_zyx_angles(R);
  return Vec3(e.alpha_rad, e.beta_rad, e.gamma_rad);
}

Mat3 euler_rotation(const double* e) { return euler_zyx_matrix(e[0], e[1], e[2]); }

EulerPoint euler_point(const double* e) {
  // One cosine and sine per angle for both: G's columns Rz(g) Ry(b) e_x = (cg cb, sg cb, -sb) and
  // Rz(g) e_y = (-sg, cg, 0) are euler_left_jacobian's to the bit (its products only add exact
  // zeros), and R is euler_rotation's.
  const double ca = std::cos(e[0]), sa = std::sin(e[0]), cb = std::cos(e[1]), sb = std::sin(e[1]);
  const double cg = std::cos(e[2]), sg = std::sin(e[2]);
  Mat3 G;
  G << cg * cb, -sg, 0.0, sg * cb, cg, 0.0, -sb, 0.0, 1.0;
  return {euler_zyx_matrix_from_trig(ca, sa, cb, sb, cg, sg), G};
}

Eigen::MatrixXd rotation_covariance(const Eigen::VectorXd& x, const Eigen::MatrixXd& parameter_covariance,
                                    const std::optional<TimeOffsetParameter>& offset) {
  // The rotation vector moves by G de, the offset by seconds_per_unit dx(index).
  const Mat3 G = euler_left_jacobian(x.head<3>());
  const Mat3 angles = parameter_covariance.topLeftCorner<3, 3>();
  if (!offset) return Eigen::MatrixXd(G * angles * G.transpose());
  const double unit = offset->seconds_per_unit;
  Eigen::MatrixXd out(4, 4);
  out.topLeftCorner<3, 3>() = G * angles * G.transpose();
  out.topRightCorner<3, 1>() = unit * G * parameter_covariance.block<3, 1>(0, offset->index);
  out.bottomLeftCorner<1, 3>() = out.topRightCorner<3, 1>().transpose();
  out(3, 3) = unit * unit * parameter_covariance(offset->index, offset->index);
  return out;
}

std::string non_finite(const std::vector<Vec3>& values, const std::string& name) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!values[i].allFinite()) return name + "[" + std::to_string(i) + "] is not finite";
  }
  return {};
}

std::optional<InputProblem> pair_problem(const std::vector<Vec3>& source, const std::string& source_name,
                                         const std::vector<Vec3>& target, const std::string& target_name,
                                         std::size_t min_pairs) {
  if (source.size() != target.size())
    return InputProblem{Status::BadInput, source_name + " and " + target_name + " differ in length (" +
                                              std::to_string(source.size()) + " and " + std::to_string(target.size()) +
                                              ")"};
  if (source.size() < min_pairs)
    return InputProblem{Status::TooFewSamples,
                        std::to_string(source.size()) + " samples, at least " + std::to_string(min_pairs) + " needed"};
  for (const std::string& problem : {non_finite(source, source_name), non_finite(target, target_name)}) {
    if (!problem.empty()) return InputProblem{Status::BadInput, problem};
  }
  return std::nullopt;
}

RotationResult failure(const InputProblem& problem) { return failure(problem.status, problem.reason); }

RotationResult failure(Status status, std::string reason) {
  RotationResult result;
  result.summary.status = status;
  result.summary.reason = std::move(reason);
  return result;
}

}  // namespace mgtcal::rotation_fit
