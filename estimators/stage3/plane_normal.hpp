#pragma once
// Stage 3, the paper's method (section 3.3): plane normals of single-axis sweeps.
//
// For each sweep k (the samples sharing a sweep index >= 0; a negative index is no sweep):
//  1. W_i = C_nav_ins(ins_i)^T W_0 (eq. 31; it is eq. 22 under the attitude convention of
//     core/frames.hpp): a nav-fixed auxiliary vector seen in the ins frame. A turn about one axis
//     moves the W_i on a circle whose plane's normal V_k is that axis in the ins frame: the right
//     singular vector of the smallest singular value of the centred points (eq. 32).
//     W_0 must have a component across the turntable axis (nav frame), or the W_i do not move.
//     Turntable axes are vertical, so the default W_0 is not the vertical but the generic
//     (1, 1, 1)/sqrt(3); any W_0 with a component across the axis gives the same V_k.
//  2. The array readings of the sweep lie on a parallel plane (eqs. 23 to 30), hence
//     V_k . R (B_i - B_j) = 0 (eq. 33).
// Objective (34), its prefactor replaced by the number of pairs (a prefactor only scales it):
//   g(R) = 1/P sum_k sum_{i<j in k} (V_k . R (B_i - B_j))^2,   P = sum_k m_k (m_k - 1) / 2.
// The pair sum of sweep k equals m_k sum_i (V_k . R (B_i - Bbar_k))^2, because
// sum_{i<j} (x_i - x_j)^2 = m sum_i (x_i - xbar)^2; that gives m_k residuals per sweep instead
// of m_k (m_k - 1) / 2. Minimised by LM over R(psi, theta, phi) = Rz(phi) Ry(theta) Rx(psi)
// (eq. 20) through the shared back-end, from zero angles (the paper's start) or from the normals.
//
// What objective (34) determines. It sees each sweep only through its plane normal: g = 0 iff
// R N_k = +-V_k for every sweep, N_k the normal of the array readings' plane.
//  * One sweep axis leaves the rotation about V_k free: Unobservable.
//  * Two non-parallel sweep axes fix R up to the signs. The sign pair (-,-) is met exactly by
//    Rot(pi, V_1 x V_2) R, a second global minimum 180 deg away; when V_1 is perpendicular to V_2
//    (the usual z and x sweeps) (+,-) and (-,+) are met too, by Rot(pi, V_1) R and Rot(pi, V_2) R:
//    four exact minima. (Three non-coplanar sweep axes leave only R, unless two of them are
//    perpendicular to the third.)
//    LM from zero angles finds R when the misalignment is small, but objective (34) cannot tell.
//  * The sense of rotation can. Within a sweep the W_i and the R B_i are turned by the same
//    rotations, so about V_k their circles run the same way for the true R and opposite ways for
//    a mirror minimum: det([e1 e2]^T R K_k [e1 e2]) > 0 with K_k = sum_i (B_i - Bbar)(W_i - Wbar)^T
//    and (e1, e2, V_k) right-handed. The test needs no sample order. It orients N_k for the start
//    from the normals (Procrustes for R N_k = V_k), and a solution that fails it is reported as
//    NotConverged, never returned as an answer.
// The covariance treats the V_k as exact (INS attitude noise in them is not propagated).
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage3/observability.hpp"

namespace mgtcal::plane_normal {

/// Objective (34) as residual blocks: term i of sweep k is sqrt(2 m_k / P) V_k . R (B_i - Bbar_k) / S,
/// so that the back-end's cost is g / S^2, S the RMS norm of the readings (rotation_fit.hpp).
class Objective34 {
 public:
  static constexpr int kBlockSize = 1;
  static constexpr int kParameters = 3;  ///< psi, theta, phi (rad)
  static constexpr bool kHasAnalyticJacobian = true;

  struct Term {
    Vec3 normal_ins;       ///< V_k
    Vec3 offset_array_nT;  ///< B_i - Bbar_k
    double weight = 1.0;
  };
  explicit Objective34(std::vector<Term> terms) : terms_(std::move(terms)) {}
  int num_blocks() const { return static_cast<int>(terms_.size()); }
  double residual_per_nT(int block) const { return terms_[block].weight; }

  template <class T>
  bool operator()(int block, const T* euler, T* r) const {
    const Term& t = terms_[block];
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(euler[0], euler[1], euler[2]);
    r[0] = T(t.weight) * t.normal_ins.template cast<T>().dot(R * t.offset_array_nT.template cast<T>());
    return true;
  }

  using Point = rotation_fit::EulerPoint;
  Point point(const double* euler) const { return rotation_fit::euler_point(euler); }
  /// dr/de_k = weight G_k . (R d x V).
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  std::vector<Term> terms_;
};

struct Options {
  /// default (1, 1, 1) / sqrt(3): W_0, nav frame (keys w0_east, w0_north, w0_up)
  NavDirection w0{0.57735026918962576, 0.57735026918962576, 0.57735026918962576};
  bool start_from_normals =
      false;  ///< default false: zero angles, the paper's start; true: Procrustes on the oriented normals
  double min_plane_spread =
      1e-3;  ///< default 1e-3: RMS spread of a sweep's points across their weaker in-plane direction, relative to |W_0| (or the RMS |B|), below which the sweep has no plane
  double max_nonplanarity =
      0.05;  ///< default 0.05: largest ratio of the smallest to the middle singular value of a sweep's centred W points
  double max_condition_number = 1e3;  ///< default 1e3: Jacobian condition above which the answer is IllConditioned
  SolverOptions solver;  ///< default: LM by ceres::TinySolver (the paper's LM; solver "ceres" is ceres::Solver)
  observability::Options observability;  ///< default: see observability.hpp
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_ins_array: B_ins = R B_array.
RotationResult estimate(const InsData& data, const Options& options = {});

}  // namespace mgtcal::plane_normal
