#pragma once
// Ellipsoid-specific algebraic fit of the raw readings (Li and Griffiths, "Least squares
// ellipsoid specific fitting", GMP 2004), the paper's competitor ref. [11] done properly.
//
// Model: the readings lie on the quadric m(Bm) v = 0, m the ten-term row of eq. (12) and v its
// coefficients, (Bm - h)^T A (Bm - h) = F^2 once scaled. Fit: minimise |D v|^2 (D the stacked rows)
// subject to 4 J - I^2 = 1, I = A11 + A22 + A33, J = A11 A22 + A22 A33 + A33 A11 - A12^2 - A13^2 -
// A23^2 in the quadric's own scale (k = 4: every ellipsoid whose short radius is at least half
// its long one satisfies it, which any fluxgate does). With D = [D1 D2] (quadratic and the
// other four columns), S11 = D1^T D1, S12 = D1^T D2, S22 = D2^T D2 and the 6x6 constraint matrix
// C1, the quadratic coefficients v1 are the eigenvector of C1^-1 (S11 - S12 S22^-1 S12^T) whose
// constraint v1^T C1 v1 is positive, and v2 = -S22^-1 S12^T v1 (the Schur complement is formed
// from an orthogonal projection of D1, not from the normal equations).
//
// The fit is invariant to translating and uniformly scaling the readings, so it runs on the
// readings centred at their mean and scaled to unit rms radius, where its matrices are well
// scaled. The fit fixes the quadric only up to scale: F comes from field_source. Then h is the
// quadric's centre, A its matrix scaled so that (Bm - h)^T A (Bm - h) = F^2, Q = pattern_factor(A).
//
// Status: Unobservable if the ten-term design of the normalised readings is rank deficient over
// its nine strongest directions (the tenth is the fitted quadric); NotPositiveDefinite if no
// eigenvector meets the constraint or the quadric is not a real ellipsoid; otherwise
// stage1::judge's verdict (verdict.hpp; summary.condition_number: sigma_1 / sigma_9 of the
// ten-term design of the readings about the fitted centre, in units of F).
// Costs: 1/2 |D v|^2 / (4 J - I^2), scale-free, in the normalised coordinates, initial at the
// sphere of radius F about the origin, final at the fit. Iterations: fits kept (outlier
// rejection). Covariance: the verdict's (first order, magnitude model).
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/stage1/refinement.hpp"

namespace mgtcal::ellipsoid {

struct Options {
  /// ScalarMean (default) or Option; Scalar is invalid, the fit has one scale.
  stage1::FieldSource field_source = stage1::FieldSource::ScalarMean;
  double field_magnitude_nT = 0.0;          ///< F when field_source is Option (then required, > 0)
  stage1::ConditioningLimits conditioning;  ///< max_condition, max_parameter_sd, max_misfit
  stage1::OutlierRejection outliers;        ///< outlier_rounds (default 0: off), outlier_threshold
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys: field_source, field_magnitude_nT and the members'
};

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

}  // namespace mgtcal::ellipsoid
