#pragma once
// TWOSTEP (Alonso and Shuster, "Complete linear attitude-independent magnetometer calibration",
// J. Astronaut. Sci. 50(4), 2002), a baseline that needs no starting point.
//
// Measurement model (A&S): Bm_k = (I + D)^-1 (R_k H_k + b + n_k), D symmetric, |H_k| = F_k the
// scalar reading. With E = 2 D + D^2 and c = (I + D) b,
//   z_k = |Bm_k|^2 - F_k^2 = 2 Bm_k^T c - Bm_k^T E Bm_k - c^T (I + E)^-1 c + v_k,
// v_k of variance proportional to 4 F_k^2. In this project's terms A = Q^T Q = I + E and
// h = (I + E)^-1 c.
//
// Step 1, the centred estimate: subtracting the weighted means (weights 1 / (4 F_k^2)) of z_k and
// of the linear terms removes the one nonlinear term, which is the same at every sample, and
// leaves a linear least-squares problem in theta = (c, E11, E22, E33, E12, E13, E23), solved by
// SVD after column equilibration.
// Step 2, the maximum-likelihood estimate: Gauss-Newton on the full model, started from step 1.
//
// What is implemented differently, and why:
// - In a uniform field (F_k constant, every ground calibration) centring also removes F^2, and
//   the centred design has a null direction, theta along (c, I + E): the scale of A. (A&S had
//   orbit data, where |H_k| varies.) Step 1 then also forms a second candidate: the centred
//   solution over the other eight directions plus the multiple of the weakest one that satisfies
//   the mean equation the centring dropped, z_bar = L_bar theta - c^T (I + E)^-1 c. Step 2 starts
//   from whichever candidate (plain centred, when the design has full rank, or this one) has the
//   lower cost in the full model.
// - Step 2 minimises the same weighted residuals, r_k = (|Q (Bm_k - h)|^2 - F_k^2) / (2 F_k) in
//   nT, parameterised by the nine entries of eqs. (8, 9) instead of (c, E): the maps between them
//   are one to one while A is positive definite, so the minimum is the same, and the covariance
//   comes out in the order shared with the other stage-1 estimators. It runs on the shared
//   back-end (Levenberg-Marquardt by default, Gauss-Newton with damping) with its stopping rule,
//   not A&S's undamped iteration with their test on the Fisher-weighted step.
// - The noise bias of z_k (A&S's mu_k = -3 sigma^2 for isotropic noise, 1e-9 of F^2 for a
//   fluxgate) is neglected: sigma is not known, and the back-end estimates it from the residuals.
//
// Result: as ml (step 2 in units of the field; covariance sigma^2 (J^T J)^-1 of step 2 in the
// order (q11, q13, q21, q22, q23, q33, hx, hy, hz); status from the back-end and stage1::judge,
// the column-scaled step-2 Jacobian's condition number in summary.condition_number); the
// reason also gives step 1's centred-design figures. Step 1 fails with Unobservable when the
// centred design is rank deficient over 8 directions, NotPositiveDefinite when neither candidate
// gives a positive definite I + E. Iterations and costs (nT^2): step 2's, from the back-end, plus
// one iteration per accepted outlier-rejection refit (both steps rerun without the outliers).
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage1/refinement.hpp"

namespace mgtcal::twostep {

/// Step 2's residual r_k = (|Q (Bm_k - h)|^2 - F_k^2) / (2 F_k unit_nT), offsets in unit_nT (see
/// stage1::offsets_nT; twostep uses the rms field magnitude, 1 gives nT).
struct SquaredMagnitudeModel : stage1::ReadingsModel {
  template <class T>
  bool operator()(int k, const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> Q = stage1::pattern_matrix(x);
    const Eigen::Matrix<T, 3, 1> u = (*raw_nT)[k].cast<T>() - stage1::offsets_nT(x, unit_nT);
    const double F = (*F_nT)[k];
    r[0] = ((Q * u).squaredNorm() - T(F * F)) / T(2 * F * unit_nT);
    return true;
  }

  /// dr/dx = d(|v|^2 / 2)/dx / (F unit_nT), v = Q (Bm - h).
  bool jacobian(const Point& p, int k, double* r, double* J) const;
};

struct Options {
  SolverOptions solver;                     ///< step 2's back-end (key "solver") and settings
  stage1::ConditioningLimits conditioning;  ///< max_condition, max_parameter_sd, max_misfit
  stage1::OutlierRejection outliers;        ///< outlier_rounds (default 0: off), outlier_threshold
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys: the members'
};

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

}  // namespace mgtcal::twostep
