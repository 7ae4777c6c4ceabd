#include "estimators/stage1/verdict.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "estimators/solver/tall_svd.hpp"
#include "estimators/stage1/design.hpp"
#include "estimators/stage1/parameters.hpp"

namespace mgtcal::stage1 {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// r_i / F and its Jacobian in units of F (ml's magnitude model at p).
Eigen::MatrixXd magnitude_jacobian(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT,
                                   const std::vector<double>& F_nT, double unit_nT, Eigen::VectorXd* r) {
  Eigen::MatrixXd J(static_cast<Eigen::Index>(raw_nT.size()), kParameters);
  r->resize(J.rows());
  for (std::size_t i = 0; i < raw_nT.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const Vec3 u = raw_nT[i] - p.h_nT;
    const Vec3 v = p.Q * u;
    const double norm = std::max(v.norm(), kEps * unit_nT);
    (*r)(row) = (v.norm() - F_nT[i]) / unit_nT;
    J.row(row) = half_squared_norm_gradient(p.Q, u, v, unit_nT).transpose() / (norm * unit_nT);
  }
  return J;
}

/// First-order covariance sigma^2 T (T^T J^T J T)^-1 T^T in units of F, T = parameter_basis(model);
/// +inf where J T is singular. From the Gram matrix where J T is well conditioned (gram_inverse),
/// as accurate there as the covariance's own first-order approximation; else from the SVD of J T.
Eigen::MatrixXd covariance_in_field_units(const Eigen::MatrixXd& J, ModelOrder model, const Eigen::VectorXd& r) {
  const Eigen::MatrixXd T = parameter_basis(model);
  const Eigen::MatrixXd JT = J * T;
  const auto in_nine_parameters = [&](const Eigen::MatrixXd& X) -> Eigen::MatrixXd { return T * X * T.transpose(); };
  const Eigen::Index k = JT.cols();
  const double dof = static_cast<double>(std::max<Eigen::Index>(J.rows() - k, 1));
  const double sigma2 = std::max(r.squaredNorm() / dof, kEps * kEps);
  if (Eigen::MatrixXd inverse; gram_inverse(JT, &inverse)) return in_nine_parameters(sigma2 * inverse);
  const TallSvd svd = tall_svd(JT, true);
  Eigen::VectorXd inverse_s2(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const double s = svd.singular_values(j);
    inverse_s2(j) = s > 0.0 ? 1.0 / (s * s) : HUGE_VAL;
  }
  return in_nine_parameters(svd.V * (sigma2 * inverse_s2).asDiagonal() * svd.V.transpose());
}

/// The largest sd of a covariance in units of F, relative: Q's entries over its mean scale s and
/// h over the readings' radius F / s. Whatever unit the readings are in (counts with F in nT),
/// this is the sd relative to the field; for readings in F's unit (s about one) it is the plain sd.
double max_relative_sd(const Eigen::MatrixXd& covariance_in_F, double s) {
  ParameterVector relative;
  relative.head<6>().setConstant(1.0 / s);
  relative.tail<3>().setConstant(s);
  return std::sqrt((relative.cwiseAbs2().asDiagonal() * covariance_in_F.diagonal()).maxCoeff());
}

double mean_scale(const IntrinsicParams& p) { return p.Q.norm() / std::sqrt(3.0); }

std::string vector_text(const Vec3& v) {
  const Vec3 u = v.normalized() * (v.normalized().maxCoeff() < -v.normalized().minCoeff() ? -1.0 : 1.0);
  return "(" + format(u.x()) + ", " + format(u.y()) + ", " + format(u.z()) + ")";
}

const char* const kOneAxisAdvice =
    "rotate the sensor about a second axis as well (the sphere and diagonal models need two axes, the full model "
    "three or a tumble through all orientations); a sensor that can only turn about this axis (a vehicle, a boat) "
    "can be calibrated for heading alone: mgtcal calibrate --heading-only (offsets and scales in the plane of the "
    "turn, the vertical from a field model or as recorded)";

/// The calibrated directions Q (Bm - h) / |Q (Bm - h)|, the non-finite ones left out.
std::vector<Vec3> unit_directions(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT) {
  std::vector<Vec3> directions;
  directions.reserve(raw_nT.size());
  for (const Vec3& b : raw_nT) {
    const Vec3 u = p.apply(b).normalized();
    if (u.allFinite()) directions.push_back(u);
  }
  return directions;
}

/// The best-fitting plane of directions (not empty) through their mean.
struct Plane {
  double rms = 0.0;  ///< rms distance of the directions from it
  Vec3 normal = Vec3::UnitZ();
};
Plane fitted_plane(const std::vector<Vec3>& directions) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& u : directions) mean += u;
  mean /= static_cast<double>(directions.size());
  Mat3 scatter = Mat3::Zero();
  for (const Vec3& u : directions)
    scatter += (u - mean) * (u - mean).transpose() / static_cast<double>(directions.size());
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(scatter);
  return Plane{std::sqrt(std::max(eigen.eigenvalues()(0), 0.0)), eigen.eigenvectors().col(0)};
}

