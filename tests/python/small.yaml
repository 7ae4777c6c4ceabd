# A small scenario for the Python tests: few poses and trials, every estimator, two sweep points.
name: small
trials: 3
seed: 7
experiments:
  intrinsic: {poses: {axes: [x, y, z], step_deg: 60}}
  inter_sensor: {poses: {axes: [x, y, z], step_deg: 60}}
  ins_alignment: {poses: {axes: [z, x], step_deg: 30}}
  validation_anomaly: {poses: {axes: [z], step_deg: 60}}
sweep:
  axes:
    - key: fluxgates.noise_nT
      values: [0.5, 2]
