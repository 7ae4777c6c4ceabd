#pragma once
// What the lower-order stage-1 estimators `sphere` and `diagonal` share: the calibration of a
// magnetometer whose axes are taken as orthogonal, for recordings whose coverage cannot support
// the nine parameters of eq. (8) (two rotation axes, a cap of the sphere).
//
// Measurement model: F_i = |S (Bm_i - h)| + e_i, S = s I (sphere: four parameters s, h) or
// S = diag(s1, s2, s3) (diagonal: six, s1..s3, h), F_i the scalar reference or one given
// magnitude, e_i Gaussian of one variance.
// Start: the algebraic fit of the model's quadric, sum_j a_j (y_j - c_j)^2 = rho (a_j one value
// for the sphere), to the readings y centred at their mean and scaled to unit rms radius (the
// weakest right singular vector of the design [quadratic terms, y, 1]), scaled to the rms F.
// Estimate: min sum_i r_i^2, r_i = |S (Bm_i - h)| - F_i in nT (a Huber loss with
// solver.huber_scale), by the shared back-end in units of the field as ml, from that start.
// Result: S with positive entries as Q, h. Status: Unobservable if the start's design is rank
// deficient over the model's k directions, NotPositiveDefinite if the fitted quadric is not an
// ellipsoid, the back-end's, then stage1::judge on the model (verdict.hpp). Covariance:
// sigma^2 (J^T J)^-1 of the back-end mapped to the nine parameters of stage1::ParameterVector
// (the parameters the model fixes have zero variance). Condition number: of the column-scaled
// Jacobian at the answer. Costs (nT^2), iterations: the back-end's plus accepted refits of
// outlier rejection.
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage1/refinement.hpp"

namespace mgtcal::stage1 {

struct LowerOrderOptions {
  /// Scalar (default): each sample's scalar reading; ScalarMean; or Option (field_magnitude_nT).
  FieldSource field_source = FieldSource::Scalar;
  double field_magnitude_nT = 0.0;  ///< F when field_source is Option (then required, > 0)
  SolverOptions solver;             ///< backend (key "solver"), huber_scale (nT) and friends
  ConditioningLimits conditioning;  ///< max_condition, max_parameter_sd, max_misfit
  OutlierRejection outliers;        ///< outlier_rounds (default 0: off), outlier_threshold
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys: field_source, field_magnitude_nT and the members'
};

/// model: Diagonal or Sphere; name prefixes the reason.
IntrinsicResult estimate_lower_order(const IntrinsicData& data, ModelOrder model, const LowerOrderOptions& options,
                                     const std::string& name);

}  // namespace mgtcal::stage1
