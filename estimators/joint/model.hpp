#pragma once
// The whole system's measurement model, the one the simulator draws from (sim/generator.cpp),
// for the joint estimator and the whole-system Cramer-Rao bound. Written once, generic in the
// scalar, so that Ceres differentiates it automatically for both.
//
// Sample i of calibration experiment e (every calibration experiment alike):
//   raw_v,i    = Q_v^-1 R_v^T B_i + h_v + n_v,i,      n_v,i ~ N(0, s_v^2 I)     (fluxgate v)
//   B_i        = F_i R_ins^T C(a_i)^T u_e                                         (array frame)
//   scalar_i   = F_i + n_s,i,                          n_s,i ~ N(0, s_s^2)       (scalar reference)
//   reported_i = a_i + n_a,i,                          n_a,i ~ N(0, diag(s_r, s_p, s_y)^2)  (INS)
// with Q_v the pattern of eq. (8) (sensor v's intrinsic calibration, B = Q (raw - h)), R_v the
// stage-2 rotation (R_1 = I: sensor 1 defines the array frame), R_ins = R_ins_array (stage 3),
// C(a) = C_nav_ins at the true attitude a, u_e the unit direction of the experiment's nav field
// and F_i its magnitude at sample i (per sample: the scalar reference follows the diurnal
// variation, which the fluxgates see as well; its slow turn of the direction is not modelled,
// as in every stage-3 method). The field is taken as uniform across the array.
//
// Parameters. Global: per sensor the six entries of Q's pattern and h (9), per sensor v >= 2 a
// rotation vector d_v with R_v = exp([d_v]x) R_v0, and d_ins with R_ins = exp([d_ins]x) R_ins0
// (left perturbations of a base point). Per experiment: u_e = normalize(u0 + a t1 + b t2), t1
// and t2 an orthonormal tangent basis at u0. Per sample: (F_i, a_i - reported_i), the nuisance
// that the Schur complement eliminates.
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <ceres/rotation.h>
#include <Eigen/Core>
#include <Eigen/LU>

#include "core/dataset.hpp"

namespace mgtcal::joint {

/// The noise levels of the model above. An infinite level drops that instrument's residuals
/// (used by the bound to hold information out); the estimator requires finite positive levels.
struct Noise {
  std::vector<double> fluxgate_nT;  ///< per sensor
  double scalar_nT = 0.05;
  Vec3 attitude_rad = Vec3::Zero();  ///< roll, pitch, yaw
};

/// Where each global parameter sits in the joint vector (sensors n, experiments m).
struct Layout {
  std::size_t sensors = 0;
  std::size_t experiments = 0;
  static constexpr int kIntrinsic = 9;  ///< Q pattern (6), h (3)
  int intrinsic(std::size_t v) const { return static_cast<int>(9 * v); }
  /// Rotation vector of sensor v >= 1 (0-based).
  int inter_sensor(std::size_t v) const { return static_cast<int>(9 * sensors + 3 * (v - 1)); }
  int ins() const { return static_cast<int>(12 * sensors - 3); }
  /// The calibration's parameters: 12 n.
  int calibration_size() const { return ins() + 3; }
  int direction(std::size_t e) const { return calibration_size() + static_cast<int>(2 * e); }
  /// Calibration and field directions: what remains after the per-sample nuisance is eliminated.
  int size() const { return direction(experiments); }
};

/// Q's six free entries in the order (0,0), (0,2), (1,0), (1,1), (1,2), (2,2) and back.
std::array<double, 6> q_entries(const Mat3& Q);
template <class T>
Eigen::Matrix<T, 3, 3> q_matrix(const T* q) {
  Eigen::Matrix<T, 3, 3> Q;
  Q << q[0], T(0.0), q[1], q[2], q[3], q[4], T(0.0), T(0.0), q[5];
  return Q;
}

/// The calibration moved by `step` along global parameter `index` of the layout (rotations on
/// the left, as in the model): the map the bound's derivatives of reported quantities use.
Calibration with_step(const Calibration& c, const Layout& layout, int index, double step);

/// An orthonormal tangent basis (t1, t2) at the unit vector u.
std::array<Vec3, 2> tangent_basis(const Vec3& u);

/// One sensor's reading at one sample: 3 residuals (raw - predicted) / s_v. Parameter blocks:
/// sample (F_nT, d_roll, d_pitch, d_yaw rad), q (6), h (3), d_sensor (3), d_ins (3), u (2).
struct FluxgateResidual {
  Vec3 raw_nT;
  Vec3 reported_rad;  ///< roll, pitch, yaw as reported
  Mat3 R_sensor0;     ///< R_array_sensor at d_sensor = 0
  Mat3 R_ins0;        ///< R_ins_array at d_ins = 0
  Vec3 u0;
  std::array<Vec3, 2> tangent;
  double weight = 1.0;  ///< 1 / s_v

