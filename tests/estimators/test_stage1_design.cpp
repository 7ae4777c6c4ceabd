// The algebraic fits' least squares: column scaling and the constrained solution.
#include <gtest/gtest.h>

#include <random>

#include "estimators/stage1/design.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

TEST(Stage1Design, ScaledLeastSquaresIsBlindToColumnUnits) {
  std::mt19937_64 rng(61);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(20, 3);
  for (int i = 0; i < 20; ++i) M.row(i) << 1e6 * normal(rng), normal(rng), 1e-3 * normal(rng);
  const Eigen::Vector3d x(2e-6, 3.0, -4e3);
  const stage1::ScaledLeastSquares ls(M, M * x);
  EXPECT_GT(ls.raw_condition(), 1e8);
  EXPECT_LT(ls.condition(3), 10.0);
  EXPECT_LT((ls.solve(3) - x).cwiseQuotient(x).cwiseAbs().maxCoeff(), 100 * ls.condition(3) * kEps);
}

TEST(Stage1Design, ConstrainedSolutionFixesTheNullDirection) {
  // Columns 0 and 1 equal: the data fix x0 + x1 = 3 only; the constraint x0 - x1 = 1 fixes the rest.
  std::mt19937_64 rng(62);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(10, 3);
  for (int i = 0; i < 10; ++i) {
    const double a = normal(rng);
    M.row(i) << a, a, normal(rng);
  }
  const Eigen::Vector3d truth(2.0, 1.0, 5.0);
  const stage1::ScaledLeastSquares ls(M, M * truth);
  ASSERT_TRUE(ls.rank_deficient(3));
  Eigen::VectorXd x;
  ASSERT_TRUE(stage1::constrained_solution(
      ls, [](const Eigen::VectorXd& v) { return v(0) - v(1) - 1.0; }, &x));
  EXPECT_LT((x - truth).norm(), 100 * ls.condition(2) * kEps * truth.norm());
}

TEST(Stage1Design, ConstrainedSolutionWithoutARootFails) {
  Eigen::MatrixXd M(4, 2);
  M << 1, 1, 2, 2, 3, 3, 4, 4;
  const stage1::ScaledLeastSquares ls(M, M * Eigen::Vector2d(1, 1));
  Eigen::VectorXd x;
  EXPECT_FALSE(stage1::constrained_solution(
      ls, [](const Eigen::VectorXd&) { return 1.0; }, &x));
}

}  // namespace
}  // namespace mgtcal
