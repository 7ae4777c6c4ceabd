#pragma once
// Maximum-likelihood calibration of one fluxgate from total-field magnitudes.
//
// Measurement model: F_i = |Q (Bm_i - h)| + e_i, Q with the pattern of eq. (8), F_i the scalar
// reference (or one given magnitude), e_i Gaussian with one variance for all samples (fluxgate
// noise along the field plus scalar noise). Estimate: min_x sum_i rho(r_i^2),
// r_i = |Q (Bm_i - h)| - F_i in nT, rho the identity or a Huber loss (solver.huber_scale, nT),
// over x = (q11, q13, q21, q22, q23, q33, hx, hy, hz), started from the ellipsoid fit (default)
// or paper_ls and solved by the shared back-end (solver.backend: ceres_tiny, ceres, ceres_analytic,
// nlopt_sbplx, nlopt_neldermead, nlopt_lbfgs).
//
// The solver works in units of the field (offsets and residuals over the rms F, see
// stage1::offsets_nT), where all nine parameters are dimensionless; results are in nT.
//
// Result: Q with positive diagonal (rows of Q are negated where needed: |Q u| does not see their
// sign). summary.covariance = sigma^2 (J^T J)^-1, sigma^2 = RSS / (N - 9), in the order of x
// above (Q dimensionless, h in nT), for the Gaussian model (with a Huber loss it ignores the
// loss). Status: the back-end's, then stage1::judge (verdict.hpp: do the data determine the
// answer), the verdict every stage-1 estimator shares; summary.condition_number is that of the
// column-scaled Jacobian at the answer. Costs (nT^2), iterations: the back-end's (NLopt counts
// cost evaluations) plus one per accepted outlier-rejection refit (start and refinement rerun
// without the outliers).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage1/refinement.hpp"

namespace mgtcal::ml {

/// r_i = (|Q (Bm_i - h)| - F_i) / unit_nT, parameters as in the header comment with the offsets
/// in unit_nT (see stage1::offsets_nT; ml uses the rms field magnitude, 1 gives nT).
struct MagnitudeModel : stage1::ReadingsModel {
  template <class T>
  bool operator()(int i, const T* x, T* r) const {
    using std::sqrt;
    const Eigen::Matrix<T, 3, 3> Q = stage1::pattern_matrix(x);
    const Eigen::Matrix<T, 3, 1> u = (*raw_nT)[i].cast<T>() - stage1::offsets_nT(x, unit_nT);
    r[0] = (sqrt((Q * u).squaredNorm()) - T((*F_nT)[i])) / T(unit_nT);
    return true;
  }

  /// dr/dx = d(|v|^2 / 2)/dx / (|v| unit_nT), v = Q (Bm - h).
  bool jacobian(const Point& p, int i, double* r, double* J) const;
};

/// Where the iterations start.
enum class Start { Ellipsoid, PaperLs };
std::string to_string(Start start);
/// "ellipsoid", "paper_ls"; throws std::invalid_argument.
Start start_from_string(const std::string& text);

struct Options {
  /// Scalar (default): each sample's scalar reading; ScalarMean; or Option (field_magnitude_nT),
  /// for a recording without a scalar reference.
  stage1::FieldSource field_source = stage1::FieldSource::Scalar;
  double field_magnitude_nT = 0.0;  ///< F when field_source is Option (then required, > 0)
  /// Ellipsoid (default: needs no scalar reading) or PaperLs (needs them). The start runs with
  /// its default options, this field source (scalar_mean for Scalar) and these conditioning
  /// limits; an IllConditioned start is still used (ml's own verdicts judge the answer).
  Start start = Start::Ellipsoid;
  SolverOptions solver;                     ///< backend (key "solver"), huber_scale (nT) and friends
  stage1::ConditioningLimits conditioning;  ///< max_condition, max_parameter_sd, max_misfit
  stage1::OutlierRejection outliers;        ///< outlier_rounds (default 0: off), outlier_threshold
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys: field_source, field_magnitude_nT, start, the members'
};

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

/// The estimator ml starts from, as the registry makes it: its name (to_string(Options::start))
/// and the settings ml hands it, those of `ml_settings` among the conditioning limits' keys and,
/// with field_source option, the field. A caller that has run that estimator on the same data
/// can hand its answer to estimate() below instead of having it computed again. Throws
/// std::invalid_argument as options_from_json does.
struct StartSpec {
  std::string name;
  nlohmann::json settings;  ///< an object, empty when the start runs at its defaults
};
StartSpec start_of(const nlohmann::json& ml_settings);

/// estimate from `start`, the answer on these data of the estimator start_of(the settings of
/// `options`) names: the same answer, the start not computed again. Refits without outliers
/// compute their own starts.
IntrinsicResult estimate(const IntrinsicData& data, const Options& options, const IntrinsicResult& start);

}  // namespace mgtcal::ml