  template <class T>
  bool operator()(const T* sample, const T* q, const T* h, const T* d_sensor, const T* d_ins, const T* u, T* r) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    const V3 direction = (u0.cast<T>() + u[0] * tangent[0].cast<T>() + u[1] * tangent[1].cast<T>()).normalized();
    const M3 C =
        C_nav_ins(T(reported_rad(0)) + sample[1], T(reported_rad(1)) + sample[2], T(reported_rad(2)) + sample[3]);
    const V3 B_array = left_rotation(d_ins, R_ins0).transpose() * (C.transpose() * (sample[0] * direction));
    const V3 B_sensor = left_rotation(d_sensor, R_sensor0).transpose() * B_array;
    const V3 predicted = q_matrix(q).inverse() * B_sensor + Eigen::Map<const V3>(h);
    for (int k = 0; k < 3; ++k) r[k] = T(weight) * (T(raw_nT(k)) - predicted(k));
    return true;
  }

  /// exp([d]x) R0.
  template <class T>
  static Eigen::Matrix<T, 3, 3> left_rotation(const T* d, const Mat3& R0) {
    Eigen::Matrix<T, 3, 3> E;
    ceres::AngleAxisToRotationMatrix(d, ceres::ColumnMajorAdapter3x3(E.data()));
    return E * R0.cast<T>();
  }
  /// Rz(yaw) Rx(pitch) Ry(roll), core/frames.hpp's C_nav_ins, generic in the scalar.
  template <class T>
  static Eigen::Matrix<T, 3, 3> C_nav_ins(const T& roll, const T& pitch, const T& yaw) {
    using std::cos;
    using std::sin;
    Eigen::Matrix<T, 3, 3> Rz, Rx, Ry;
    Rz << cos(yaw), -sin(yaw), T(0.0), sin(yaw), cos(yaw), T(0.0), T(0.0), T(0.0), T(1.0);
    Rx << T(1.0), T(0.0), T(0.0), T(0.0), cos(pitch), -sin(pitch), T(0.0), sin(pitch), cos(pitch);
    Ry << cos(roll), T(0.0), sin(roll), T(0.0), T(1.0), T(0.0), -sin(roll), T(0.0), cos(roll);
    return Rz * Rx * Ry;
  }
};

/// The scalar reference and the reported attitude at one sample: 4 residuals
/// ((scalar - F) / s_s, (reported - a) / s_a per angle). Parameter block: the sample's.
struct ReferenceResidual {
  double scalar_nT = kNaN;  ///< NaN: no scalar reading (that residual is 0)
  double scalar_weight = 0.0;
  Vec3 attitude_weight = Vec3::Zero();

  template <class T>
  bool operator()(const T* sample, T* r) const {
    r[0] = std::isfinite(scalar_nT) ? T(scalar_weight) * (T(scalar_nT) - sample[0]) : T(0.0);
    for (int k = 0; k < 3; ++k) r[1 + k] = -T(attitude_weight(k)) * sample[1 + k];
    return true;
  }
};

/// Everything the model needs of the calibration experiments and a base point.
struct Problem {
  Layout layout;
  std::vector<const Experiment*> experiments;
  Calibration base;              ///< R_v0, R_ins0 and the Q, h of the point
  std::vector<Vec3> direction0;  ///< u0 per experiment (unit)
  Noise noise;
};

/// The values of every parameter block at a point of the model.
struct Point {
  std::vector<double> global;                  ///< layout.size(): rotations and directions as offsets from the base
  std::vector<std::array<double, 4>> samples;  ///< per sample of every experiment, in order
};

/// The base point's own values: calibration offsets zero, F_i the scalar reading (or the
/// magnitude of sensor 1's calibrated reading where there is none), attitude offsets zero.
Point base_point(const Problem& problem);
/// The calibration at a point.
Calibration calibration_at(const Problem& problem, const Point& point);

/// Fisher information of the global parameters (calibration and field directions) at a point,
/// with every sample's nuisance eliminated: sum over samples of J_g^T J_g - J_g^T J_n (J_n^T
/// J_n)^+ J_n^T J_g of the whitened residuals. The pseudo-inverse keeps a sample whose nuisance
/// is not fully observed (attitude held out) exact: those directions carry no information.
Eigen::MatrixXd information(const Problem& problem, const Point& point);

}  // namespace mgtcal::joint

namespace mgtcal::joint {

/// F^-1 after equilibration (parameters of different units alone would make F's condition
/// number large), or nothing when F is not finite, not positive definite, or its equilibrated
/// condition number exceeds max_condition. `condition` (optional) receives that number.
std::optional<Eigen::MatrixXd> invert_information(const Eigen::MatrixXd& F, double max_condition,
                                                  double* condition = nullptr);

}  // namespace mgtcal::joint
