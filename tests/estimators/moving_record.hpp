#pragma once
// Synthetic moving records for the estimators of time offsets (independent of the sim library,
// as synthetic.hpp): the turntable of synthetic.hpp turned continuously, each sweep one full turn
// about its array axis (mounted as synthetic::mounting), table angle theta(t) = rate t +
// wobble_deg sin(2 pi t / wobble_period_s), so that a wobble makes the rate change, and with
// `alternate` every second sweep turns the other way (a table turned back). Row k of
// sweep j is stamped t = k / sample_rate_Hz from the sweep's start; the INS attitude logged there
// is the rig's at t - latency, sensor v reads the field at t + skew[v].
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/frames.hpp"
#include "estimators/inputs.hpp"
#include "synthetic.hpp"

namespace mgtcal::moving_record {

struct Motion {
  std::string axes = "zx";
  double rate_deg_s = 10.0;
  double sample_rate_Hz = 20.0;
  double wobble_deg = 0.0;
  double wobble_period_s = 8.0;
  bool alternate = false;
};

inline double table_angle_rad(const Motion& m, double t_s) {
  return deg_to_rad(m.rate_deg_s * t_s + m.wobble_deg * std::sin(2.0 * M_PI * t_s / m.wobble_period_s));
}
inline double table_rate_rad_s(const Motion& m, double t_s) {
  const double w = 2.0 * M_PI / m.wobble_period_s;
  return deg_to_rad(m.rate_deg_s + m.wobble_deg * w * std::cos(w * t_s));
}
inline Mat3 C_nav_array(const Motion& m, std::size_t sweep, double t_s) {
  const double sense = m.alternate && sweep % 2 == 1 ? -1.0 : 1.0;
  return Rz(sense * table_angle_rad(m, t_s)) * synthetic::mounting(m.axes[sweep]);
}
inline std::size_t rows_per_sweep(const Motion& m) {
  return static_cast<std::size_t>(std::lround(360.0 / m.rate_deg_s * m.sample_rate_Hz));
}
/// Each sweep's time base: the sweep's rows continue the record's clock, one interval apart.
inline double stamp_s(const Motion& m, std::size_t sweep, std::size_t k) {
  return (static_cast<double>(sweep * rows_per_sweep(m)) + static_cast<double>(k)) / m.sample_rate_Hz;
}
inline double sweep_time_s(const Motion& m, std::size_t sweep, double stamp) {
  return stamp - static_cast<double>(sweep * rows_per_sweep(m)) / m.sample_rate_Hz;
}

/// Stage 3: B_array = C_nav_array(t)^T B_nav + N(0, noise^2 I); the INS attitude C_nav_array(t -
/// latency) R^T, each of its angles with N(0, attitude_noise_deg^2), and (with_gyro) its exact body
/// rate at t - latency.
inline InsData ins(const Motion& m, const Mat3& R_ins_array, double latency_s, double noise_nT, std::mt19937_64& rng,
                   double attitude_noise_deg = 0.0, bool with_gyro = true) {
  std::normal_distribution<double> normal;
  InsData data;
  for (std::size_t j = 0; j < m.axes.size(); ++j) {
    for (std::size_t k = 0; k < rows_per_sweep(m); ++k) {
      const double t = stamp_s(m, j, k), local = sweep_time_s(m, j, t);
      const Vec3 noise(normal(rng), normal(rng), normal(rng));
      data.B_array_nT.push_back(C_nav_array(m, j, local).transpose() * synthetic::field_nav_nT() + noise_nT * noise);
      InsAttitudeDeg a = attitude_from_C_nav_ins(C_nav_array(m, j, local - latency_s) * R_ins_array.transpose());
      a.roll_deg += attitude_noise_deg * normal(rng);
      a.pitch_deg += attitude_noise_deg * normal(rng);
      a.yaw_deg += attitude_noise_deg * normal(rng);
      data.ins_deg.push_back(a);
      // C = Rz(sense theta) M: the body rate is sense theta' M^T e_z, in the ins frame R of it.
      const double sense = m.alternate && j % 2 == 1 ? -1.0 : 1.0;
      const Vec3 w_array =
          sense * table_rate_rad_s(m, local - latency_s) * (synthetic::mounting(m.axes[j]).transpose() * Vec3::UnitZ());
      if (with_gyro) data.gyro_ins_rad_s.push_back(R_ins_array * w_array);
      data.sweep.push_back(static_cast<int>(j));
      data.time_s.push_back(t);
    }
  }
  return data;
}

/// Stage 2: sensor 1 (the array frame) reads the field at t + skew_reference, sensor v (frame
/// R_array_sensor^T of the array's) at t + skew_sensor; both with N(0, noise^2 I).
inline InterSensorData inter_sensor(const Motion& m, const Mat3& R_array_sensor, double skew_reference_s,
                                    double skew_sensor_s, double noise_nT, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  InterSensorData data;
  for (std::size_t j = 0; j < m.axes.size(); ++j) {
    for (std::size_t k = 0; k < rows_per_sweep(m); ++k) {
      const double t = stamp_s(m, j, k), local = sweep_time_s(m, j, t);
      const Vec3 n1(normal(rng), normal(rng), normal(rng)), nv(normal(rng), normal(rng), normal(rng));
      const Vec3 B_nav = synthetic::field_nav_nT();
      data.B_reference_nT.push_back(C_nav_array(m, j, local + skew_reference_s).transpose() * B_nav + noise_nT * n1);
      data.B_sensor_nT.push_back(
          R_array_sensor.transpose() * C_nav_array(m, j, local + skew_sensor_s).transpose() * B_nav + noise_nT * nv);
      data.time_s.push_back(t);
      data.sweep.push_back(static_cast<int>(j));
    }
  }
  return data;
}

/// Errors of (rotation vector, time offset) whitened by their predicted 4 x 4 covariance: over n
/// trials the mean of |z|^2 is chi-squared with 4 n degrees of freedom over n (sd sqrt(8 / n)),
/// and the time offset's own mean of z^2 has sd sqrt(2 / n).
class WhitenedTimedErrors {
 public:
  void add(const Mat3& R_estimate, const Mat3& R_true, double offset_s, double offset_true_s,
           const Eigen::MatrixXd& covariance) {
    ASSERT_EQ(covariance.rows(), 4);
    Eigen::Vector4d e;
    e << so3_log(R_estimate * R_true.transpose()), offset_s - offset_true_s;
    sum_ += e.dot(covariance.llt().solve(e));
    offset_sum_ += (offset_s - offset_true_s) * (offset_s - offset_true_s) / covariance(3, 3);
    ++count_;
  }
  void expect_standard() const {
    ASSERT_GT(count_, 0);
    EXPECT_NEAR(sum_ / count_, 4.0, 4.0 * std::sqrt(8.0 / count_));
    EXPECT_NEAR(offset_sum_ / count_, 1.0, 4.0 * std::sqrt(2.0 / count_));
  }

 private:
  double sum_ = 0.0, offset_sum_ = 0.0;
  int count_ = 0;
};

}  // namespace mgtcal::moving_record
