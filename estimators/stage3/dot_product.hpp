#pragma once
// Stage 3, the dot-product invariant (Li and Li 2012, the paper's ref. [15]).
//
// The angle between the field and a nav-fixed direction u (default up, gravity's) does not
// depend on the frame in which both are measured:
//   u_i . (R B_i) = u . B_nav = c  for every sample,  u_i = C_nav_ins(ins_i)^T u
// (u in the ins frame; for u = up it depends on roll and pitch only, so INS heading errors do
// not enter). One scalar equation per sample, linear in R and c.
//
// What it determines. A left perturbation R' = exp([q]x) R changes sample i's invariant by
// q . (R B_i x u_i) = q . C_i^T (B_nav x u): each sample informs R only along the nav-fixed
// vector e = B_nav x u seen in the ins frame. With c unknown, R is (locally) determined iff the
// points C_i^T e span three dimensions affinely, i.e. iff the attitudes turn about two
// non-parallel ins axes. So the invariant does not see only R^T u: with attitude variation
// about two axes it fixes the whole of R. One axis V leaves the rotation about V free
// (Unobservable, as for every method that leaves the field free).
//
// The turntable case. With u vertical and a vertical turntable axis, u_i is the same for the
// whole of sweep k, namely the sweep's axis V_k in the ins frame: a sweep measures only
// R^T V_k (the axis in the array frame, the normal of the readings' plane scaled by c to the
// plane's offset), i.e. what objective (34) sees plus the common scale c. Two sweeps fix
// R^T V_1 and R^T V_2, hence R, but only up to the sign of c: R with c and Rot(pi, V_1 x V_2) R
// with -c fit exactly alike. The sign of c = u . B_nav (the hemisphere, for u = up) decides:
// it is taken from B_nav_nT when given (and |u . B_nav| is over 1 % of |B_nav|, well above a
// model's uncertainty); otherwise the candidate that fits clearly better wins
// (rich attitudes), else the one nearer the identity, and the reason says which rule chose.
// INS attitude noise makes turntable u_i span a third direction a little: that does not resolve
// the ambiguity (the sign of det of the linear answer is then noise), so the same rule applies.
// c = 0 (u across the field: up at the magnetic equator) leaves each sweep's scale free and the
// linear system below rank-deficient.
//
// Linear formulation. With unknowns vec(R) and c the homogeneous system has a one-dimensional
// null space only for rich attitudes; with turntable data (u_i in a plane) it is
// four-dimensional. So restrict to the span E (3 x r) of the u_i (r = 2 for turntable data,
// 3 for rich attitudes) and solve for P = lambda R^T E and lambda c, lambda an unknown scale:
//   B_i^T P (E^T u_i) - lambda c = 0,
// homogeneous least squares (one SVD, readings scaled by S, their RMS norm). R^T is then the
// rotation taking E onto P (Procrustes: nearest_rotation of +-P E^T), the sign of lambda by the
// rule above. The LM refinement (option
// refine) minimises the same invariant's residuals u_i . R B_i - c over R(psi, theta, phi)
// (eq. 20) and c through the shared back-end: it restores the rotation constraint that the
// linear step ignores and gives the covariance. If the linear system leaves more than a
// one-dimensional null space, the refinement starts from the identity instead (misalignments
// are small) and the Jacobian's condition decides; without refinement that is Unobservable.
//
// Summary: cost = mean of (u_i . R B_i - c)^2 (nT^2), c at its best value for the R in question.
// Without refinement: iterations 0, condition_number = the linear system's largest over its
// second-smallest singular value (how well its null vector is isolated), no covariance.
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage3/observability.hpp"

namespace mgtcal::dot_product {

/// The invariant as residual blocks: sample i gives sqrt(2/m) (u_i . R(e) B_i - S x_c) / S, with
/// parameters (psi, theta, phi, x_c = c / S), S the RMS norm of the readings (rotation_fit.hpp).
class Invariant {
 public:
  static constexpr int kBlockSize = 1;
  static constexpr int kParameters = 4;
  static constexpr bool kHasAnalyticJacobian = true;

  Invariant(std::vector<Vec3> u_ins, std::vector<Vec3> B_array_nT);
  int num_blocks() const { return static_cast<int>(u_ins_.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }

  template <class T>
  bool operator()(int block, const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(x[0], x[1], x[2]);
    r[0] = T(weight_) *
           (u_ins_[block].template cast<T>().dot(R * B_array_nT_[block].template cast<T>()) - T(scale_nT_) * x[3]);
    return true;
  }

  /// R, G (rotation_fit.hpp) and the constant's parameter x_c at x.
  struct Point {
    rotation_fit::EulerPoint euler;
    double x_c;
  };
  Point point(const double* x) const { return {rotation_fit::euler_point(x), x[3]}; }
  /// dr/de_k = w G_k . (R B x u), dr/dx_c = -w S, w = sqrt(2/m) / S.
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  std::vector<Vec3> u_ins_;
  std::vector<Vec3> B_array_nT_;
  double scale_nT_;
  double weight_;  ///< sqrt(2/m) / S
};

struct Options {
  NavDirection u;      ///< default (0, 0, 1), up, gravity's: the nav-fixed direction u (keys u_east, u_north, u_up)
  bool refine = true;  ///< default true: LM on the invariant after the linear step
  /// default 0.05: singular value of the stacked u_i, relative to the largest, below which that
  /// direction is left out of the linear step. Attitude noise of sigma rad gives turntable data a
  /// third direction of about sigma: its coefficients would be noise, so up to about 3 deg of noise
  /// the linear step treats the data as planar (the refinement uses every direction).
  double subspace_tolerance = 0.05;
  double rank_tolerance =
      1e-6;  ///< default 1e-6: second-smallest singular value of the linear system, relative to the largest, below which its null space is more than one-dimensional
  double max_condition_number = 1e3;  ///< default 1e3: condition above which the answer is IllConditioned
  double mirror_cost_ratio =
      4.0;  ///< default 4: without B_nav_nT, a candidate whose invariant spread is this many times smaller than its mirror's wins; closer ratios fall back to the one nearer the identity
  SolverOptions solver;                  ///< default: LM by ceres::TinySolver ("ceres" for ceres::Solver)
  observability::Options observability;  ///< default: see observability.hpp
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_ins_array: B_ins = R B_array.
RotationResult estimate(const InsData& data, const Options& options = {});

}  // namespace mgtcal::dot_product
