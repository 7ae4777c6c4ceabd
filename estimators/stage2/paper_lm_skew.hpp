#pragma once
// Stage 2 on a moving record, with each sensor's sampling skew: objective (17) with sensor v read
// tau after sensor 1,
//   F(R, tau) = 1/N sum_s ||R (B_v^s - tau dB_v^s/dt) - B_1^s||^2,
// B_v^s - tau dB_v/dt being sensor v's field at sensor 1's instant to first order in tau (a
// multiplexed converter's channel offset, sim/timing.hpp's skew_v - skew_1). dB_v/dt is taken from
// sensor v's own readings by central differences within each sweep (time_series.hpp): in a
// uniform field it is -w x B_v, the array's rotation rate w seen by the sensor. Its noise enters
// only multiplied by tau (its neighbours' noise, not the sample's own), and the second-order
// remainder is (tau |w|)^2 |B| / 2 (0.02 nT at 90 deg/s and 0.2 ms).
// Minimised by Levenberg-Marquardt through the shared back-end from the Kabsch answer at tau = 0.
//
// What determines tau. A skew is tau w x B_1 in the array frame: at a constant rate about one
// axis that is a rotation of R, so the sweeps of one experiment must turn about two axes or
// change their rate (the covariance and the condition number say how well); a static record
// carries no skew and is refused (consecutive readings more than max_step_deg apart, or none
// that change: Unobservable).
//
// Summary: cost = F (nT^2); covariance 4 x 4 of the left rotation vector (rad^2) and tau (s^2);
// time_offset_s = tau.
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::paper_lm_skew {

/// Residual blocks sqrt(2/N) (R(e) (B_v^s - tau dB_v^s) - B_1^s) / S, parameters (alpha, beta,
/// gamma, x_3 = tau / seconds_per_unit), S the RMS norm of the readings and seconds_per_unit =
/// S / rms |dB_v/dt| (a radian's turn).
class SkewedObjective17 {
 public:
  static constexpr int kBlockSize = 3;
  static constexpr int kParameters = 4;
  static constexpr bool kHasAnalyticJacobian = true;
  static constexpr int kOffsetIndex = 3;

  SkewedObjective17(const InterSensorData& data, std::vector<Vec3> dB_sensor_nT_s);
  int num_blocks() const { return static_cast<int>(data_.B_sensor_nT.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }
  double seconds_per_unit() const { return seconds_per_unit_; }

  template <class T>
  bool operator()(int block, const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(x[0], x[1], x[2]);
    const T tau_s = x[kOffsetIndex] * seconds_per_unit_;
    const Eigen::Matrix<T, 3, 1> at_reference =
        data_.B_sensor_nT[block].template cast<T>() - tau_s * dB_sensor_nT_s_[block].template cast<T>();
    const Eigen::Matrix<T, 3, 1> e = R * at_reference - data_.B_reference_nT[block].template cast<T>();
    for (int k = 0; k < 3; ++k) r[k] = T(weight_) * e[k];
    return true;
  }

  struct Point {
    rotation_fit::EulerPoint euler;
    double tau_s;
  };
  Point point(const double* x) const { return {rotation_fit::euler_point(x), x[kOffsetIndex] * seconds_per_unit_}; }
  /// With c = R (B_v - tau dB_v): dr/de_k = w (G_k x c), dr/dx_3 = -w seconds_per_unit R dB_v,
  /// w = sqrt(2/N) / S.
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  const InterSensorData& data_;
  std::vector<Vec3> dB_sensor_nT_s_;
  double scale_nT_;
  double weight_;
  double seconds_per_unit_;
};

/// rank_tolerance and max_condition_number as kabsch's (rotation_fit.hpp; the condition is the
/// Jacobian's at the answer), and:
struct Options : rotation_fit::ProcrustesOptions {
  SolverOptions solver;       ///< default: LM by ceres::TinySolver
  double max_step_deg = 5.0;  ///< default 5 deg: consecutive readings turned further are no continuous record
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_array_sensor[v] and time_offset_s = tau. Needs data.time_s and data.sweep.
RotationResult estimate(const InterSensorData& data, const Options& options = {});

}  // namespace mgtcal::paper_lm_skew
