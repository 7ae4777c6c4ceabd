#pragma once
// The experiments of a small scenario for the app and experiment tests: few poses, so that a
// handful of trials runs in well under a second; the tests add their own name, trials, estimators
// and sweep.
#include <string>

namespace mgtcal::test {

inline const std::string kSmallExperiments = R"(experiments:
  intrinsic: {poses: {axes: [x, y, z], step_deg: 60}}
  inter_sensor: {poses: {axes: [x, y, z], step_deg: 60}}
  ins_alignment: {poses: {axes: [z, x], step_deg: 30}}
  validation_anomaly: {poses: {axes: [z], step_deg: 60}}
)";

}  // namespace mgtcal::test