/// The cell centres: the Fibonacci lattice, kCoverageCells nearly equal-area points.
const std::vector<Vec3>& cell_centres() {
  static const std::vector<Vec3> centres = [] {
    std::vector<Vec3> c;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int j = 0; j < kCoverageCells; ++j) {
      const double z = 1.0 - (2.0 * j + 1.0) / kCoverageCells, radius = std::sqrt(1.0 - z * z);
      c.emplace_back(radius * std::cos(golden * j), radius * std::sin(golden * j), z);
    }
    return c;
  }();
  return centres;
}

/// Of the kCoverageCells cells those holding at least one of the directions, each direction in
/// the cell of its nearest centre (the first of equals).
double cell_fraction(const std::vector<Vec3>& directions) {
  const std::vector<Vec3>& centres = cell_centres();
  std::vector<bool> hit(kCoverageCells, false);
  for (const Vec3& u : directions) {
    std::size_t best = 0;
    double best_closeness = u.dot(centres[0]);
    for (std::size_t j = 1; j < centres.size(); ++j) {
      if (const double closeness = u.dot(centres[j]); closeness > best_closeness) {
        best = j;
        best_closeness = closeness;
      }
    }
    hit[best] = true;
  }
  return static_cast<double>(std::count(hit.begin(), hit.end(), true)) / kCoverageCells;
}

/// The readings' mean and rms distance from it.
struct Spread {
  Vec3 mean = Vec3::Zero();
  double rms = 0.0;
};
Spread spread_of(const std::vector<Vec3>& raw_nT) {
  Spread out;
  for (const Vec3& b : raw_nT) out.mean += b / static_cast<double>(raw_nT.size());
  double spread2 = 0.0;
  for (const Vec3& b : raw_nT) spread2 += (b - out.mean).squaredNorm() / static_cast<double>(raw_nT.size());
  out.rms = std::sqrt(spread2);
  return out;
}

/// The readings about their mean in units of their rms distance from it (spread_of(raw_nT)): the
/// recording's own frame, whatever a fit made of it. Not finite for readings that do not change.
std::vector<Vec3> about_their_mean(const std::vector<Vec3>& raw_nT, const Spread& spread) {
  std::vector<Vec3> centred;
  centred.reserve(raw_nT.size());
  for (const Vec3& b : raw_nT) centred.push_back((b - spread.mean) / spread.rms);
  return centred;
}

/// The plane of the directions of the readings about their mean (about_their_mean), whatever a
/// fit made of them: one rotation axis leaves the raw readings on a planar ellipse, and an affine
/// map keeps them planar. Zero rms where no reading has a direction.
Plane raw_plane(const std::vector<Vec3>& centred) {
  const std::vector<Vec3> directions = unit_directions(IntrinsicParams{}, centred);
  return directions.empty() ? Plane{} : fitted_plane(directions);
}

std::string one_axis_finding(const Plane& plane) {
  return "the readings turn about one axis only (directions within " + format(plane.rms) + " of the plane normal to " +
         vector_text(plane.normal) + " in the sensor frame)";
}

/// The 4 x 4 homogeneous matrix of the quadric w (ten-term order): [A, b / 2; b^T / 2, c].
Eigen::Matrix4d homogeneous(const Eigen::VectorXd& w) {
  Eigen::Matrix4d H;
  H.topLeftCorner<3, 3>() = quadratic_part(w);
  H.block<3, 1>(0, 3) = H.block<1, 3>(3, 0).transpose() = w.segment<3>(6) / 2;
  H(3, 3) = w(9);
  return H;
}

