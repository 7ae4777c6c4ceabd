#pragma once
// The realised motion of one moving experiment in one trial (sim/motion.hpp): the INS frame's
// attitude, angular velocity and the array's position at any instant, so that each instrument can
// be sampled at its own times (sim/timing.hpp).
//
// Continuous turns and manoeuvres are in closed form. A tumble's attitude is integrated from its
// body rates by the fourth-order Magnus method on a uniform grid of knots, h apart (the knots
// keep the attitude; an instant between two knots is one more Magnus step from the earlier one):
//   C(t + h) = C(t) exp([theta]),  theta = h/2 (w1 + w2) + sqrt(3)/12 h^2 (w1 x w2),
// with w1, w2 the rates at the Gauss points t + (1/2 -+ sqrt(3)/6) h. For dC/dt = C [w]x with
// smooth w, the error of one step is O(h^5) and that of T / h steps O(T h^4); the grid is chosen
// so that h W <= kTumbleStepRad with W = max(max |w|, 2 pi bandwidth), which keeps the attitude
// error of a tumble below 1e-9 rad per second of record (tests/sim/test_trajectory.cpp measures
// it against a closed-form precession, and the fourth order).
#include <cstddef>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "sim/plans.hpp"
#include "sim/random.hpp"

namespace mgtcal::sim {

/// The rig at one instant. dC_nav_ins/dt = C_nav_ins [omega_ins_rad_s]x.
struct MotionState {
  Mat3 C_nav_ins = Mat3::Identity();
  Vec3 omega_ins_rad_s = Vec3::Zero();  ///< angular velocity of ins against nav, in the ins frame
  Vec3 center_nav_m = Vec3::Zero();     ///< the array origin, ENU metres from the site
  int sweep = kNoSweep;                 ///< continuous: the axis; manoeuvres: the heading (0 N .. 3 W)
};

/// One fourth-order Magnus step of length h_s for dC/dt = C [w]x (the file comment): the rotation
/// vector theta with C(t + h) = C(t) exp([theta]), from the rates at the two Gauss points.
Vec3 magnus4_step_rad(const Vec3& w1_rad_s, const Vec3& w2_rad_s, double h_s);
/// The Gauss points of a step, as fractions of its length.
constexpr double kGaussLow = 0.5 - 0.28867513459481288225;   // 1/2 - sqrt(3)/6
constexpr double kGaussHigh = 0.5 + 0.28867513459481288225;  // 1/2 + sqrt(3)/6
/// h W of the tumble's integration grid (the file comment).
constexpr double kTumbleStepRad = 0.02;

class Trajectory {
 public:
  struct Continuous {
    std::vector<Mat3> mounted;  ///< C_nav_array at table angle 0, per axis
    double rate_rad_s = 0.0;
    double axis_s = 0.0;     ///< time on each axis
    bool alternate = false;  ///< odd axes turn at -rate_rad_s
  };
  struct Tumble {
    double amplitude_rad_s = 0.0;
    Eigen::Matrix<double, 3, TumbleMotion::kTumbleTones> angular_frequency_rad_s, phase_rad;
    double step_s = 0.0;
    std::vector<Eigen::Quaterniond> knots;  ///< q_nav_array at k step_s
    Vec3 omega_array_rad_s(double t_s) const;
  };
  struct Manoeuvres {
    ManoeuvreMotion motion;
  };

  Trajectory(std::variant<Continuous, Tumble, Manoeuvres> kind, const Mat3& R_ins_array, const Vec3& center_nav_m,
             double duration_s);

  /// The state at t_s seconds from the experiment's start (t_s may lie a little outside
  /// [0, duration]: continuous and manoeuvres extend their first and last segments, a tumble
  /// integrates from its first or last knot).
  MotionState at(double t_s) const;
  double duration_s() const { return duration_s_; }

 private:
  MotionState array_state(const Mat3& C_nav_array, const Vec3& omega_array_rad_s, int sweep) const;

  std::variant<Continuous, Tumble, Manoeuvres> kind_;
  Mat3 R_ins_array_;
  Vec3 center_nav_m_;
  double duration_s_;
};

/// The trajectory of a moving experiment (plan.motion set) for one trial. Continuous turns use
/// the plan's sweep (its axes and mounting tilt: the tilt drawn per axis as the static sweeps
/// draw it); a tumble draws its tones and start attitude. Throws std::invalid_argument if the
/// plan has no motion, or a continuous motion has no sweep plan.
Trajectory realize_trajectory(const ExperimentPlan& plan, const Mat3& R_ins_array, RandomStream& rng);

}  // namespace mgtcal::sim
