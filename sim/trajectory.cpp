#include "sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mgtcal::sim {

namespace {

constexpr int kHeadings = 4;
constexpr double kQuarterTurnRad = 0.5 * kPi;

/// A sinusoidal manoeuvre's angle and rate at s seconds into it.
struct Swing {
  double angle_rad = 0.0;
  double rate_rad_s = 0.0;
};

Swing swing(double amplitude_deg, double period_s, double s) {
  const double w = 2.0 * kPi / period_s;
  const double a = deg_to_rad(amplitude_deg);
  return Swing{a * std::sin(w * s), a * w * std::cos(w * s)};
}

/// The INS frame's attitude and rate at t_s into a manoeuvre pattern (sim/motion.hpp).
MotionState manoeuvre_state(const ManoeuvreMotion& m, double t_s) {
  Swing roll, pitch, yaw;
  double heading_rad = 0.0;
  int heading = 0;
  double s = t_s;
  const double manoeuvre_s[3] = {m.cycles * m.roll_period_s, m.cycles * m.pitch_period_s, m.cycles * m.yaw_period_s};
  for (; heading < kHeadings; ++heading) {
    heading_rad = heading * kQuarterTurnRad;
    const bool last = heading + 1 == kHeadings;
    if (s < manoeuvre_s[0]) {
      roll = swing(m.roll_amplitude_deg, m.roll_period_s, s);
      break;
    }
    s -= manoeuvre_s[0];
    if (s < manoeuvre_s[1]) {
      pitch = swing(m.pitch_amplitude_deg, m.pitch_period_s, s);
      break;
    }
    s -= manoeuvre_s[1];
    if (s < manoeuvre_s[2] || last) {
      yaw = swing(m.yaw_amplitude_deg, m.yaw_period_s, s);
      break;
    }
    s -= manoeuvre_s[2];
    if (s < m.turn_s) {
      // A right turn: the heading grows by a quarter turn along (1 - cos) / 2.
      const double w = kPi / m.turn_s;
      heading_rad += 0.5 * kQuarterTurnRad * (1.0 - std::cos(w * s));
      yaw.rate_rad_s = -0.5 * kQuarterTurnRad * w * std::sin(w * s);
      break;
    }
    s -= m.turn_s;
  }
  heading = std::min(heading, kHeadings - 1);
  // yaw = -heading (core/frames.hpp); C = Rz(yaw) Rx(pitch) Ry(roll) has the body rate
  //   w = Ry^T Rx^T e_z yaw' + Ry^T e_x pitch' + e_y roll'.
  const double yaw_rad = -heading_rad + yaw.angle_rad;
  const Mat3 Ry_roll = Ry(roll.angle_rad), Rx_pitch = Rx(pitch.angle_rad);
  MotionState state;
  state.C_nav_ins = Rz(yaw_rad) * Rx_pitch * Ry_roll;
  state.omega_ins_rad_s =
      Ry_roll.transpose() * (Rx_pitch.transpose() * Vec3::UnitZ() * yaw.rate_rad_s + Vec3::UnitX() * pitch.rate_rad_s) +
      Vec3::UnitY() * roll.rate_rad_s;
  state.sweep = heading;
  return state;
}

Trajectory::Tumble draw_tumble(const TumbleMotion& m, double duration_s, RandomStream& rng) {
  Trajectory::Tumble t;
  constexpr int kTones = TumbleMotion::kTumbleTones;
  // Each axis's rate has mean square kTones a^2 / 2, and |w|^2 three times that.
  t.amplitude_rad_s = deg_to_rad(m.rms_rate_deg_per_s) * std::sqrt(2.0 / (3.0 * kTones));
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < kTones; ++k) {
      t.angular_frequency_rad_s(axis, k) = 2.0 * kPi * m.bandwidth_Hz * rng.uniform01();
      t.phase_rad(axis, k) = 2.0 * kPi * rng.uniform01();
    }
  }
  const double max_rate_rad_s = std::sqrt(3.0) * kTones * t.amplitude_rad_s;
  const double W = std::max(max_rate_rad_s, 2.0 * kPi * m.bandwidth_Hz);
  const auto steps = static_cast<std::size_t>(std::ceil(duration_s * W / kTumbleStepRad));
  t.step_s = duration_s / static_cast<double>(std::max<std::size_t>(steps, 1));
  t.knots.reserve(steps + 1);
  Mat3 C = rng.uniform_rotation();
  t.knots.emplace_back(C);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t0 = static_cast<double>(k) * t.step_s;
    const Vec3 theta = magnus4_step_rad(t.omega_array_rad_s(t0 + kGaussLow * t.step_s),
                                        t.omega_array_rad_s(t0 + kGaussHigh * t.step_s), t.step_s);
    // Quaternion products keep the knots on SO(3) without re-orthogonalising.
    t.knots.push_back((t.knots.back() * Eigen::Quaterniond(so3_exp(theta))).normalized());
  }
  return t;
}

}  // namespace

