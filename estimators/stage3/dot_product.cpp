#include "estimators/stage3/dot_product.hpp"

#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <sstream>

#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::dot_product {
namespace {

/// Mean of u_i . R B_i: the best constant c for R.
double best_constant(const Mat3& R, const std::vector<Vec3>& u, const std::vector<Vec3>& B) {
  double sum = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) sum += u[i].dot(R * B[i]);
  return sum / static_cast<double>(u.size());
}

/// Mean of (u_i . R B_i - c)^2 at the best c.
double invariant_spread(const Mat3& R, const std::vector<Vec3>& u, const std::vector<Vec3>& B) {
  const double c = best_constant(R, u, B);
  double sum = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) sum += std::pow(u[i].dot(R * B[i]) - c, 2);
  return sum / static_cast<double>(u.size());
}

struct LinearAnswer {
  Mat3 R = Mat3::Identity();
  bool isolated = false;     ///< the homogeneous system's null space is one-dimensional
  int null_dimension = 0;    ///< its dimension, when not isolated (at least 2)
  double condition_number = HUGE_VAL;
  std::string note;          ///< how the answer was obtained, and any choice it involved
  std::optional<rotation_fit::InputProblem> problem;
};

/// The span of the u_i: right singular vectors of the stacked u_i above the tolerance.
Eigen::MatrixXd u_span(const std::vector<Vec3>& u, double tolerance) {
  Eigen::MatrixXd U(u.size(), 3);
  for (std::size_t i = 0; i < u.size(); ++i) U.row(static_cast<Eigen::Index>(i)) = u[i].transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(U, Eigen::ComputeFullV);
  const Vec3 s = svd.singularValues();
  Eigen::Index r = 0;
  while (r < 3 && s(r) > tolerance * s(0)) ++r;
  return svd.matrixV().leftCols(r);
}

/// The sign of lambda (r = 2): from the sign of c = u . B_nav when known, else nearer the identity.
Mat3 resolve_sign(const Mat3& H, double lambda_c, const std::optional<Vec3>& B_nav_nT, const Vec3& u, std::string* note) {
  const Mat3 R_positive = nearest_rotation(H).transpose(), R_negative = nearest_rotation(-H).transpose();
  const double c_known = B_nav_nT ? u.dot(*B_nav_nT) : 0.0;
  if (B_nav_nT && std::abs(c_known) > 1e-6 * B_nav_nT->norm()) {
    *note += "; the u_i span a plane: R and its 180-degree turn about the plane's normal fit alike, the sign of "
             "u . B_nav_nT chose";
    return (lambda_c > 0.0) == (c_known > 0.0) ? R_positive : R_negative;
  }
  *note += "; the u_i span a plane: R and its 180-degree turn about the plane's normal fit alike, no B_nav_nT to "
           "choose, the one nearer the identity taken";
  return rotation_angle_rad(R_positive) <= rotation_angle_rad(R_negative) ? R_positive : R_negative;
}

LinearAnswer linear_solve(const std::vector<Vec3>& u, const std::vector<Vec3>& B, double scale_nT,
                          const std::optional<Vec3>& B_nav_nT, const Vec3& u_nav, const Options& options) {
  LinearAnswer answer;
  const Eigen::MatrixXd E = u_span(u, options.subspace_tolerance);
  const auto r = E.cols();
  if (r < 2) {
    answer.problem = rotation_fit::InputProblem{
        Status::Unobservable, "u is the same in the ins frame at every sample: only R^T u is determined"};
    return answer;
  }
  const Eigen::Index n = 3 * r + 1;
  Eigen::MatrixXd A(u.size(), n);
  for (std::size_t i = 0; i < u.size(); ++i) {
    const Eigen::VectorXd y = E.transpose() * u[i];
    const auto row = static_cast<Eigen::Index>(i);
    for (Eigen::Index j = 0; j < r; ++j) A.block(row, 3 * j, 1, 3) = y(j) * B[i].transpose() / scale_nT;
    A(row, n - 1) = -1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
  s.head(svd.singularValues().size()) = svd.singularValues();
  answer.condition_number = s(n - 2) > 0.0 ? s(0) / s(n - 2) : HUGE_VAL;
  answer.isolated = s(n - 2) > options.rank_tolerance * s(0);
  if (!answer.isolated) {
    answer.null_dimension = 1;
    while (answer.null_dimension < n && !(s(n - 1 - answer.null_dimension) > options.rank_tolerance * s(0)))
      ++answer.null_dimension;
    return answer;
  }
  const Eigen::VectorXd z = svd.matrixV().col(n - 1);
  const Mat3 H = Eigen::Map<const Eigen::MatrixXd>(z.data(), 3, r) * E.transpose();  // lambda R^T on span(E)
  answer.note = "linear (the u_i span " + std::to_string(r) + " directions)";
  if (r == 3) {
    answer.R = nearest_rotation(H.determinant() >= 0.0 ? H : Mat3(-H)).transpose();
  } else {
    answer.R = resolve_sign(H, z(n - 1), B_nav_nT, u_nav, &answer.note);
  }
  return answer;
}

}  // namespace

