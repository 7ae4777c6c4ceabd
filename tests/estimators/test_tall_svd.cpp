// tall_svd and leading_svd against Eigen's JacobiSVD of the whole matrix, the reference they
// stand in for (estimators/solver/tall_svd.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "estimators/solver/tall_svd.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

/// An m x n matrix with singular values spread geometrically from 1 down to `smallest` and
/// random singular vectors.
Eigen::MatrixXd with_singular_values(int m, int n, double smallest, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const auto random = [&](int rows, int cols) {
    Eigen::MatrixXd A(rows, cols);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = normal(rng);
    return Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ() *
                           Eigen::MatrixXd::Identity(rows, cols));
  };
  Eigen::VectorXd s(n);
  for (int j = 0; j < n; ++j) s(j) = std::pow(smallest, static_cast<double>(j) / (n - 1));
  return random(m, n) * s.asDiagonal() * random(n, n).transpose();
}

/// The two factorisations are backward stable: each singular value within a few eps of sigma_1.
void expect_same_singular_values(const Eigen::VectorXd& s, const Eigen::VectorXd& reference) {
  ASSERT_EQ(s.size(), reference.size());
  for (Eigen::Index j = 0; j < s.size(); ++j) EXPECT_NEAR(s(j), reference(j), 64 * synthetic::kEpsilon * reference(0));
}

TEST(TallSvd, MatchesJacobiSvdForEveryFixedAndDynamicSize) {
  constexpr double kCondition = 1e3;
  for (int n : {3, 4, 5, 6, 7, 9, 10, 12}) {
    const Eigen::MatrixXd M = with_singular_values(40, n, 1.0 / kCondition, 100 + n);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(40, -1.0, 2.0);
    const Eigen::JacobiSVD<Eigen::MatrixXd> reference(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const TallSvd svd = tall_svd(M, true, &b);
    expect_same_singular_values(svd.singular_values, reference.singularValues());
    // The least-squares solution V S^-1 U^T b, which fixes the signs of U and V together. Two
    // backward-stable solutions of an inconsistent problem differ by up to ~eps kappa^2.
    const Eigen::VectorXd x = svd.V * svd.Ut_rhs.cwiseQuotient(svd.singular_values);
    EXPECT_LT((x - reference.solve(b)).norm(), 64 * synthetic::kEpsilon * kCondition * kCondition * x.norm())
        << n << " columns";
    EXPECT_LT((svd.V.transpose() * svd.V - Eigen::MatrixXd::Identity(n, n)).norm(), 64 * synthetic::kEpsilon);
  }
}

TEST(TallSvd, WideMatrixGivesJacobiSvdsOwnValues) {
  const Eigen::MatrixXd M = with_singular_values(9, 9, 1e-3, 5).topRows(6);
  const TallSvd svd = tall_svd(M, true);
  expect_same_singular_values(svd.singular_values, Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues());
  EXPECT_EQ(svd.V.rows(), 9);
}

TEST(LeadingSvd, UsesTheGramMatrixWhereItIsAccurate) {
  // Condition 1e3 over all ten directions: the Gram path, accurate to eps kappa^2 relative.
  constexpr double kCondition = 1e3;
  const Eigen::MatrixXd M = with_singular_values(36, 10, 1.0 / kCondition, 7);
  const Eigen::VectorXd reference = Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  const TallSvd svd = leading_svd(M, 10, true);
  for (int j = 0; j < 10; ++j) {
    EXPECT_NEAR(svd.singular_values(j), reference(j), 64 * synthetic::kEpsilon * kCondition * kCondition * reference(j))
        << j;
  }
  const Eigen::MatrixXd G = M.transpose() * M;
  const Eigen::MatrixXd rebuilt =
      svd.V * svd.singular_values.array().square().matrix().asDiagonal() * svd.V.transpose();
  EXPECT_LT((rebuilt - G).norm(), 64 * synthetic::kEpsilon * G.norm());
}

TEST(LeadingSvd, FallsBackWhereTheGramMatrixWouldLoseTheWeakestDirection) {
  // sigma_10 / sigma_1 = 1e-12: squared it is below the Gram matrix's rounding; a rank-deficient
  // design must still show its tiny singular value, as tall_svd gives it.
  const Eigen::MatrixXd M = with_singular_values(36, 10, 1e-12, 8);
  const Eigen::VectorXd reference = Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  const TallSvd svd = leading_svd(M, 10, false);
  EXPECT_NEAR(svd.singular_values(9), reference(9), 64 * synthetic::kEpsilon * reference(0));
  // Over the two strongest directions (condition 10^(12/9) ~ 22) the Gram path is taken, accurate
  // there to eps times that condition squared.
  const TallSvd two = leading_svd(M, 2, false);
  EXPECT_NEAR(two.singular_values(1), reference(1), 64 * synthetic::kEpsilon * 22 * 22 * reference(1));
}

TEST(GramInverse, InvertsTheGramMatrixWhereItIsAccurate) {
  constexpr double kCondition = 1e2;
  for (int n : {3, 6, 9, 10}) {
    const Eigen::MatrixXd M = with_singular_values(36, n, 1.0 / kCondition, 20 + n);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    const Eigen::MatrixXd reference =
        svd.matrixV() * s.cwiseAbs2().cwiseInverse().asDiagonal() * svd.matrixV().transpose();
    Eigen::MatrixXd inverse, inverse_with_values;
    Eigen::VectorXd values;
    ASSERT_TRUE(gram_inverse(M, &inverse)) << n;
    ASSERT_TRUE(gram_inverse(M, &inverse_with_values, &values)) << n;
    EXPECT_LT((inverse - reference).norm(), 64 * synthetic::kEpsilon * kCondition * kCondition * reference.norm()) << n;
    EXPECT_EQ(inverse, inverse_with_values) << "asking for the singular values changes the inverse, " << n;
    expect_same_singular_values(values, s);
  }
}

TEST(GramInverse, RefusesExactlyWhereTheGramEigenvaluesFallBelowTheLimit) {
  // Across the limit sigma_n / sigma_1 = kMinGramRatio the answer must be the eigenvalues'
  // (lambda_n >= kMinGramRatio^2 lambda_1), whether or not the singular values are asked for:
  // a bound of the condition decides only far inside the limit.
  int accepted = 0, refused = 0;
  for (int i = 0; i <= 40; ++i) {
    const double ratio = kMinGramRatio * std::pow(10.0, 1.0 - i / 20.0);  // 10 to 0.1 times the limit
    const Eigen::MatrixXd M = with_singular_values(36, 9, ratio, 200 + static_cast<unsigned>(i));
    const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M.transpose() * M).eigenvalues();
    const bool within = lambda(0) > 0.0 && lambda(0) >= kMinGramRatio * kMinGramRatio * lambda(8);
    Eigen::MatrixXd inverse;
    Eigen::VectorXd values;
    EXPECT_EQ(gram_inverse(M, &inverse), within) << "sigma_n / sigma_1 = " << ratio;
    EXPECT_EQ(gram_inverse(M, &inverse, &values), within) << "sigma_n / sigma_1 = " << ratio;
    (within ? accepted : refused) += 1;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace mgtcal