/// The rms distance of the points x from the nearer of the planes m1 . (x, 1) = 0, m2 . (x, 1) = 0.
double rms_distance_to_nearer_plane(const std::vector<Vec3>& x, const Eigen::Vector4d& m1, const Eigen::Vector4d& m2) {
  const auto distance = [](const Eigen::Vector4d& m, const Vec3& u) {
    return std::abs(m.head<3>().dot(u) + m(3)) / m.head<3>().norm();
  };
  double sum = 0.0;
  for (const Vec3& u : x) sum += std::pow(std::min(distance(m1, u), distance(m2, u)), 2);
  return std::sqrt(sum / static_cast<double>(x.size()));
}

/// The plane pair of readings on two circles, if they are: the readings about their mean
/// (about_their_mean; a fit's centre could be anything where the data do not determine it) leave
/// the ellipsoid and the pair of their planes in the two weakest directions of their ten-term
/// design (an affine map keeps circles planar). A pair is the member of that pencil whose
/// homogeneous matrix has rank two, with one positive and one negative eigenvalue:
/// l+ v+ v+^T + l- v- v-^T = sym(m1 m2^T), m1,2 = sqrt(l+) v+ +- sqrt(-l-) v-, the planes
/// m . (x, 1) = 0 (parallel for one axis at two tilts). It is the readings' only if they lie on those planes, within kOneCircleSpread of
/// their rms spread as one circle does: the weak directions of three circles' design can hold a
/// rank-two member that they do not lie on.
bool plane_pair(const std::vector<Vec3>& centred, Vec3* n1, Vec3* n2) {
  const Eigen::MatrixXd design = ten_term_design(centred);
  if (!design.allFinite()) return false;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(design, Eigen::ComputeThinV);
  const Eigen::VectorXd w8 = svd.matrixV().col(8), w9 = svd.matrixV().col(9);
  const Eigen::Matrix4d H8 = homogeneous(w8), H9 = homogeneous(w9);
  // det(H8 - t H9) = 0: the generalised eigenvalues of the pencil.
  const Eigen::GeneralizedEigenSolver<Eigen::Matrix4d> pencil(H8, H9);
  for (int j = 0; j < 4; ++j) {
    const std::complex<double> t = pencil.alphas()(j) / pencil.betas()(j);
    const bool infinite = std::abs(pencil.betas()(j)) < 1e-12 * std::abs(pencil.alphas()(j));
    // A pair of planes has rank two, a double root of the pencil's determinant, which noise splits
    // into two nearly real ones.
    if (!infinite && (std::abs(t.imag()) > 1e-2 * (1.0 + std::abs(t)) || !std::isfinite(t.real()))) continue;
    const Eigen::VectorXd w = infinite ? w9 : Eigen::VectorXd(w8 - t.real() * w9);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(homogeneous(w));
    const Eigen::Vector4d h = eigen.eigenvalues();  // ascending
    // Rank two with l- = h(0) < 0 < h(3) = l+: the middle two small beside both.
    if (!(std::max(std::abs(h(1)), std::abs(h(2))) < 0.05 * std::min(-h(0), h(3)))) continue;
    const Eigen::Vector4d a = std::sqrt(h(3)) * eigen.eigenvectors().col(3);
    const Eigen::Vector4d b = std::sqrt(-h(0)) * eigen.eigenvectors().col(0);
    // Also false for a plane at infinity (a zero normal): the distances are then NaN.
    if (!(rms_distance_to_nearer_plane(centred, a + b, a - b) < kOneCircleSpread)) continue;
    *n1 = (a + b).head<3>();
    *n2 = (a - b).head<3>();
    return true;
  }
  return false;
}