Invariant::Invariant(std::vector<Vec3> u_ins, std::vector<Vec3> B_array_nT)
    : u_ins_(std::move(u_ins)),
      B_array_nT_(std::move(B_array_nT)),
      scale_nT_(rotation_fit::rms_norm(B_array_nT_)),
      weight_(std::sqrt(2.0 / static_cast<double>(u_ins_.size())) / scale_nT_) {}

bool Invariant::jacobian(int block, const double* x, double* r, double* J_row_major) const {
  const Vec3 c = rotation_fit::euler_rotation(x) * B_array_nT_[block];
  r[0] = weight_ * (u_ins_[block].dot(c) - scale_nT_ * x[3]);
  const Vec3 g = rotation_fit::euler_left_jacobian(Vec3(x[0], x[1], x[2])).transpose() * c.cross(u_ins_[block]);
  Eigen::Map<Eigen::Vector4d> J(J_row_major);
  J << weight_ * g, -weight_ * scale_nT_;
  return true;
}

std::string Options::validate() const {
  if (!u_nav().allFinite() || !(u_nav().norm() > 0.0)) return "u_east, u_north, u_up must give a nonzero u";
  if (!(subspace_tolerance > 0.0 && subspace_tolerance < 1.0)) return "subspace_tolerance must be in (0, 1)";
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return "rank_tolerance must be in (0, 1)";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read("u_east", &u_east);
  reader.read("u_north", &u_north);
  reader.read("u_up", &u_up);
  reader.read("refine", &refine);
  reader.read("subspace_tolerance", &subspace_tolerance);
  reader.read("rank_tolerance", &rank_tolerance);
  reader.read("max_condition_number", &max_condition_number);
  reader.read(&solver);
  observability.read(reader);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  // Ten unknowns at most in the linear step (r = 3): nine of lambda R^T and lambda c.
  if (const auto problem = observability::check(data, observability::Needs::TwoRotationAxes, 10, options.observability))
    return rotation_fit::failure(*problem);

  const Vec3 u_nav = options.u_nav().normalized();
  const std::vector<Mat3> C = observability::ins_rotations(data);
  std::vector<Vec3> u(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) u[i] = C[i].transpose() * u_nav;
  const Invariant invariant(u, data.B_array_nT);
  const LinearAnswer linear = linear_solve(u, data.B_array_nT, invariant.scale_nT(), data.B_nav_nT, u_nav, options);
  if (linear.problem) return rotation_fit::failure(*linear.problem);
  const std::string unisolated = "the linear system does not isolate R (null space of dimension " +
                                 std::to_string(linear.null_dimension) + ")";
  if (!linear.isolated && !options.refine) return rotation_fit::failure(Status::Unobservable, unisolated);

  RotationResult result;
  SolveSummary& summary = result.summary;
  if (!options.refine) {
    result.R = linear.R;
    summary.status = Status::Converged;
    summary.reason = linear.note;
    summary.initial_cost = invariant_spread(Mat3::Identity(), u, data.B_array_nT);
    summary.final_cost = invariant_spread(result.R, u, data.B_array_nT);
    summary.condition_number = linear.condition_number;
  } else {
    Eigen::VectorXd x(4);
    x << rotation_fit::euler_vector(linear.R), best_constant(linear.R, u, data.B_array_nT) / invariant.scale_nT();
    summary = minimize(invariant, options.solver, &x);
    result.R = rotation_fit::euler_rotation(x.data());
    rotation_fit::scale_costs(invariant.scale_nT(), &summary);
    if (summary.covariance)
      summary.covariance = Eigen::MatrixXd(
          rotation_fit::rotation_vector_covariance(x.head<3>(), summary.covariance->topLeftCorner<3, 3>()));
    summary.reason = (linear.isolated ? linear.note : unisolated + "; LM from the identity") + "; then " + summary.reason;
  }
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::dot_product
