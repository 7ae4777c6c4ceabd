#pragma once
// What every stage-1 estimator (intrinsic errors of one fluxgate, paper section 3.1) fits and
// checks: the nine-parameter vector of eqs. (8, 9) and its sign gauge, the total-field residuals,
// the input checks and the reference field magnitude, and the figures of a reason.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/intrinsic.hpp"
#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"

namespace mgtcal::stage1 {

// ---------------------------------------------------------------------------------------------
// Inputs

/// BadInput if a raw reading is not finite, TooFewSamples if there are fewer than min_samples.
/// Returns true when the data pass; otherwise fills status and reason.
bool check_raw(const IntrinsicData& data, std::size_t min_samples, SolveSummary* summary);
/// BadInput unless every scalar reading is finite and positive and there is one per raw reading.
bool check_scalars(const IntrinsicData& data, SolveSummary* summary);

/// Where the total-field magnitude F that the calibration must reproduce comes from.
enum class FieldSource {
  Scalar,      ///< each sample's scalar reference reading
  ScalarMean,  ///< the mean of the scalar reference readings (a uniform field)
  Option,      ///< a value given by the caller (e.g. a geomagnetic model's), field_magnitude_nT
};
std::string to_string(FieldSource source);
/// "scalar", "scalar_mean", "option"; throws std::invalid_argument.
FieldSource field_source_from_string(const std::string& text);
/// Reads the key as a FieldSource name; throws std::invalid_argument naming the key.
void read_field_source(OptionReader& reader, const char* key, FieldSource* source);

/// F for every sample, or false (BadInput in summary) if the source's data are missing.
bool reference_magnitudes(const IntrinsicData& data, FieldSource source, double field_magnitude_nT,
                          std::vector<double>* F_nT, SolveSummary* summary);

// ---------------------------------------------------------------------------------------------
// The nine calibration parameters

/// Parameter vector order of every stage-1 covariance: (q11, q13, q21, q22, q23, q33, hx, hy, hz),
/// Q dimensionless, h in nT.
constexpr int kParameters = 9;
using ParameterVector = Eigen::Matrix<double, kParameters, 1>;

/// The iterative solvers see the problem in units of the field: offsets and residuals divided by
/// unit_nT (the estimators use the rms field magnitude). Every parameter is then dimensionless
/// and moves the residual by about one per unit, which the back-ends' absolute tolerances need:
/// in nT the Hessian spans (5e4)^2 and NLopt's L-BFGS, whose gradient tolerance is an absolute
/// 1e-8, stalls or stops with a failure (measured on 40 data sets: 40 of 40 reach the minimum in
/// units of F, 6 of 40 in nT). Results, costs and covariances are given in nT.
template <class T>
Eigen::Matrix<T, 3, 3> pattern_matrix(const T* x) {
  Eigen::Matrix<T, 3, 3> Q;
  Q << x[0], T(0), x[1], x[2], x[3], x[4], T(0), T(0), x[5];
  return Q;
}
template <class T>
Eigen::Matrix<T, 3, 1> offsets_nT(const T* x, double unit_nT) {
  return Eigen::Matrix<T, 3, 1>(x[6], x[7], x[8]) * T(unit_nT);
}

/// What the stage-1 residual models (ml, twostep) share: one scalar residual per reading, the
/// nine parameters above, offsets and residuals in unit_nT.
struct ReadingsModel {
  static constexpr int kBlockSize = 1;
  static constexpr int kParameters = stage1::kParameters;
  static constexpr bool kHasAnalyticJacobian = true;

  const std::vector<Vec3>* raw_nT;
  const std::vector<double>* F_nT;
  double unit_nT = 1.0;  ///< unit of the offsets x[6..8] and of the residual

  int num_blocks() const { return static_cast<int>(raw_nT->size()); }
  double residual_per_nT(int) const { return 1.0 / unit_nT; }

  /// What the analytic Jacobians of every reading share: Q and h (nT) at x.
  struct Point {
    Mat3 Q;
    Vec3 h_nT;
  };
  Point point(const double* x) const { return {pattern_matrix(x), offsets_nT(x, unit_nT)}; }
};

Eigen::VectorXd to_vector(const IntrinsicParams& p, double unit_nT = 1.0);
IntrinsicParams to_params(const Eigen::VectorXd& x, double unit_nT = 1.0);

/// d(|v|^2 / 2)/dx for v = Q (Bm - h), in the parameter order above, offsets in unit_nT.
ParameterVector half_squared_norm_gradient(const Mat3& Q, const Vec3& u, const Vec3& v, double unit_nT);

/// Every row of Q with a negative diagonal negated (|Q u| does not change), and the covariance's
/// signs with it, so that an iterative solver's answer is in the gauge of pattern_factor.
void canonical_signs(Eigen::VectorXd* x, std::optional<Eigen::MatrixXd>* covariance);

/// IntrinsicParams for the quadric (Bm - h)^T A (Bm - h) = F^2 already scaled to F, or false
/// with NotPositiveDefinite in summary if A has no factor of the pattern of eq. (8).
bool params_from_quadric(const Mat3& A, const Vec3& h_nT, IntrinsicParams* params, SolveSummary* summary);

/// |Q (Bm_i - h)| - F_i, nT.
std::vector<double> magnitude_residuals(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT,
                                        const std::vector<double>& F_nT);
double rms(const std::vector<double>& values);

/// The noise floor rho of a fitted calibration: rms(|Q (Bm - h)| - F) / rms(F).
double noise_floor(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT);

/// A failed result with that status and reason.
IntrinsicResult failure(Status status, std::string reason);

/// A number with four significant digits, for reasons ("1.234e+05", "0.41").
std::string format(double value);

}  // namespace mgtcal::stage1