/// What the recording lacks and what to do, for a fit whose parameters it does not determine.
void explain_missing_motion(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const Eigen::MatrixXd& J,
                            const Eigen::VectorXd& r, ModelOrder model, const ConditioningLimits& limits,
                            FitVerdict* out) {
  const std::vector<Vec3> centred = about_their_mean(raw_nT, spread_of(raw_nT));
  if (const Plane raw = raw_plane(centred); raw.rms < kOneCircleSpread) {
    out->reason += "; " + one_axis_finding(raw);
    out->advice = kOneAxisAdvice;
    return;
  }
  const std::string covered =
      format(100 * cell_fraction(unit_directions(p, raw_nT))) + " % of the sphere's directions covered";
  Vec3 n1, n2;
  const bool pair = model == ModelOrder::Full && plane_pair(centred, &n1, &n2);
  // Normals within about 6 degrees (kOneCircleSpread) are one axis's circles at two tilts.
  if (pair && n1.normalized().cross(n2.normalized()).norm() < kOneCircleSpread) {
    out->reason += "; the readings lie on two parallel circles, rotations about one axis only at two tilts (" +
                   covered + ", planes normal to " + vector_text(n1) + ")";
    out->advice = kOneAxisAdvice;
  } else if (pair) {
    out->reason += "; the readings lie on two circles, rotations about two axes only (" + covered +
                   ", planes normal to " + vector_text(n1) + " and " + vector_text(n2) + ")";
    out->advice = "add a rotation about the third axis " + vector_text(n1.cross(n2)) +
                  " or tumble the sensor through all orientations";
  } else {
    out->reason += "; " + covered;
    out->advice = "turn the sensor through more orientations (ideally all of them)";
  }
  for (ModelOrder lower : {ModelOrder::Diagonal, ModelOrder::Sphere}) {
    if (parameter_count(lower) >= parameter_count(model)) continue;
    const double sd = max_relative_sd(covariance_in_field_units(J, lower, r), mean_scale(p));
    if (sd <= limits.max_parameter_sd) {
      out->advice += ", or fit fewer parameters: these data determine the " + to_string(lower) +
                     " model's to an sd of " + format(sd) + " (estimator `" + to_string(lower) + "`)";
      return;
    }
  }
}

}  // namespace

std::string to_string(ModelOrder model) {
  return model == ModelOrder::Full ? "full" : model == ModelOrder::Diagonal ? "diagonal" : "sphere";
}

int parameter_count(ModelOrder model) { return model == ModelOrder::Full ? 9 : model == ModelOrder::Diagonal ? 6 : 4; }

Eigen::MatrixXd design_columns(ModelOrder model) {
  if (model == ModelOrder::Full) return Eigen::MatrixXd::Identity(10, 10);
  const int k = parameter_count(model);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(10, k + 1);
  if (model == ModelOrder::Diagonal) {
    for (int j = 0; j < 3; ++j) C(j, j) = 1.0;  // x^2, y^2, z^2
  } else {
    C.block<3, 1>(0, 0).setOnes();  // |x|^2
  }
  for (int j = 0; j < 4; ++j) C(6 + j, k - 3 + j) = 1.0;  // x, y, z, 1
  return C;
}

Eigen::MatrixXd parameter_basis(ModelOrder model) {
  // Order (q11, q13, q21, q22, q23, q33, hx, hy, hz).
  if (model == ModelOrder::Full) return Eigen::MatrixXd::Identity(kParameters, kParameters);
  const int k = parameter_count(model);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(kParameters, k);
  const int diagonal[3] = {0, 3, 5};
  for (int j = 0; j < 3; ++j) T(diagonal[j], model == ModelOrder::Diagonal ? j : 0) = 1.0;
  for (int j = 0; j < 3; ++j) T(6 + j, k - 3 + j) = 1.0;
  return T;
}

std::string ConditioningLimits::validate() const {
  if (!(max_condition >= 1.0)) return "max_condition must be at least 1";
  if (!(max_parameter_sd > 0.0)) return "max_parameter_sd must be positive";
  if (!(max_misfit > 0.0)) return "max_misfit must be positive";
  return {};
}

void ConditioningLimits::read(OptionReader& reader) {
  reader.read("max_condition", &max_condition);
  reader.read("max_parameter_sd", &max_parameter_sd);
  reader.read("max_misfit", &max_misfit);
}

Coverage direction_coverage(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT) {
  const std::vector<Vec3> directions = unit_directions(p, raw_nT);
  if (directions.empty()) return Coverage{};
  const Plane plane = fitted_plane(directions);
  return Coverage{cell_fraction(directions), plane.rms, plane.normal};
}

