#pragma once
// The paper's stage-1 calibration (section 3.1.2, eqs. 10 to 14).
//
// Measurement model (eqs. 10, 11): |B_i|^2 = (Bm_i - h)^T A (Bm_i - h) = m_i k, with A = Q^T Q,
// m_i the ten-term row of eq. (12) and k = (A11, A22, A33, 2 A12, 2 A13, 2 A23, -2 A h, h^T A h),
// |B_i|^2 = H_i the squared scalar-reference reading. Eq. (14): k = argmin |m_c k - H| by ordinary
// least squares, solved by SVD after scaling the columns of m_c to unit norm. A comes from the
// quadratic terms, h = -1/2 A^-1 (k7, k8, k9), Q = pattern_factor(A). The fit is over the
// general symmetric A (ten unknowns); eq. (13) as printed is the same k written in the entries of
// the patterned Q.
//
// The uniform-field degeneracy. In a uniform field (constant H) the readings lie on the quadric
// m k0 = 0, k0 = k - H e10, so m_c k0 = 0: the ten-term design is singular, every k + t k0 fits
// equally well, and t scales A. (Measured: the scaled design of the paper's 36-pose plan has
// sigma_1 / sigma_10 = 1.5e16 noise-free and 1.2e5 at 0.5 nT, while sigma_1 / sigma_9 = 5.7.)
// The relation k10 = h^T A h of eq. (13), which the linear model drops, fixes t. So eq. (14) over
// all ten directions is used when its answer passes (the design is not rank deficient, A is
// positive definite, the conditioning verdict holds: a field of varying magnitude); otherwise,
// with impose_k10 (default), the nine strongest directions come from eq. (14) and the weakest
// from k10 = h^T A h. The reason always states how far the answer is from k10 = h^T A h.
//
// Conditioning: summary.condition_number is sigma_1 / sigma_d of the column-equilibrated m_c over
// the d directions the solve used (10, or 9 when k10 fixed the weakest). Eq. (14) over ten
// directions is kept only while its first-order error bound kappa_10 * rho (rho the fit's rms
// total-field residual over the field) is within max_error_bound; the status of the answer is
// stage1::judge's (verdict.hpp), the same verdict as every stage-1 estimator's. The raw design's
// condition number (about 1e25: columns of nT^2 next to a column of ones) is only reported in the
// reason. Iterations: fits kept (1 + accepted outlier-rejection refits). Costs: 1/2 |m_c k - H|^2
// in nT^4, initial at Q = I, h = 0. Covariance: the verdict's (first order, magnitude model).
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/stage1/refinement.hpp"

namespace mgtcal::paper_ls {

struct Options {
  /// Take an undetermined weakest direction of the design from k10 = h^T A h (true, default);
  /// false is eq. (14) alone, which then fails (Unobservable or IllConditioned) in a uniform field.
  bool impose_k10 = true;
  /// Largest error bound kappa_10 * rho for which eq. (14)'s tenth direction is taken from the
  /// data. Undetermined, it has a singular value at the noise floor (kappa_10 ~ 1 / rho), so the
  /// bound stays near one whatever the noise; determined (a field of varying magnitude), it is
  /// about kappa_10 * noise / F. 0.1 sits between the two.
  double max_error_bound = 0.1;
  stage1::ConditioningLimits conditioning;  ///< max_condition, max_parameter_sd, max_misfit
  stage1::OutlierRejection outliers;        ///< outlier_rounds (default 0: off), outlier_threshold
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys: impose_k10, max_error_bound and the members'
};

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

/// Conditioning of eq. (14) for these raw readings; NaN with fewer than ten.
struct DesignConditioning {
  double raw = 0.0;          ///< sigma_1 / sigma_10 of m_c as it stands
  double scaled = 0.0;       ///< sigma_1 / sigma_10 after column equilibration
  double scaled_nine = 0.0;  ///< sigma_1 / sigma_9 after column equilibration
};
DesignConditioning design_conditioning(const IntrinsicData& data);

}  // namespace mgtcal::paper_ls