Vec3 magnus4_step_rad(const Vec3& w1_rad_s, const Vec3& w2_rad_s, double h_s) {
  constexpr double kSqrt3Over12 = 0.14433756729740644113;
  return 0.5 * h_s * (w1_rad_s + w2_rad_s) + kSqrt3Over12 * h_s * h_s * w1_rad_s.cross(w2_rad_s);
}

Vec3 Trajectory::Tumble::omega_array_rad_s(double t_s) const {
  const auto arguments = (angular_frequency_rad_s * t_s + phase_rad).array();
  return amplitude_rad_s * arguments.sin().matrix().rowwise().sum();
}

Trajectory::Trajectory(std::variant<Continuous, Tumble, Manoeuvres> kind, const Mat3& R_ins_array,
                       const Vec3& center_nav_m, double duration_s)
    : kind_(std::move(kind)), R_ins_array_(R_ins_array), center_nav_m_(center_nav_m), duration_s_(duration_s) {}

MotionState Trajectory::array_state(const Mat3& C_nav_array, const Vec3& omega_array_rad_s, int sweep) const {
  // The INS is rigid with the array: C_nav_ins = C_nav_array R_ins_array^T, so its body rate is
  // the array's turned into the ins frame.
  MotionState state;
  state.C_nav_ins = C_nav_array * R_ins_array_.transpose();
  state.omega_ins_rad_s = R_ins_array_ * omega_array_rad_s;
  state.center_nav_m = center_nav_m_;
  state.sweep = sweep;
  return state;
}

MotionState Trajectory::at(double t_s) const {
  if (const auto* c = std::get_if<Continuous>(&kind_)) {
    const auto last = static_cast<double>(c->mounted.size() - 1);
    const double axis = std::clamp(std::floor(t_s / c->axis_s), 0.0, last);
    const auto index = static_cast<std::size_t>(axis);
    const double rate_rad_s = c->alternate && index % 2 == 1 ? -c->rate_rad_s : c->rate_rad_s;
    const double angle_rad = rate_rad_s * (t_s - axis * c->axis_s);
    const Mat3& mounted = c->mounted[index];
    // C = Rz(rate t) M: the body rate is M^T e_z rate, constant on each axis.
    return array_state(Rz(angle_rad) * mounted, mounted.transpose() * Vec3::UnitZ() * rate_rad_s,
                       static_cast<int>(axis));
  }
  if (const auto* m = std::get_if<Manoeuvres>(&kind_)) {
    MotionState state = manoeuvre_state(m->motion, t_s);
    const double azimuth_rad = deg_to_rad(m->motion.track_azimuth_deg);
    const Vec3 along_nav(std::sin(azimuth_rad), std::cos(azimuth_rad), 0.0);
    state.center_nav_m = center_nav_m_ + m->motion.speed_m_per_s * (t_s - 0.5 * duration_s_) * along_nav;
    return state;
  }
  const Tumble& tumble = std::get<Tumble>(kind_);
  const auto last = static_cast<double>(tumble.knots.size() - 1);
  const double k = std::clamp(std::floor(t_s / tumble.step_s), 0.0, last);
  const double t0 = k * tumble.step_s, h = t_s - t0;
  const Vec3 theta =
      magnus4_step_rad(tumble.omega_array_rad_s(t0 + kGaussLow * h), tumble.omega_array_rad_s(t0 + kGaussHigh * h), h);
  const Mat3 C_nav_array = tumble.knots[static_cast<std::size_t>(k)].toRotationMatrix() * so3_exp(theta);
  return array_state(C_nav_array, tumble.omega_array_rad_s(t_s), kNoSweep);
}

Trajectory realize_trajectory(const ExperimentPlan& plan, const Mat3& R_ins_array, RandomStream& rng) {
  if (!plan.motion) throw std::invalid_argument("experiment '" + plan.name + "' has no motion");
  const double duration_s = plan.motion->duration();
  if (const auto* continuous = std::get_if<ContinuousMotion>(&plan.motion->kind)) {
    const auto* sweep = std::get_if<SweepPlan>(&plan.poses);
    if (sweep == nullptr) {
      throw std::invalid_argument("experiment '" + plan.name + "': a continuous motion turns a sweep plan's axes");
    }
    Trajectory::Continuous c;
    for (const ArrayAxis axis : sweep->axes) c.mounted.push_back(draw_mounting(*sweep, axis, rng));
    c.rate_rad_s = deg_to_rad(continuous->rate_deg_per_s);
    c.alternate = continuous->alternate;
    c.axis_s = duration_s / static_cast<double>(c.mounted.size());
    return Trajectory(std::move(c), R_ins_array, plan.center_nav_m, duration_s);
  }
  if (const auto* tumble = std::get_if<TumbleMotion>(&plan.motion->kind)) {
    return Trajectory(draw_tumble(*tumble, duration_s, rng), R_ins_array, plan.center_nav_m, duration_s);
  }
  return Trajectory(Trajectory::Manoeuvres{std::get<ManoeuvreMotion>(plan.motion->kind)}, R_ins_array,
                    plan.center_nav_m, duration_s);
}

}  // namespace mgtcal::sim
