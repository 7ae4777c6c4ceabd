#pragma once
// A start for the joint estimator in tests: the truth moved by more than a staged answer errs.
#include <array>

#include "estimators/joint/model.hpp"

namespace mgtcal::joint_start {

/// The truth moved by about what a staged answer errs by (and more): 1e-3 on Q's entries,
/// 2 nT on the offsets, 0.1 deg on the inter-sensor rotations and 1 deg on R_ins_array.
inline Calibration perturbed(const Calibration& truth) {
  Calibration c = truth;
  for (std::size_t v = 0; v < c.sensor_count(); ++v) {
    std::array<double, 6> q = joint::q_entries(c.intrinsic[v].Q);
    for (std::size_t k = 0; k < 6; ++k) q[k] += 1e-3 * (k % 2 == 0 ? 1.0 : -1.0);
    c.intrinsic[v].Q = joint::q_matrix(q.data());
    c.intrinsic[v].h_nT += Vec3(2.0, -2.0, 1.0);
    if (v > 0) c.R_array_sensor[v] = so3_exp(Vec3(1.0, -1.0, 0.5).normalized() * deg_to_rad(0.1)) * c.R_array_sensor[v];
  }
  c.R_ins_array = so3_exp(Vec3(0.3, 1.0, -0.5).normalized() * deg_to_rad(1.0)) * c.R_ins_array;
  return c;
}

}  // namespace mgtcal::joint_start
