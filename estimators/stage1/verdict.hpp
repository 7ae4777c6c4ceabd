#pragma once
// The verdict every stage-1 estimator gives its answer, whatever method produced it: do the data
// determine the fitted parameters?
//
// A fit is judged on the magnitude model of ml, r_i = |Q (Bm_i - h)| - F_i, linearised at the
// answer in units of the field (Jacobian J, offsets over the rms F): the first-order covariance
// of the parameters is sigma^2 (J^T J)^-1 with sigma^2 = sum r_i^2 / (N - k), k the model's
// parameter count. A parameter the data determine has an sd of about noise / (F sqrt(N)); one the
// poses leave undetermined (the rotation axis of a one-axis recording, the pair of planes of a
// two-axis one) has a singular value of J at the noise floor, so its sd is of the order of the
// field itself whatever the noise. The sd therefore shrinks with more samples of the same sensor
// and is the same on identical data for every estimator that finds the same minimum.
//
// Checks, in order: Unobservable if the model's design about the fitted centre (the ten-term
// row of eq. (12) of (Bm - h) over the readings' radius, its columns combined to the model's terms) is
// numerically rank deficient over the model's directions; IllConditioned if its condition number
// exceeds max_condition (rounding alone would spoil the answer), if the rms residual exceeds
// max_misfit of the field (the readings are not on an ellipsoid: a field that moved, a magnet
// nearby) or if a parameter's sd exceeds max_parameter_sd of its scale: Q's entries over Q's mean
// scale s = |Q|_F / sqrt(3), h over the readings' radius F / s (so that readings in counts with F
// in nT are judged as readings in nT). A failed verdict names what the recording lacks (one
// rotation axis or two, from the readings about their own mean, which no fit can misplace; else
// the calibrated directions' coverage of the sphere) and the way out (the motion, or a model of
// lower order whose parameters the same data do determine).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/intrinsic.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"

namespace mgtcal::stage1 {

/// The parameters a stage-1 model fits (the nine of eqs. 8, 9 or fewer).
enum class ModelOrder {
  Full,      ///< Q with the pattern of eq. (8) and h: nine parameters
  Diagonal,  ///< Q = diag(s1, s2, s3) and h: six
  Sphere,    ///< Q = s I and h: four
};
std::string to_string(ModelOrder model);

/// Its parameter count k.
int parameter_count(ModelOrder model);
/// 10 x (k + 1): the model's quadric terms as combinations of the ten-term row of eq. (12)
/// (full: all ten; diagonal: x^2, y^2, z^2, x, y, z, 1; sphere: |x|^2, x, y, z, 1).
Eigen::MatrixXd design_columns(ModelOrder model);
/// 9 x k: the nine parameters (order of stage1::ParameterVector) as T y of the model's own k.
Eigen::MatrixXd parameter_basis(ModelOrder model);

/// Thresholds of the verdict, shared by every stage-1 estimator.
struct ConditioningLimits {
  /// Largest condition number of the design about the centre. kappa * eps bounds the relative
  /// error that rounding alone can put into the solution; at 1e12 that is 2e-4.
  double max_condition = 1e12;
  /// Largest sd accepted for any parameter relative to its scale (Q's entries over Q's mean
  /// scale, h over the readings' radius: see the header comment).
  /// 0.01: a determined parameter of a hand-rotated recording with 2 % noise and 300 samples
  /// has 2e-3; an undetermined one has 0.1 or more (measured by the tests of verdict.cpp on one-
  /// and two-axis recordings from 0.5 nT to 2 % of the field).
  double max_parameter_sd = 0.01;
  /// Largest rms total-field residual accepted, over the field. Uncalibrated MEMS sensors leave
  /// 1 to 3 % after a full fit; 10 % means the model does not describe the readings.
  double max_misfit = 0.1;
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys "max_condition", "max_parameter_sd", "max_misfit"
};

/// How the calibrated directions Q (Bm - h) / |Q (Bm - h)| cover the sphere.
struct Coverage {
  /// Of kCoverageCells cells of equal area (nearest points of a Fibonacci lattice) those that
  /// hold at least one direction.
  double fraction = 0.0;
  /// Rms distance of the directions from their best-fitting plane: near zero when the sensor
  /// turned about one axis only (the directions then trace one circle).
  double plane_rms = 0.0;
  Vec3 plane_normal = Vec3::UnitZ();  ///< of that plane, sensor frame: a one-axis recording's axis
};
constexpr int kCoverageCells = 50;
Coverage direction_coverage(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT);

struct FitVerdict {
  Status status = Status::BadInput;
  std::string reason;            ///< the figures and, when not usable, why
  std::string advice;            ///< when not usable: what to do next
  double condition = 0.0;        ///< sigma_1 / sigma_k of the model's design about the centre
  Eigen::MatrixXd covariance;    ///< 9 x 9 (ParameterVector order, h in nT), first order
  double max_relative_sd = 0.0;  ///< largest sd of Q's entries over Q's scale and of h over the radius
  double misfit = 0.0;           ///< rms total-field residual over rms F
};

/// Whether a verdict that fails names what the recording lacks (the coverage of the sphere, a
/// pair of planes, a lower order that the data determine: an SVD of the design and a search per
/// reading). Skip it for a fit that a failed verdict only causes to be replaced.
enum class Diagnosis { Explain, Skip };

/// The verdict on the calibration p of a `model` fitted to raw_nT against the magnitudes F_nT.
FitVerdict fit_verdict(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT,
                       ModelOrder model, const ConditioningLimits& limits, Diagnosis diagnosis = Diagnosis::Explain);

/// Directions within this rms distance of a plane (about 6 degrees) trace one circle.
constexpr double kOneCircleSpread = 0.1;

/// The plane of the directions of the readings about their mean (sensor frame), whatever a fit
/// made of them: one rotation axis leaves the raw readings on a planar ellipse, normal to it.
struct TurnPlane {
  Vec3 normal = Vec3::UnitZ();
  double rms = 0.0;  ///< rms distance of the directions from the plane: below kOneCircleSpread for one axis
};
TurnPlane turn_plane(const std::vector<Vec3>& raw_nT);

/// A direction as text, unit length, its sign making its largest component positive.
std::string direction_text(const Vec3& v);

/// What to do when a method produced no fit at all (its design rank deficient, no ellipsoid):
/// from the readings' directions about their mean.
std::string advice_without_fit(const std::vector<Vec3>& raw_nT);

/// Stores the fit p in result with the verdict: status, advice, the covariance where the
/// estimator has none of its own; appends the verdict's figures to the reason. Returns it.
FitVerdict judge(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT,
                 ModelOrder model, const ConditioningLimits& limits, IntrinsicResult* result,
                 Diagnosis diagnosis = Diagnosis::Explain);

}  // namespace mgtcal::stage1
