#pragma once
// The paper's three calibration experiments with every noise, drift and anomaly switched off:
// the field is one vector in nav at every sensor and pose, and every measurement model holds
// exactly. Shared by the estimator and experiment tests.
#include "sim/config.hpp"

namespace mgtcal::test {

inline sim::SimConfig exact_paper_config() {
  sim::SimConfig c;
  c.time_variation = sim::TimeVariation{};
  c.dipoles.clear();
  c.fluxgates.noise_nT = sim::Spread::fixed(0.0);
  c.ins.roll_noise_deg = c.ins.pitch_noise_deg = c.ins.yaw_noise_deg = sim::Spread::fixed(0.0);
  c.scalar.noise_nT = sim::Spread::fixed(0.0);
  c.experiments = {sim::paper_intrinsic_plan(), sim::paper_inter_sensor_plan(), sim::paper_ins_alignment_plan()};
  return c;
}

}  // namespace mgtcal::test
