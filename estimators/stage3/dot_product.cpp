#include "estimators/stage3/dot_product.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "estimators/solver/tall_svd.hpp"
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
  std::optional<Mat3> mirror;  ///< the candidate from the other sign of lambda, when no field chose
  bool isolated = false;       ///< the homogeneous system's null space is one-dimensional
  int null_dimension = 0;      ///< its dimension, when not isolated (at least 2)
  double condition_number = HUGE_VAL;
  std::string note;  ///< how the answer was obtained, and any choice it involved
  std::optional<rotation_fit::InputProblem> problem;
};

/// The span of the u_i: right singular vectors of the stacked u_i above the tolerance.
Eigen::MatrixXd u_span(const std::vector<Vec3>& u, double tolerance) {
  Eigen::MatrixXd U(u.size(), 3);
  for (std::size_t i = 0; i < u.size(); ++i) U.row(static_cast<Eigen::Index>(i)) = u[i].transpose();
  const TallSvd svd = tall_svd(U, true);
  const Vec3 s = svd.singular_values;
  Eigen::Index r = 0;
  while (r < 3 && s(r) > tolerance * s(0)) ++r;
  return svd.V.leftCols(r);
}

/// A candidate rotation and its invariant spread (nT^2).
struct Candidate {
  Mat3 R;
  double spread_nT2;
};

/// Between R and its mirror when no field fixes the sign of c: the one that fits clearly better
/// (by options.mirror_cost_ratio), else the one nearer the identity (misalignments are small).
/// True when a is chosen. The round-off floor keeps two exact fits (spreads ~ (eps S)^2) from
/// being told apart by noise.
bool pick_first(const Candidate& a, const Candidate& b, double scale_nT, const Options& options, std::string* note) {
  const double floor_nT2 = std::numeric_limits<double>::epsilon() * scale_nT * scale_nT;
  const double spread_a = a.spread_nT2 + floor_nT2, spread_b = b.spread_nT2 + floor_nT2;
  if (std::max(spread_a, spread_b) > options.mirror_cost_ratio * std::min(spread_a, spread_b)) {
    *note += "; the mirror candidate fits the invariant clearly worse";
    return spread_a <= spread_b;
  }
  *note +=
      "; R and its mirror candidate (a 180-degree turn) fit alike and no (usable) B_nav_nT chooses: the one "
      "nearer the identity taken";
  return rotation_angle_rad(a.R) <= rotation_angle_rad(b.R);
}

std::string unisolated_reason(const LinearAnswer& linear) {
  return "the linear system does not isolate R (null space of dimension " + std::to_string(linear.null_dimension) + ")";
}

/// |u . B_nav| below this fraction of |B_nav| does not give the sign of c: a model's field (WMM's
/// uncertainty is ~0.3 % of |B|) cannot be trusted for the sign of so small a component.
constexpr double kMinSignFraction = 0.01;

/// The sign of lambda, that is, R or its mirror (from -H). The sign of c = u . B_nav decides
/// when B_nav_nT is known; otherwise both stay candidates. Not det(H): with INS attitude noise
/// turntable u_i span a third direction only with noise, and det(H) is then a coin toss.
void resolve_sign(const Mat3& H, double lambda_c, const std::optional<Vec3>& B_nav_nT, const Vec3& u_nav,
                  LinearAnswer* answer) {
  const Mat3 R_positive = nearest_rotation(H).transpose(), R_negative = nearest_rotation(-H).transpose();
  const double c_known = B_nav_nT ? u_nav.dot(*B_nav_nT) : 0.0;
  if (B_nav_nT && std::abs(c_known) > kMinSignFraction * B_nav_nT->norm()) {
    answer->note += "; the sign of u . B_nav_nT chose between R and its mirror candidate";
    answer->R = (lambda_c > 0.0) == (c_known > 0.0) ? R_positive : R_negative;
    return;
  }
  answer->R = R_positive;
  answer->mirror = R_negative;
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
  const TallSvd svd = tall_svd(A, true);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
  s.head(svd.singular_values.size()) = svd.singular_values;
  answer.condition_number = s(n - 2) > 0.0 ? s(0) / s(n - 2) : HUGE_VAL;
  answer.isolated = s(n - 2) > options.rank_tolerance * s(0);
  if (!answer.isolated) {
    answer.null_dimension = 1;
    while (answer.null_dimension < n && !(s(n - 1 - answer.null_dimension) > options.rank_tolerance * s(0)))
      ++answer.null_dimension;
    return answer;
  }
  const Eigen::VectorXd z = svd.V.col(n - 1);
  const Mat3 H = Eigen::Map<const Eigen::MatrixXd>(z.data(), 3, r) * E.transpose();  // lambda R^T on span(E)
  answer.note = "linear (the u_i span " + std::to_string(r) + " directions)";
  resolve_sign(H, z(n - 1), B_nav_nT, u_nav, &answer);
  return answer;
}

