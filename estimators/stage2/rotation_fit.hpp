#pragma once
// Rotation fitting shared by the stage-2 and stage-3 estimators.
//
// Orthogonal Procrustes (Wahba's problem with unit weights):
//   min over rotations R of  sum_i ||R a_i - b_i||^2,
// solved by one SVD of the cross-covariance H = sum_i b_i a_i^T = U S V^T:
//   R = U diag(1, 1, d) V^T,  d = det(U V^T)  (d = -1 would otherwise give a reflection),
// which is nearest_rotation(H) of core/frames.hpp.
// R is unique iff H has rank >= 2; with rank 1 (all a_i parallel) the rotation about that
// direction is free.
//
// Uncertainty, first order: perturb on the left, R = exp([w]x) R_hat. The residual
// r_i = R a_i - b_i has dr_i/dw = -[c_i]x with c_i = R_hat a_i, so the Gauss-Newton
// information is
//   J^T J = sum_i [c_i]x^T [c_i]x = sum_i (|c_i|^2 I - c_i c_i^T) = tr(A) I - A,  A = sum c_i c_i^T,
// and with isotropic residual noise of variance sigma^2 per component (estimated as
// RSS / (3N - 3)) the covariance of w is sigma^2 (J^T J)^-1. The eigenvalues of A are the
// squared singular values of the stacked readings, so the condition number
// sqrt(lambda_max / lambda_min) of J^T J is that of the data's directional spread.
//
// The LM models divide their residuals by S, the RMS norm of the readings, so that costs are
// of the order of the squared misalignment (rad^2) whatever the field: every back-end then sees
// a well-scaled problem (NLopt's L-BFGS starts with a unit step along the gradient, its
// derivative-free methods with solver.initial_step in parameter units). Their estimate()
// functions report the costs back in nT^2.
//
// The LM estimators parametrise R by the paper's Euler angles, R(a, b, g) = Rz(g) Ry(b) Rx(a)
// (eqs. 15 and 20). A change of the angles is a left rotation: dR = [G de]x R with
// G = [Rz(g) Ry(b) e_x, Rz(g) e_y, e_z] (euler_left_jacobian), which converts both Jacobians
// and covariances between the two parametrisations.
#include <optional>
#include <string>
#include <vector>

#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"

namespace mgtcal::rotation_fit {

/// H = sum_i target_i source_i^T.
Mat3 cross_covariance(const std::vector<Vec3>& source, const std::vector<Vec3>& target);

/// "" if H has rank >= 2 (second singular value above rank_tolerance times the first), else why not.
std::string rank_problem(const Mat3& H, double rank_tolerance);

/// J^T J of the residuals R a_i - b_i in the left rotation vector, given c_i = R a_i.
Mat3 left_information(const std::vector<Vec3>& rotated_source);

/// sqrt(lambda_max / lambda_min) of a symmetric positive semi-definite information matrix (inf if singular).
double condition_of_information(const Mat3& information);

/// Downgrades a Converged summary to IllConditioned, with the reason, when its condition
/// number exceeds max_condition_number.
void check_condition(double max_condition_number, SolveSummary* summary);

/// RMS norm of the vectors (their unit): the scale S above.
double rms_norm(const std::vector<Vec3>& values);
/// Costs of a model with residuals divided by scale back in the residuals' own units.
void scale_costs(double scale, SolveSummary* summary);

/// Mean of ||R a_i - b_i||^2.
double mean_squared_residual(const Mat3& R, const std::vector<Vec3>& source, const std::vector<Vec3>& target);

/// The limits of a rotation fit to paired readings, shared by the estimators of objective (17)
/// and by wahba_known_field (their Options derive from it).
struct ProcrustesOptions {
  double rank_tolerance = 1e-10;  ///< default 1e-10: relative second singular value of H below which R is unobservable
  double max_condition_number =
      1e3;  ///< default 1e3: condition (see condition_of_information) above which the answer is IllConditioned
  std::string validate() const;     ///< names rank_tolerance or max_condition_number
  void read(OptionReader& reader);  ///< keys "rank_tolerance", "max_condition_number"
};

/// The Procrustes rotation with its summary: cost = mean squared residual (initial at R = I,
/// final at R_hat), iterations 0, the condition number and covariance described above.
/// Inputs must be finite and of equal length >= 2 (the caller checks, with its own names).
RotationResult procrustes_fit(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                              const ProcrustesOptions& options);

/// G(e) with dR = [G de]x R for R = euler_zyx_matrix(e(0), e(1), e(2)).
Mat3 euler_left_jacobian(const Vec3& euler_rad);
/// Euler angles (alpha, beta, gamma) of R as a vector, the inverse of euler_rotation.
Vec3 euler_vector(const Mat3& R);
Mat3 euler_rotation(const double* euler_rad);
/// What every block of a model over the Euler angles shares at e: R(e) and G(e), the Point of
/// its analytic Jacobian (estimators/solver/least_squares.hpp).
struct EulerPoint {
  Mat3 R;
  Mat3 G;
};
EulerPoint euler_point(const double* euler_rad);

/// A model's parameter that is a time offset: x(index) seconds_per_unit seconds (an offset is
/// fitted in a unit that makes its Jacobian column of the order of the angles', the time the
/// rig takes to turn a radian).
struct TimeOffsetParameter {
  int index = 0;
  double seconds_per_unit = 1.0;
};

/// The covariance of the left rotation vector from that of the parameters at x, whose first three
/// are the Euler angles; with a time offset, of (rotation vector, offset in s), 4 x 4.
Eigen::MatrixXd rotation_covariance(const Eigen::VectorXd& x, const Eigen::MatrixXd& parameter_covariance,
                                    const std::optional<TimeOffsetParameter>& offset);

/// Minimises a model whose first three parameters are the Euler angles above, from *x (updated):
/// R from those angles, the costs back in nT^2 (residuals divided by scale_nT), the covariance
/// of rotation_covariance, and the time offset where the model has one.
template <class Model>
RotationResult minimize_rotation(const Model& model, double scale_nT, const SolverOptions& solver, Eigen::VectorXd* x,
                                 const std::optional<TimeOffsetParameter>& offset = std::nullopt) {
  RotationResult result;
  result.summary = minimize(model, solver, x);
  result.R = euler_rotation(x->data());
  if (offset) result.time_offset_s = (*x)(offset->index) * offset->seconds_per_unit;
  scale_costs(scale_nT, &result.summary);
  if (result.summary.covariance)
    result.summary.covariance = rotation_covariance(*x, *result.summary.covariance, offset);
  return result;
}

/// "" if every vector is finite, else "<name>[i] is not finite".
std::string non_finite(const std::vector<Vec3>& values, const std::string& name);

/// Why an input cannot be used, before any solving.
struct InputProblem {
  Status status;
  std::string reason;
};
/// Paired readings: mismatched lengths (BadInput), fewer than min_pairs (TooFewSamples), a
/// non-finite value (BadInput); nullopt if usable.
std::optional<InputProblem> pair_problem(const std::vector<Vec3>& source, const std::string& source_name,
                                         const std::vector<Vec3>& target, const std::string& target_name,
                                         std::size_t min_pairs);

/// A result that failed before solving: R = I (not an estimate), the status and reason.
RotationResult failure(Status status, std::string reason);
RotationResult failure(const InputProblem& problem);

}  // namespace mgtcal::rotation_fit
