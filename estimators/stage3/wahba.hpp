#pragma once
// Stage 3, Wahba's problem with the navigation-frame field unknown: R and B_n together,
//   min over R, B_n of  1/m sum_i ||C_i R B_i - B_n||^2,
// C_i = C_nav_ins(ins_i). For a given R the best B_n is the mean of C_i R B_i, so the objective
// is the spread of the readings in the navigation frame: the quantity that the paper's
// section 4.3 reports (std per axis in the common frame), minimised directly. Solved by LM over
// (psi, theta, phi) of eq. (20) and B_n (6 parameters) through the shared back-end, from the
// identity (misalignments are small) or from the dot-product answer.
//
// The gauge. A left perturbation R' = Q R, Q a rotation about the ins-frame axis q, gives
// C_i R' B_i = (C_i Q C_i^T) B_nav, B_nav rotated about the nav axis C_i q. B_n absorbs it iff
// C_i q is the same at every sample, i.e. q is the axis of every relative INS rotation: one
// rotation axis leaves R free about it (Unobservable, checked before solving). Two non-parallel
// axes fix R, and, unlike objective (34) and the dot product on turntable data, with no
// 180-degree mirror: Rot(pi, q) with q across the sweep axes would turn B_nav about a nav axis
// that moves with the table.
//
// LM from the identity can stop in a spurious local minimum when the truth is far from it (a
// rotation near 180 deg); its residuals are then of the order of the field itself. An answer
// whose RMS residual exceeds max_relative_residual of the readings' RMS norm is reported as
// NotConverged.
//
// Summary: cost in nT^2 at the solver's start and end; covariance of the left rotation vector
// (rad^2), the marginal of R with B_n free.
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage3/observability.hpp"

namespace mgtcal::wahba {

/// Residual blocks sqrt(2/m) (C_i R(e) B_i - S x_n) / S, parameters (psi, theta, phi, x_n = B_n / S),
/// S the RMS norm of the readings, so the back-end's cost is the objective above over S^2
/// (rotation_fit.hpp).
class FreeField {
 public:
  static constexpr int kBlockSize = 3;
  static constexpr int kParameters = 6;
  static constexpr bool kHasAnalyticJacobian = true;

  FreeField(std::vector<Mat3> C_nav_ins, std::vector<Vec3> B_array_nT);
  int num_blocks() const { return static_cast<int>(C_nav_ins_.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }

  template <class T>
  bool operator()(int block, const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(x[0], x[1], x[2]);
    const Eigen::Matrix<T, 3, 1> e = C_nav_ins_[block].template cast<T>() * (R * B_array_nT_[block].template cast<T>());
    for (int k = 0; k < 3; ++k) r[k] = T(weight_) * (e[k] - T(scale_nT_) * x[3 + k]);
    return true;
  }

  /// R, G (rotation_fit.hpp) and the field's parameters x_n at x.
  struct Point {
    rotation_fit::EulerPoint euler;
    Vec3 x_n;
  };
  Point point(const double* x) const { return {rotation_fit::euler_point(x), Vec3(x[3], x[4], x[5])}; }
  /// dr/de_k = w C_i (G_k x R B_i), dr/dx_n = -w S I, w = sqrt(2/m) / S.
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  std::vector<Mat3> C_nav_ins_;
  std::vector<Vec3> B_array_nT_;
  double scale_nT_;
  double weight_;  ///< sqrt(2/m) / S
};

struct Options {
  SolverOptions solver;                 ///< default: LM by ceres::TinySolver ("ceres" for ceres::Solver)
  bool start_from_dot_product = false;  ///< default false: start at R = I; true: at the dot-product answer
  double max_condition_number = 1e3;    ///< default 1e3: Jacobian condition above which the answer is IllConditioned
  double max_relative_residual =
      0.1;  ///< default 0.1: RMS residual over RMS |B| above which the answer is a local minimum, not a fit
  observability::Options observability;  ///< default: see observability.hpp
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_ins_array: B_ins = R B_array.
RotationResult estimate(const InsData& data, const Options& options = {});

/// Downgrades a Converged solve of a free-field model (costs the mean squared residual, nT^2) to
/// NotConverged when its RMS residual exceeds max_relative_residual of scale_nT: a spurious local
/// minimum (the file comment). `advice` ends the reason.
void check_local_minimum(double scale_nT, double max_relative_residual, const std::string& advice,
                         SolveSummary* summary);

}  // namespace mgtcal::wahba
