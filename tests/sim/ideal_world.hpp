#pragma once
// The simulated worlds the sim tests share: ideal instruments in a uniform, constant field, and a
// moving experiment.
#include <string>
#include <utility>
#include <vector>

#include "sim/config.hpp"

namespace mgtcal::sim::test_world {

inline const Vec3 kB_nav_nT(-3500.0, 34000.0, -36000.0);

/// Ideal instruments in a uniform, constant field: every error, noise and variation off.
inline SimConfig ideal_config(std::vector<ExperimentPlan> experiments) {
  SimConfig c;
  c.explicit_B_nav_nT = kB_nav_nT;
  c.time_variation = TimeVariation{};
  c.dipoles.clear();
  c.fluxgates.non_orthogonality_deg = Spread::fixed(0.0);
  c.fluxgates.scale_error = Spread::fixed(0.0);
  c.fluxgates.offset_nT = Spread::fixed(0.0);
  c.fluxgates.noise_nT = Spread::fixed(0.0);
  c.fluxgates.misalignment_deg = Spread::fixed(0.0);
  c.ins.misalignment_deg = Spread::fixed(0.0);
  c.ins.roll_noise_deg = c.ins.pitch_noise_deg = c.ins.yaw_noise_deg = Spread::fixed(0.0);
  c.scalar.noise_nT = Spread::fixed(0.0);
  c.experiments = std::move(experiments);
  return c;
}

/// A moving validation experiment named `name`; a continuous motion turns array z, then x (not y:
/// with no misalignment and no tilt, array y up holds the INS at pitch 90 deg, where its Euler
/// angles lose the rotation about the vertical).
inline ExperimentPlan moving_plan(MotionKind kind, double duration_s, double sample_rate_Hz,
                                  const std::string& name = "moving") {
  ExperimentPlan p;
  p.kind = ExperimentKind::Validation;
  p.name = name;
  SweepPlan sweep;
  sweep.axes = {ArrayAxis::Z, ArrayAxis::X};
  p.poses = sweep;
  MotionPlan m;
  m.kind = kind;
  m.duration_s = duration_s;
  m.sample_rate_Hz = sample_rate_Hz;
  p.motion = m;
  return p;
}

}  // namespace mgtcal::sim::test_world
