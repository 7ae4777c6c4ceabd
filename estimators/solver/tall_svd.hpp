#pragma once
// The singular value decomposition of a tall m x n matrix (m >= n) as Eigen's JacobiSVD
// computes it: a column-pivoted QR factorisation M P = Q R, then the two-sided Jacobi SVD of the
// n x n triangle R = U_R S V_R^T, so that M = (Q U_R) S (P V_R)^T. The singular values are those
// of M to rounding (the QR is backward stable). Here the small SVD runs in fixed-size storage
// for the column counts that the estimators use in their inner loops (3, 4, 6, 7, 9, 10, 12), which
// takes a fraction of the time of JacobiSVD on the dynamic-size matrix, and U, which only a
// least-squares solve needs, is never formed: only U^T b for the right-hand side b.
#include <Eigen/Core>

namespace mgtcal {

struct TallSvd {
  Eigen::VectorXd singular_values;  ///< descending
  Eigen::MatrixXd V;                ///< right singular vectors (n x n), when asked for
  Eigen::VectorXd Ut_rhs;           ///< U^T rhs (n), when a right-hand side was given
};

/// The SVD's singular values and V from the eigen-decomposition of the Gram matrix M^T M =
/// V S^2 V^T, several times faster than tall_svd when that is accurate enough. The eigenvalues
/// carry an absolute error of about eps sigma_1^2, so sigma_d has a relative error of about
/// eps (sigma_1 / sigma_d)^2: below 1e-8 while sigma_d >= 1e-4 sigma_1 (kMinGramRatio), else
/// the answer is tall_svd's. Values and vectors beyond the d-th are then good only to that
/// absolute error: use them for a condition or a covariance over the d strongest directions.
TallSvd leading_svd(const Eigen::MatrixXd& M, int directions, bool with_V);
constexpr double kMinGramRatio = 1e-4;

/// (M^T M)^-1 by a Cholesky factorisation of the Gram matrix, when M has full column rank with
/// every singular value within kMinGramRatio of the largest (then accurate to about
/// eps / kMinGramRatio^2), with M's singular values (descending) if asked; false otherwise (use
/// tall_svd).
bool gram_inverse(const Eigen::MatrixXd& M, Eigen::MatrixXd* inverse, Eigen::VectorXd* singular_values = nullptr);

/// rhs (optional) has M's rows. With fewer rows than columns, JacobiSVD's own min(m, n) values
/// and vectors (V then n x n, U^T rhs of the thin U).
TallSvd tall_svd(const Eigen::MatrixXd& M, bool with_V, const Eigen::VectorXd* rhs = nullptr);

}  // namespace mgtcal
