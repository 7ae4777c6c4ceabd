#pragma once
// Moving experiments: what the rig does while the instruments sample it continuously, beside the
// static plans of sim/plans.hpp (where the rig stops at each pose). The motion is realised per
// trial as a Trajectory (sim/trajectory.hpp) and sampled by the instruments with their own timing
// (sim/timing.hpp, sim/gyro.hpp).
#include <cstddef>
#include <string>
#include <variant>

namespace mgtcal::sim {

/// The experiment's sweep plan (its axes and mounting tilt) turned continuously: each axis in turn,
/// for an equal share of the duration, at a constant table rate. The table angle error of the
/// plan does not apply (a continuously turning table has no commanded stops). Array y up with an
/// INS aligned to the array and no mounting tilt holds the INS at pitch 90 deg, the gimbal lock of
/// its Euler angles (core/frames.hpp), where the dataset's angles lose the turn: the static plans
/// avoid it for the same reason (sim/plans.hpp).
struct ContinuousMotion {
  double rate_deg_per_s = 10.0;  ///< table rate; default 10 deg/s
  /// true: every second axis turns the other way (a table turned back), so that the nav-frame
  /// rate changes sign, which an INS latency needs to show with the field free
  /// (estimators/stage3/wahba_latency.hpp); default false: every axis turns the same way.
  bool alternate = false;
};

/// A hand-held tumble: each body-axis rate (array frame) a sum of kTumbleTones sinusoids with
/// frequencies uniform in (0, bandwidth_Hz] and random phases, drawn per trial, scaled so that
/// the rms of |omega| over a long record is rms_rate_deg_per_s; the start attitude uniform on
/// SO(3). The attitude is integrated from the rates (sim/trajectory.hpp states the error bound).
struct TumbleMotion {
  static constexpr int kTumbleTones = 8;
  double rms_rate_deg_per_s = 30.0;  ///< default 30 deg/s
  double bandwidth_Hz = 0.5;         ///< highest tone; default 0.5 Hz
};

/// The aeromagnetic compensation pattern on the four headings N, E, S, W in that order: on each,
/// `cycles` sinusoidal rolls, then pitches, then yaws (angle = amplitude sin(2 pi t / period),
/// zero at both ends of each manoeuvre), then a smooth 90-degree right turn of turn_s seconds
/// (yaw follows (1 - cos) / 2) to the next heading. Attitudes are those of the INS frame
/// (C_nav_ins = Rz(yaw) Rx(pitch) Ry(roll), core/frames.hpp). Optionally the vehicle moves along
/// a straight level track at speed_m_per_s, azimuth track_azimuth_deg (clockwise from north),
/// passing the experiment's center_nav_m half-way through. The duration follows from the
/// periods: 4 cycles (roll + pitch + yaw periods) + 3 turns.
struct ManoeuvreMotion {
  double roll_amplitude_deg = 10.0;  ///< default +-10 deg (the FOM pattern)
  double pitch_amplitude_deg = 5.0;  ///< default +-5 deg
  double yaw_amplitude_deg = 5.0;    ///< default +-5 deg
  double roll_period_s = 6.0;        ///< default 6 s
  double pitch_period_s = 6.0;       ///< default 6 s
  double yaw_period_s = 6.0;         ///< default 6 s
  int cycles = 2;                    ///< per manoeuvre; default 2
  double turn_s = 20.0;              ///< each 90-degree turn; default 20 s
  double speed_m_per_s = 0.0;        ///< along the track; default 0 (manoeuvres on the spot)
  double track_azimuth_deg = 0.0;    ///< clockwise from north; default 0 (north)

  double duration_s() const;
};

using MotionKind = std::variant<ContinuousMotion, TumbleMotion, ManoeuvreMotion>;
std::string motion_kind_name(const MotionKind& kind);

/// A moving experiment: the motion, and the fluxgates' sample rate over the duration. The
/// fluxgate epochs are k / sample_rate_Hz for k = 0 .. sample_count() - 1.
struct MotionPlan {
  MotionKind kind = ContinuousMotion{};
  double sample_rate_Hz = 100.0;  ///< fluxgate epochs per second; default 100 Hz
  /// Continuous and tumble: the record's length; default 108 s (one full turn of each of three
  /// axes at the default 10 deg/s). Manoeuvres: ignored, ManoeuvreMotion::duration_s().
  double duration_s = 108.0;

  double duration() const;
  std::size_t sample_count() const;
  /// Empty if valid, otherwise the field at fault.
  std::string validate() const;
};

}  // namespace mgtcal::sim