/// The linear answer as it stands (refine = false).
RotationResult linear_only(const std::vector<Vec3>& u, const std::vector<Vec3>& B, const LinearAnswer& linear,
                           double scale_nT, const Options& options) {
  RotationResult result;
  SolveSummary& summary = result.summary;
  summary.reason = linear.note;
  Candidate chosen{linear.R, invariant_spread(linear.R, u, B)};
  if (linear.mirror) {
    const Candidate mirror{*linear.mirror, invariant_spread(*linear.mirror, u, B)};
    if (!pick_first(chosen, mirror, scale_nT, options, &summary.reason)) chosen = mirror;
  }
  result.R = chosen.R;
  summary.status = Status::Converged;
  summary.initial_cost = invariant_spread(Mat3::Identity(), u, B);
  summary.final_cost = chosen.spread_nT2;
  summary.condition_number = linear.condition_number;
  return result;
}

/// LM on the invariant from R (over the Euler angles and c / S).
RotationResult refine_from(const Invariant& invariant, const std::vector<Vec3>& u, const std::vector<Vec3>& B,
                           const Mat3& R, const Options& options) {
  Eigen::VectorXd x(4);
  x << rotation_fit::euler_vector(R), best_constant(R, u, B) / invariant.scale_nT();
  return rotation_fit::minimize_rotation(invariant, invariant.scale_nT(), options.solver, &x);
}

/// The refinement from the linear answer, or from the identity when the linear system leaves R
/// free; with two sign candidates, both are refined and pick_first() chooses between the minima.
RotationResult refined(const Invariant& invariant, const std::vector<Vec3>& u, const std::vector<Vec3>& B,
                       const LinearAnswer& linear, const Options& options) {
  if (!linear.isolated) {
    RotationResult result = refine_from(invariant, u, B, Mat3::Identity(), options);
    result.summary.reason = unisolated_reason(linear) + "; LM from the identity; then " + result.summary.reason;
    return result;
  }
  std::string note = linear.note;
  RotationResult result = refine_from(invariant, u, B, linear.R, options);
  if (linear.mirror) {
    RotationResult other = refine_from(invariant, u, B, *linear.mirror, options);
    const bool take_other =
        other.summary.usable() && (!result.summary.usable() || !pick_first({result.R, result.summary.final_cost},
                                                                           {other.R, other.summary.final_cost},
                                                                           invariant.scale_nT(), options, &note));
    if (take_other) result = std::move(other);
  }
  result.summary.reason = note + "; then " + result.summary.reason;
  return result;
}

}  // namespace

Invariant::Invariant(std::vector<Vec3> u_ins, std::vector<Vec3> B_array_nT)
    : u_ins_(std::move(u_ins)),
      B_array_nT_(std::move(B_array_nT)),
      scale_nT_(rotation_fit::rms_norm(B_array_nT_)),
      weight_(std::sqrt(2.0 / static_cast<double>(u_ins_.size())) / scale_nT_) {}

bool Invariant::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const Vec3 c = p.euler.R * B_array_nT_[block];
  r[0] = weight_ * (u_ins_[block].dot(c) - scale_nT_ * p.x_c);
  if (J_row_major == nullptr) return true;
  const Vec3 g = p.euler.G.transpose() * c.cross(u_ins_[block]);
  Eigen::Map<Eigen::Vector4d> J(J_row_major);
  J << weight_ * g, -weight_ * scale_nT_;
  return true;
}

std::string Options::validate() const {
  if (std::string problem = u.validate("u"); !problem.empty()) return problem;
  if (!(subspace_tolerance > 0.0 && subspace_tolerance < 1.0)) return "subspace_tolerance must be in (0, 1)";
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return "rank_tolerance must be in (0, 1)";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (!(mirror_cost_ratio > 1.0)) return "mirror_cost_ratio must be above 1";
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read("u", &u);
  reader.read("refine", &refine);
  reader.read("subspace_tolerance", &subspace_tolerance);
  reader.read("rank_tolerance", &rank_tolerance);
  reader.read("max_condition_number", &max_condition_number);
  reader.read("mirror_cost_ratio", &mirror_cost_ratio);
  reader.read(&solver);
  observability.read(reader);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  // Ten unknowns at most in the linear step (r = 3): nine of lambda R^T and lambda c.
  const std::vector<Mat3> C = observability::ins_rotations(data);
  if (auto failed = observability::early_failure(data, C, options, observability::Needs::TwoRotationAxes, 10))
    return *failed;

  const Vec3 u_nav = options.u.nav().normalized();
  std::vector<Vec3> u(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) u[i] = C[i].transpose() * u_nav;
  const Invariant invariant(u, data.B_array_nT);
  const LinearAnswer linear = linear_solve(u, data.B_array_nT, invariant.scale_nT(), data.B_nav_nT, u_nav, options);
  if (linear.problem) return rotation_fit::failure(*linear.problem);
  if (!linear.isolated && !options.refine)
    return rotation_fit::failure(Status::Unobservable, unisolated_reason(linear));

  RotationResult result = options.refine ? refined(invariant, u, data.B_array_nT, linear, options)
                                         : linear_only(u, data.B_array_nT, linear, invariant.scale_nT(), options);
  SolveSummary& summary = result.summary;
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::dot_product
