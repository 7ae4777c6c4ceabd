#include "estimators/stage1/paper_ls.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <limits>

#include "estimators/stage1/design.hpp"

namespace mgtcal::paper_ls {

namespace {

constexpr std::size_t kMinSamples = 10;  // ten unknowns in k

Eigen::VectorXd squared_scalars(const IntrinsicData& data) {
  return Eigen::Map<const Eigen::VectorXd>(data.scalar_nT.data(), static_cast<Eigen::Index>(data.scalar_nT.size()))
      .array()
      .square();
}

Vec3 centre(const Mat3& A, const Eigen::VectorXd& k) { return -0.5 * A.fullPivLu().solve(Vec3(k.segment<3>(6))); }

/// k10 - h^T A h for the k of eq. (12), zero for every k of the form of eq. (13).
double k10_inconsistency(const Eigen::VectorXd& k) {
  const Mat3 A = stage1::quadratic_part(k);
  const Vec3 h = centre(A, k);
  return k(9) - h.dot(A * h);
}

using stage1::format;

/// Eq. (14)'s problem: m_c, H and their scaled least squares.
struct Design {
  Eigen::MatrixXd M;
  Eigen::VectorXd H;
  stage1::ScaledLeastSquares ls;
  explicit Design(const IntrinsicData& data)
      : M(stage1::ten_term_design(data.raw_nT)), H(squared_scalars(data)), ls(M, H) {}
};

/// The calibration for the ten-term solution k over the design's d strongest directions, judged
/// by stage1::judge unless the design is rank deficient or A is not positive definite.
IntrinsicResult evaluate(const Design& design, int directions, const Eigen::VectorXd& k, const IntrinsicData& data,
                         const Options& options, stage1::Diagnosis diagnosis) {
  const stage1::ScaledLeastSquares& ls = design.ls;
  IntrinsicResult result;
  SolveSummary& summary = result.summary;
  summary.condition_number = ls.condition(directions);
  std::string why;
  summary.status =
      stage1::rank_verdict(ls.singular_values(), ls.rows(), directions, options.conditioning.max_condition, &why);
  summary.reason = "design " + why;
  if (summary.status != Status::Converged) return result;
  const Mat3 A = stage1::quadratic_part(k);
  IntrinsicParams params;
  if (!stage1::params_from_quadric(A, centre(A, k), &params, &summary)) return result;
  const Eigen::MatrixXd& M = design.M;
  const Eigen::VectorXd& H = design.H;
  Eigen::VectorXd k_identity = Eigen::VectorXd::Zero(10);
  k_identity.head<3>().setOnes();
  summary.iterations = 1;
  summary.initial_cost = 0.5 * (M * k_identity - H).squaredNorm();
  summary.final_cost = 0.5 * (M * k - H).squaredNorm();
  summary.reason += "; k10 - h^T A h = " + format(k10_inconsistency(k) / H.mean()) + " of mean H";
  stage1::judge(params, data.raw_nT, data.scalar_nT, stage1::ModelOrder::Full, options.conditioning, &result,
                diagnosis);
  return result;
}

/// Eq. (14) over all ten directions holds only where the data fix the tenth: its first-order
/// error bound kappa_10 * max(rho, eps) (rho the fit's noise floor) must stay within
/// max_error_bound, which a uniform field, whose tenth direction is the quadric itself, exceeds.
bool ten_directions_hold(const IntrinsicResult& plain, const stage1::ScaledLeastSquares& ls, const IntrinsicData& data,
                         const Options& options, std::string* why) {
  if (!plain.summary.usable()) return false;
  const double rho = stage1::noise_floor(plain.params, data.raw_nT, data.scalar_nT);
  const double bound = ls.condition(10) * std::max(rho, std::numeric_limits<double>::epsilon());
  *why = "error bound of the tenth direction " + format(bound);
  if (bound <= options.max_error_bound) return true;
  *why += " > max_error_bound " + format(options.max_error_bound) + " (a uniform field leaves it to k10 = h^T A h)";
  return false;
}

/// Eq. (14) over all ten directions, its reason prefixed with the design's figures; *holds says
/// whether the data fix the tenth direction (ten_directions_hold).
IntrinsicResult plain_fit(const Design& design, const IntrinsicData& data, const Options& options,
                          stage1::Diagnosis diagnosis, bool* holds) {
  const stage1::ScaledLeastSquares& ls = design.ls;
  IntrinsicResult plain =
      evaluate(design, 10, ls.rank_deficient(10) ? Eigen::VectorXd() : ls.solve(10), data, options, diagnosis);
  std::string bound;
  *holds = ten_directions_hold(plain, ls, data, options, &bound);
  plain.summary.reason = "ten-term design with raw condition number " + format(ls.raw_condition()) + ", scaled " +
                         format(ls.condition(10)) + "; eq. (14): " + plain.summary.reason +
                         (bound.empty() ? "" : "; " + bound);
  return plain;
}

IntrinsicResult fit(const IntrinsicData& data, const Options& options) {
  using stage1::Diagnosis;
  const Design design(data);
  const stage1::ScaledLeastSquares& ls = design.ls;
  bool holds = false;
  // With impose_k10 a plain fit whose verdict fails is replaced by the imposed one: what its data
  // lack is explained only where the imposed one has no verdict (below).
  IntrinsicResult plain =
      plain_fit(design, data, options, options.impose_k10 ? Diagnosis::Skip : Diagnosis::Explain, &holds);
  if (holds) return plain;
  if (!options.impose_k10) {
    // Whatever else the verdict found, the tenth direction is not fixed by these data.
    const std::string impose = "set impose_k10 (the default) to fix the tenth direction from k10 = h^T A h";
    if (plain.summary.usable()) plain.summary.status = Status::IllConditioned;
    plain.advice = plain.advice.empty() ? impose : impose + ", or " + plain.advice;
    return plain;
  }
  Eigen::VectorXd k;
  IntrinsicResult imposed = ls.rank_deficient(9) || stage1::constrained_solution(ls, k10_inconsistency, &k)
                                ? evaluate(design, 9, k, data, options, Diagnosis::Explain)
                                : stage1::failure(Status::NotPositiveDefinite, "k10 = h^T A h has no root");
  // An imposed answer without a verdict of its own (no fit, or no ellipsoid) leaves the plain
  // fit's verdict to say what the data lack.
  if (!imposed.estimated) {
    plain = plain_fit(design, data, options, Diagnosis::Explain, &holds);
    imposed.advice = plain.advice;
  }
  imposed.summary.reason =
      plain.summary.reason + "; with the weakest direction from k10 = h^T A h: " + imposed.summary.reason;
  return imposed;
}

}  // namespace

std::string Options::validate() const {
  if (!(max_error_bound > 0.0)) return "max_error_bound must be positive";
  if (std::string problem = conditioning.validate(); !problem.empty()) return problem;
  return outliers.validate();
}

void Options::read(OptionReader& reader) {
  reader.read("impose_k10", &impose_k10);
  reader.read("max_error_bound", &max_error_bound);
  conditioning.read(reader);
  outliers.read(reader);
}

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return stage1::estimate("paper_ls", data, options.validate(), stage1::FieldSource::Scalar, 0.0, options.outliers,
                          kMinSamples,
                          [&](const IntrinsicData& d, const std::vector<double>&) { return fit(d, options); });
}

DesignConditioning design_conditioning(const IntrinsicData& data) {
  if (data.raw_nT.size() < kMinSamples) return {kNaN, kNaN, kNaN};
  const Eigen::VectorXd unused_rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(data.raw_nT.size()));
  const stage1::ScaledLeastSquares ls(stage1::ten_term_design(data.raw_nT), unused_rhs);
  return {ls.raw_condition(), ls.condition(10), ls.condition(9)};
}

}  // namespace mgtcal::paper_ls