FitVerdict fit_verdict(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT,
                       ModelOrder model, const ConditioningLimits& limits, Diagnosis diagnosis) {
  FitVerdict out;
  const double F = rms(F_nT);
  const int k = parameter_count(model);
  // About the centre in units of the readings' radius F / s, so that the design's columns are of
  // order one whatever the readings' unit.
  const double radius = F / mean_scale(p);
  std::vector<Vec3> centred;
  for (const Vec3& b : raw_nT) centred.push_back((b - p.h_nT) / radius);
  // Not column-scaled: in units of the field every column is of order one for readings that
  // surround the centre, while a column that the poses leave at the noise level must stay small.
  const Eigen::MatrixXd design = ten_term_design(centred);
  // The k strongest directions decide the verdict: from the Gram matrix unless they are too weak.
  const Eigen::MatrixXd model_design = design * design_columns(model);
  const Eigen::VectorXd s = leading_svd(model_design, k, false).singular_values;
  std::string figures;
  out.status = rank_verdict(s, static_cast<Eigen::Index>(raw_nT.size()), k, limits.max_condition, &figures);
  out.condition = condition(s, k);
  Eigen::VectorXd r;
  const Eigen::MatrixXd J = magnitude_jacobian(p, raw_nT, F_nT, F, &r);
  const Eigen::MatrixXd covariance = covariance_in_field_units(J, model, r);
  out.max_relative_sd = max_relative_sd(covariance, mean_scale(p));
  out.misfit = r.norm() / std::sqrt(static_cast<double>(std::max<Eigen::Index>(r.size(), 1)));
  ParameterVector to_nT = ParameterVector::Ones();
  to_nT.tail<3>().setConstant(F);
  out.covariance = to_nT.asDiagonal() * covariance * to_nT.asDiagonal();
  out.reason = to_string(model) + "-model verdict: design about the centre " + figures + ", largest parameter sd " +
               format(out.max_relative_sd) + " of the field, rms total-field residual " + format(out.misfit * F) +
               " nT (" + format(100 * out.misfit) + " % of the field)";
  if (out.status == Status::Converged && out.misfit > limits.max_misfit) {
    out.status = Status::IllConditioned;
    out.reason += " > max_misfit " + format(limits.max_misfit) + ": the model does not describe the readings";
    out.advice =
        "check that the field magnitude is in the readings' unit and that the field was steady (no magnet "
        "or vehicle moving nearby), or reject outliers (outlier_rounds)";
    // A one-axis turn lets a full fit wander off the ellipse: the missing motion is the finding.
    if (const Plane raw = raw_plane(about_their_mean(raw_nT, spread_of(raw_nT)));
        diagnosis == Diagnosis::Explain && raw.rms < kOneCircleSpread) {
      out.reason += "; " + one_axis_finding(raw);
      out.advice = kOneAxisAdvice;
    }
    return out;
  }
  if (out.status == Status::Converged && !(out.max_relative_sd <= limits.max_parameter_sd)) {
    out.status = Status::IllConditioned;
    out.reason +=
        ": the data do not determine the parameters (sd > max_parameter_sd " + format(limits.max_parameter_sd) + ")";
  }
  if (out.status != Status::Converged && diagnosis == Diagnosis::Explain) {
    explain_missing_motion(p, raw_nT, J, r, model, limits, &out);
  }
  return out;
}

TurnPlane turn_plane(const std::vector<Vec3>& raw_nT) {
  const Plane plane = raw_plane(about_their_mean(raw_nT, spread_of(raw_nT)));
  return {plane.normal, plane.rms};
}

std::string direction_text(const Vec3& v) { return vector_text(v); }

std::string advice_without_fit(const std::vector<Vec3>& raw_nT) {
  const Spread spread = spread_of(raw_nT);
  if (!(spread.rms > 1e-6 * spread.mean.norm()))
    return "the readings do not change: turn the sensor through many orientations";
  if (const Plane raw = raw_plane(about_their_mean(raw_nT, spread)); raw.rms < kOneCircleSpread)
    return one_axis_finding(raw) + ": " + kOneAxisAdvice;
  return "turn the sensor through more orientations (ideally all of them), reject outliers (outlier_rounds) or fit "
         "fewer parameters (estimator `diagonal` or `sphere`)";
}

FitVerdict judge(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT,
                 ModelOrder model, const ConditioningLimits& limits, IntrinsicResult* result, Diagnosis diagnosis) {
  FitVerdict v = fit_verdict(p, raw_nT, F_nT, model, limits, diagnosis);
  result->params = p;
  result->estimated = true;
  result->summary.status = v.status;
  result->advice = v.advice;
  if (!result->summary.covariance) result->summary.covariance = v.covariance;
  result->summary.reason += (result->summary.reason.empty() ? "" : "; ") + v.reason;
  return v;
}

}  // namespace mgtcal::stage1
