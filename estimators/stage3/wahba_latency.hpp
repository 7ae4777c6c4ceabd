#pragma once
// Stage 3 on a moving record, with the INS-to-array latency: wahba's free-field objective
// (wahba.hpp) with the INS attitude taken at each reading's instant plus a latency delta,
//   min over R, B_n, delta of  1/m sum_i ||C_i exp(delta [w_i]x) R B_i - B_n||^2,
// C_i exp(delta [w_i]x) being the logged attitude at t_i + delta: row i's own attitude turned on
// by its body rate w_i, exact for a constant rate and otherwise in error by about delta^2 |dw/dt|.
// w_i is the INS's gyro rate where the data have one (data.gyro_ins_rad_s), else the central
// difference of the attitudes log(C_(i-1)^T C_(i+1)) / (t_(i+1) - t_(i-1)) within the segment
// (time_series::body_rate_rad_s). The gyro's rate is what a latency needs: the attitudes' noise
// sigma in a differenced rate is an error in the regressor, which shrinks delta by about
// 1 / (1 + (sigma / (|w| dt))^2) (measured: 5 ms estimated as 1.8 ms at 10 deg/s, 20 Hz rows and
// 0.3 deg of attitude noise; tests/estimators/test_stage3_wahba_latency.cpp). delta > 0 means the attitude logged at stamp u is the rig's at
// u - delta (an INS stamped late, sim/timing.hpp's latency); what is estimated is the offset
// between the readings' and the attitude's instants, so a fluxgate low-pass's lag
// (1 / (2 pi bandwidth)) and the sensors' mean skew enter it too (the scorer's truth is
// latency + mean skew - lag).
//
// What determines delta. C_i exp(delta [w_i]x) = exp(delta [C_i w_i]x) C_i: a latency rotates the
// navigation-frame field about the nav-frame rate C_i w_i. Where that rate is constant (a
// turntable turning every axis the same way at one rate: its axis is nav up throughout) the free
// B_n absorbs the rotation, so the latency is unobservable, and harmless to every free-field
// method; a rate that changes (a table turned back on alternate axes, a tumble, manoeuvres)
// carries it. The condition number says how well (IllConditioned above max_condition_number).
// Also needed: two sweep axes (the observability check of wahba, before solving); a continuous
// record (consecutive rows at most max_step_deg apart: static poses carry no latency,
// Unobservable), and an attitude that changes.
//
// The start (the Kalibr way, time_series::best_delay): the cross-correlation of the rates of
// change of the field direction seen two ways, |d/dt (B_i / |B_i|)| from the array and
// |d/dt (C_i^T b_n)| from the INS attitude (b_n the mean nav-frame direction at R = I): both norms
// do not depend on R, and the second is the first delayed by the latency. Below min_correlation
// (a constant rate, where both are flat) the start is delta = 0, which the fit leaves within its
// basin (a few sample intervals).
//
// Summary: cost in nT^2; covariance 4 x 4 of the left rotation vector (rad^2) and delta (s^2),
// the marginal with B_n free; time_offset_s = delta.
#include <string>
#include <vector>

#include <ceres/rotation.h>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage2/rotation_fit.hpp"
#include "estimators/stage3/observability.hpp"
#include "estimators/time_series.hpp"

namespace mgtcal::wahba_latency {

/// Residual blocks sqrt(2/m) (C_i exp(delta [w_i]x) R(e) B_i - S x_n) / S, parameters (psi, theta,
/// phi, x_n = B_n / S, x_6 = delta / seconds_per_unit), S the RMS norm of the readings,
/// seconds_per_unit = 1 / the RMS of |w_i| (a radian's turn).
class LatentField {
 public:
  static constexpr int kBlockSize = 3;
  static constexpr int kParameters = 7;
  static constexpr bool kHasAnalyticJacobian = true;
  static constexpr int kOffsetIndex = 6;

  /// C_nav_ins, body rates w_i (rad/s) and readings of every row.
  LatentField(std::vector<Mat3> C_nav_ins, std::vector<Vec3> rate_ins_rad_s, std::vector<Vec3> B_array_nT);
  int num_blocks() const { return static_cast<int>(B_array_nT_.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }
  double seconds_per_unit() const { return seconds_per_unit_; }

  template <class T>
  bool operator()(int block, const T* x, T* r) const {
    const std::size_t i = static_cast<std::size_t>(block);
    const T delta_s = x[kOffsetIndex] * seconds_per_unit_;
    const Eigen::Matrix<T, 3, 1> turn = rate_rad_s_[i].cast<T>() * delta_s;
    Eigen::Matrix<T, 3, 3> step;
    ceres::AngleAxisToRotationMatrix(turn.data(), step.data());  // column-major, as Eigen's default
    const Eigen::Matrix<T, 3, 3> R = euler_zyx_matrix(x[0], x[1], x[2]);
    const Eigen::Matrix<T, 3, 1> e = C_[i].cast<T>() * (step * (R * B_array_nT_[i].template cast<T>()));
    for (int a = 0; a < 3; ++a) r[a] = T(weight_) * (e[a] - T(scale_nT_) * x[3 + a]);
    return true;
  }

  struct Point {
    rotation_fit::EulerPoint euler;
    Vec3 x_n;
    double delta_s;
  };
  Point point(const double* x) const {
    return {rotation_fit::euler_point(x), Vec3(x[3], x[4], x[5]), x[kOffsetIndex] * seconds_per_unit_};
  }
  /// With C = C_i exp(delta [w_i]x) and c = R B_i: dr/de_k = w C (G_k x c), dr/dx_n = -w S I,
  /// dr/dx_6 = w C (w_i x c) seconds_per_unit, w = sqrt(2/m) / S.
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  std::vector<Mat3> C_;
  std::vector<Vec3> rate_rad_s_;
  std::vector<Vec3> B_array_nT_;
  double scale_nT_;
  double weight_;  ///< sqrt(2/m) / S
  double seconds_per_unit_;
};

struct Options {
  SolverOptions solver;                  ///< default: LM by ceres::TinySolver
  double max_latency_s = 0.1;            ///< default 0.1 s: the cross-correlation's search, +-
  double min_correlation = 0.5;          ///< default 0.5: a correlation peak below this gives no start (delta = 0)
  double max_step_deg = 5.0;             ///< default 5 deg: consecutive rows further apart are no continuous record
  double max_condition_number = 1e3;     ///< default 1e3: Jacobian condition above which the answer is IllConditioned
  double max_relative_residual = 0.1;    ///< default 0.1: RMS residual over RMS |B| above which it is a local minimum
  observability::Options observability;  ///< default: see observability.hpp
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_ins_array (B_ins = R B_array) and time_offset_s = delta. Needs data.time_s.
RotationResult estimate(const InsData& data, const Options& options = {});

/// The start above: the delay (s) of the INS's field-direction rate after the array's, and the
/// correlation's peak.
time_series::Correlation latency_start(const InsData& data, const std::vector<Mat3>& C_nav_ins,
                                       const time_series::Segments& segments, double max_latency_s);

}  // namespace mgtcal::wahba_latency
