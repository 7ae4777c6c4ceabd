#pragma once
// Stage 2, the paper's method (section 3.2): objective (17),
//   F(alpha, beta, gamma) = 1/N sum_s ||R(alpha, beta, gamma) B_v^s - B_1^s||^2,
// with R(a, b, g) = Rz(g) Ry(b) Rx(a) (eq. 15), minimised by Levenberg-Marquardt (eq. 19)
// through the shared back-end, so that the same objective can also be handed to NLopt.
// Start: zero angles (the paper's) or the closed-form Kabsch answer.
//
// Status: Unobservable when the readings span one direction only (checked before solving,
// as for kabsch); the back-end's status otherwise, IllConditioned when the Jacobian's condition
// number exceeds max_condition_number. Summary: cost = F (nT^2) at the solver's start and end;
// covariance of the left rotation vector (rad^2), converted from the Euler angles' covariance.
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::paper_lm {

/// Objective (17) as residual blocks: block s is sqrt(2/N) (R(e) B_v^s - B_1^s) / S, so the
/// back-end's cost 1/2 sum ||r_s||^2 equals F / S^2, S the RMS norm of the readings (see
/// rotation_fit.hpp). Holds a reference to the data, whose two reading lists must be of equal
/// length (estimate() checks before it builds one).
class Objective17 {
 public:
  static constexpr int kBlockSize = 3;
  static constexpr int kParameters = 3;  ///< alpha, beta, gamma (rad)
  static constexpr bool kHasAnalyticJacobian = true;

  explicit Objective17(const InterSensorData& data);
  int num_blocks() const { return static_cast<int>(data_.B_sensor_nT.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }

  template <class T>
  bool operator()(int block, const T* euler, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(euler[0], euler[1], euler[2]);
    const Eigen::Matrix<T, 3, 1> e =
        R * data_.B_sensor_nT[block].template cast<T>() - data_.B_reference_nT[block].template cast<T>();
    for (int k = 0; k < 3; ++k) r[k] = T(weight_) * e[k];
    return true;
  }

  using Point = rotation_fit::EulerPoint;
  Point point(const double* euler) const { return rotation_fit::euler_point(euler); }
  /// dr/de_k = weight (G_k x R B_v) with G the Euler left Jacobian (rotation_fit.hpp).
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const {
    const Vec3 c = p.R * data_.B_sensor_nT[block];
    Eigen::Map<Vec3> residual(r);
    residual = weight_ * (c - data_.B_reference_nT[block]);
    if (J_row_major == nullptr) return true;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(J_row_major);
    for (int k = 0; k < 3; ++k) J.col(k) = weight_ * p.G.col(k).cross(c);
    return true;
  }

 private:
  const InterSensorData& data_;
  double scale_nT_;
  double weight_;  ///< sqrt(2/N) / S
};

/// rank_tolerance and max_condition_number as kabsch's (rotation_fit.hpp; the condition is the
/// Jacobian's at the answer), and:
struct Options : rotation_fit::ProcrustesOptions {
  SolverOptions solver;  ///< default: LM by ceres::TinySolver (the paper's LM; solver "ceres" is ceres::Solver)
  bool start_from_kabsch = false;  ///< default false: start at zero angles, as the paper does
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_array_sensor[v]: sensor v's frame to the array (sensor 1) frame.
RotationResult estimate(const InterSensorData& data, const Options& options = {});

}  // namespace mgtcal::paper_lm
