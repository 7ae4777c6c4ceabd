# A small sweep for the mpirun tests (tests/mpi/test_mpirun.sh): few poses, a few estimators,
# three points; the tests choose the trials.
name: small_mpi
trials: 4
seed: 3
experiments:
  intrinsic: {poses: {axes: [x, y, z], step_deg: 60}}
  inter_sensor: {poses: {axes: [x, y, z], step_deg: 60}}
  ins_alignment: {poses: {axes: [z, x], step_deg: 30}}
  validation_anomaly: {poses: {axes: [z], step_deg: 60}}
estimators:
  intrinsic: [paper_ls]
  inter_sensor: [kabsch, paper_lm]
  ins: [plane_normal]
outputs: {per_trial_csv: true}
sweep:
  axes:
    - {key: fluxgates.noise_nT, values: [0.2, 1, 3]}
