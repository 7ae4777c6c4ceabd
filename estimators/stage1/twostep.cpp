#include "estimators/stage1/twostep.hpp"

#include <Eigen/LU>
#include <cmath>

#include "estimators/stage1/design.hpp"

namespace mgtcal::twostep {

bool SquaredMagnitudeModel::jacobian(const Point& p, int k, double* r, double* J) const {
  const Vec3 u = (*raw_nT)[k] - p.h_nT;
  const Vec3 v = p.Q * u;
  const double F = (*F_nT)[k];
  r[0] = (v.squaredNorm() - F * F) / (2 * F * unit_nT);
  if (J != nullptr) {
    Eigen::Map<stage1::ParameterVector> gradient(J);
    gradient = stage1::half_squared_norm_gradient(p.Q, u, v, unit_nT) / (F * unit_nT);
  }
  return true;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (std::string problem = conditioning.validate(); !problem.empty()) return problem;
  return outliers.validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  conditioning.read(reader);
  outliers.read(reader);
}

namespace {

constexpr std::size_t kMinSamples = 10;  // nine unknowns after centring removes one equation
using stage1::format;
using Theta = Eigen::Matrix<double, 9, 1>;
using Row = Eigen::Matrix<double, 1, 9>;

/// L_k: z_k = L_k theta - c^T (I + E)^-1 c.
Row linear_terms(const Vec3& B) {
  Row L;
  L << 2 * B.transpose(), -B.x() * B.x(), -B.y() * B.y(), -B.z() * B.z(), -2 * B.x() * B.y(), -2 * B.x() * B.z(),
      -2 * B.y() * B.z();
  return L;
}

Mat3 A_of(const Eigen::VectorXd& theta) {
  Mat3 E;
  E << theta(3), theta(6), theta(7), theta(6), theta(4), theta(8), theta(7), theta(8), theta(5);
  return Mat3::Identity() + E;
}

/// c^T (I + E)^-1 c, the term that centring removes.
double offset_term(const Eigen::VectorXd& theta) {
  const Vec3 c = theta.head<3>();
  return c.dot(A_of(theta).fullPivLu().solve(c));
}

/// The centred problem with its weighted means, rows already weighted.
struct Centred {
  Eigen::MatrixXd L;  ///< uncentred rows L_k
  Eigen::VectorXd z;  ///< uncentred z_k
  Eigen::VectorXd w;  ///< weights 1 / (4 F_k^2)
  Row L_mean;
  double z_mean = 0.0;

  explicit Centred(const IntrinsicData& data) : L(data.raw_nT.size(), 9), z(data.raw_nT.size()), w(data.raw_nT.size()) {
    for (std::size_t k = 0; k < data.raw_nT.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      const double F = data.scalar_nT[k];
      L.row(i) = linear_terms(data.raw_nT[k]);
      z(i) = data.raw_nT[k].squaredNorm() - F * F;
      w(i) = 1.0 / (4 * F * F);
    }
    L_mean = (w.transpose() * L) / w.sum();
    z_mean = w.dot(z) / w.sum();
  }
  Eigen::MatrixXd design() const { return w.cwiseSqrt().asDiagonal() * (L.rowwise() - L_mean); }
  Eigen::VectorXd rhs() const { return w.cwiseSqrt().asDiagonal() * (z.array() - z_mean).matrix(); }
  /// The mean equation that centring drops, zero at the answer for noise-free data.
  double mean_equation(const Eigen::VectorXd& theta) const { return z_mean - L_mean.dot(theta) + offset_term(theta); }
  /// Weighted cost of the full (uncentred) model.
  double full_cost(const Eigen::VectorXd& theta) const {
    return 0.5 * w.dot(((L * theta).array() - offset_term(theta) - z.array()).square().matrix());
  }
};

struct StepOne {
  IntrinsicParams params;
  Status status = Status::NotPositiveDefinite;
  std::string reason;
};

/// Step 1: the centred estimate, or its weakest direction from the mean equation, whichever fits
/// the full model better.
StepOne step_one(const IntrinsicData& data, const stage1::ConditioningLimits& limits) {
  const Centred centred(data);
  const stage1::ScaledLeastSquares ls(centred.design(), centred.rhs());
  StepOne best;
  const std::string figures = "step 1: centred design with scaled condition number " + format(ls.condition(9)) + " (" +
                              format(ls.condition(8)) + " over 8 directions)";
  if (ls.rank_deficient(8)) {
    std::string why;
    best.status = stage1::rank_verdict(ls.singular_values(), ls.rows(), 8, limits.max_condition, &why);
    best.reason = "step 1: centred design " + why;
    return best;
  }
  best.reason = figures + "; I + E is not positive definite for either candidate";
  double best_cost = HUGE_VAL;
  const auto consider = [&](const Eigen::VectorXd& theta, const char* name) {
    const Mat3 A = A_of(theta);
    Mat3 Q;
    const double cost = centred.full_cost(theta);
    if (!pattern_factor(A, &Q) || !(cost < best_cost)) return;
    best_cost = cost;
    best.params.Q = Q;
    best.params.h_nT = A.fullPivLu().solve(Vec3(theta.head<3>()));
    best.status = Status::Converged;
    best.reason = figures + ", start: " + name;
  };
  if (!ls.rank_deficient(9)) consider(ls.solve(9), "centred estimate");
  Eigen::VectorXd theta;
  if (stage1::constrained_solution(
          ls, [&](const Eigen::VectorXd& t) { return centred.mean_equation(t); }, &theta))
    consider(theta, "centred estimate with its weakest direction from the mean equation");
  return best;
}

/// Steps 1 and 2 on data with scalar readings.
IntrinsicResult fit(const IntrinsicData& data, const Options& options) {
  const StepOne start = step_one(data, options.conditioning);
  if (start.status != Status::Converged) return stage1::failure(start.status, start.reason);
  const SquaredMagnitudeModel model{&data.raw_nT, &data.scalar_nT, stage1::rms(data.scalar_nT)};
  IntrinsicResult result =
      stage1::refine(model, start.params, options.solver, options.conditioning, data.raw_nT, data.scalar_nT);
  result.summary.reason = start.reason + "; step 2: " + result.summary.reason;
  return result;
}

}  // namespace

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return stage1::estimate("twostep", data, options.validate(), stage1::FieldSource::Scalar, 0.0, options.outliers,
                          kMinSamples,
                          [&](const IntrinsicData& d, const std::vector<double>&) { return fit(d, options); });
}

}  // namespace mgtcal::twostep
