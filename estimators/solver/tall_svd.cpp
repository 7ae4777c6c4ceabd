#include "estimators/solver/tall_svd.hpp"

#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace mgtcal {

namespace {

template <int N>
void square_svd(const Eigen::MatrixXd& R, bool with_V, const Eigen::VectorXd* Qt_rhs, TallSvd* out) {
  using Square = Eigen::Matrix<double, N, N>;
  const bool with_U = Qt_rhs != nullptr;
  const unsigned options =
      (with_V ? unsigned{Eigen::ComputeFullV} : 0u) | (with_U ? unsigned{Eigen::ComputeFullU} : 0u);
  const Eigen::JacobiSVD<Square> svd(Square(R), options);
  out->singular_values = svd.singularValues();
  if (with_V) out->V = svd.matrixV();
  if (with_U) out->Ut_rhs = svd.matrixU().transpose() * *Qt_rhs;
}

template <int N>
bool gram_svd(const Eigen::MatrixXd& M, int directions, bool with_V, TallSvd* out) {
  using Square = Eigen::Matrix<double, N, N>;
  Square G(M.cols(), M.cols());
  G.noalias() = M.transpose() * M;
  const Eigen::SelfAdjointEigenSolver<Square> eigen(G, with_V ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success) return false;
  // Ascending eigenvalues: reversed, they are the squared singular values in descending order.
  const Eigen::VectorXd lambda = eigen.eigenvalues().reverse();
  if (!(lambda(0) > 0.0) || !(lambda(directions - 1) >= kMinGramRatio * kMinGramRatio * lambda(0))) return false;
  out->singular_values = lambda.cwiseMax(0.0).cwiseSqrt();
  if (with_V) out->V = eigen.eigenvectors().rowwise().reverse();
  return true;
}

/// The largest column sum of |A|: for a symmetric matrix, an upper bound of its largest eigenvalue.
template <class Square>
double one_norm(const Square& A) {
  return A.cwiseAbs().colwise().sum().maxCoeff();
}

template <int N>
bool gram_inverse_of(const Eigen::MatrixXd& M, Eigen::MatrixXd* inverse, Eigen::VectorXd* singular_values) {
  using Square = Eigen::Matrix<double, N, N>;
  Square G(M.cols(), M.cols());
  G.noalias() = M.transpose() * M;
  const Eigen::LLT<Square> cholesky(G);
  if (cholesky.info() != Eigen::Success) return false;
  const Square G_inverse = cholesky.solve(Square::Identity(M.cols(), M.cols()));
  // lambda_max / lambda_min <= |G|_1 |G^-1|_1. Within half the limit that bound decides, and the
  // eigenvalues would decide the same: their rounding, about eps lambda_max, cannot bring
  // lambda_min below the limit from there. Nearer the limit, or when asked for, they are computed.
  const double limit = kMinGramRatio * kMinGramRatio;
  const bool surely_within_limit = one_norm(G) * one_norm(G_inverse) * limit <= 0.5;
  if (singular_values != nullptr || !surely_within_limit) {
    const Eigen::SelfAdjointEigenSolver<Square> eigen(G, Eigen::EigenvaluesOnly);
    if (eigen.info() != Eigen::Success) return false;
    const auto& lambda = eigen.eigenvalues();  // ascending
    if (!(lambda(0) > 0.0) || !(lambda(0) >= limit * lambda(lambda.size() - 1))) return false;
    if (singular_values != nullptr) *singular_values = lambda.reverse().cwiseSqrt();
  }
  *inverse = G_inverse;
  return true;
}

/// call(std::integral_constant<int, N>) with N the first of the sizes equal to n, else
/// Eigen::Dynamic: fixed-size Eigen storage for the column counts the estimators have. Each
/// caller keeps its own list of sizes, since a size moved between fixed and dynamic storage may
/// change the last bits of what it computes.
template <int First, int... Rest, class Call>
auto at_fixed_size(Eigen::Index n, const Call& call) {
  if (n == First) return call(std::integral_constant<int, First>{});
  if constexpr (sizeof...(Rest) > 0) {
    return at_fixed_size<Rest...>(n, call);
  } else {
    return call(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

/// Fewer rows than columns: JacobiSVD itself, min(m, n) singular values.
TallSvd wide_svd(const Eigen::MatrixXd& M, bool with_V, const Eigen::VectorXd* rhs) {
  const unsigned options =
      (with_V ? unsigned{Eigen::ComputeFullV} : 0u) | (rhs != nullptr ? unsigned{Eigen::ComputeThinU} : 0u);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, options);
  TallSvd out;
  out.singular_values = svd.singularValues();
  if (with_V) out.V = svd.matrixV();
  if (rhs != nullptr) out.Ut_rhs = svd.matrixU().transpose() * *rhs;
  return out;
}

}  // namespace

TallSvd tall_svd(const Eigen::MatrixXd& M, bool with_V, const Eigen::VectorXd* rhs) {
  const Eigen::Index n = M.cols();
  if (M.rows() < n) return wide_svd(M, with_V, rhs);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
  Eigen::VectorXd Qt_rhs;
  if (rhs != nullptr) Qt_rhs = (qr.householderQ().transpose() * *rhs).head(n);
  const Eigen::VectorXd* b = rhs != nullptr ? &Qt_rhs : nullptr;
  TallSvd out;
  at_fixed_size<3, 4, 6, 7, 9, 10, 12>(n, [&](auto N) { square_svd<decltype(N)::value>(R, with_V, b, &out); });
  // R's columns are M's permuted: V of M = P V_R.
  if (with_V) out.V = qr.colsPermutation() * out.V;
  return out;
}

TallSvd leading_svd(const Eigen::MatrixXd& M, int directions, bool with_V) {
  TallSvd out;
  const bool usable = [&] {
    if (M.rows() < M.cols() || directions < 1 || directions > M.cols() || !M.allFinite()) return false;
    return at_fixed_size<3, 4, 6, 9, 10, 12>(
        M.cols(), [&](auto N) { return gram_svd<decltype(N)::value>(M, directions, with_V, &out); });
  }();
  return usable ? out : tall_svd(M, with_V);
}

bool gram_inverse(const Eigen::MatrixXd& M, Eigen::MatrixXd* inverse, Eigen::VectorXd* singular_values) {
  if (M.rows() < M.cols() || M.cols() == 0 || !M.allFinite()) return false;
  return at_fixed_size<3, 4, 6, 9, 10>(
      M.cols(), [&](auto N) { return gram_inverse_of<decltype(N)::value>(M, inverse, singular_values); });
}

}  // namespace mgtcal
