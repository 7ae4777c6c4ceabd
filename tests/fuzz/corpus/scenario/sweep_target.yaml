# Finding a magnetic target: the errors a user of the calibrated system sees. The paper's
# calibration experiments (scenarios/paper.yaml) at the site, then a validation sweep held
# 1.5 to 4 m above a buried dipole (45 A m^2, the paper scenario's anomaly, moved under the
# validation point), at 1.5 to 4 m: with an INS a hundred times better than the paper's at
# fluxgate noises of 0.1 and 2 nT, and with the paper's INS (0.3 deg roll and pitch noise) at the
# paper's 0.5 nT. Each pose localises the dipole from the
# calibrated tensor and field (single-point Euler deconvolution, Nara et al. 2006; the background
# field removed through the reported attitude), and reports sensor 1's compass heading and the
# nav-frame field. Question: how far from a target, and with which sensors, does the calibration
# (and which one) limit localisation, and when is it the INS or the sensor noise instead?
# Everything else: the paper scenario.
name: sweep_target
description: Dipole localisation, heading and nav field 1.5 to 4 m from a target
trials: 100
seed: 108
anomalies:
  - {position_nav_m: [0, 40, -1], moment_nav_Am2: [0, 20, -40]}
experiments:
  intrinsic: {}
  inter_sensor: {}
  ins_alignment: {}
  validation_target:
    kind: validation
    poses: {axes: [z, x], step_deg: 30}
    center_nav_m: [0, 40, 1.5]
estimators:
  intrinsic: [paper_ls, ml]
  inter_sensor: [paper_lm, kabsch]
  ins: [plane_normal, wahba]
  system_bound: true
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
  # The joint ML estimate from the best staged start, its noise model left at the paper's
  # (0.5 nT, 0.3/0.3/0.5 deg): at other points its weights are not the true ones.
  - {label: joint, intrinsic: ml, inter_sensor: kabsch, ins: wahba, joint: {}}
sweep:
  # Zipped (one point per column), not a grid: a grid's summary would be too large to commit.
  mode: zip
  axes:
    - key: experiments.validation_target.center_nav_m
      values: [[0, 40, 0.5], [0, 40, 1.5], [0, 40, 3], [0, 40, 0.5], [0, 40, 1.5], [0, 40, 3], [0, 40, 0.5], [0, 40, 1.5]]
      labels: ["1.5", "2.5", "4", "1.5", "2.5", "4", "1.5", "2.5"]
    - key: fluxgates.noise_nT
      values: [0.1, 0.1, 0.1, 2, 2, 2, 0.5, 0.5]
    - key: ins
      values:
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.003, pitch_noise_deg: 0.003, yaw_noise_deg: 0.005}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.3, pitch_noise_deg: 0.3, yaw_noise_deg: 0.5}
        - {misalignment_deg: {uniform: [4.5, 6.5]}, roll_noise_deg: 0.3, pitch_noise_deg: 0.3, yaw_noise_deg: 0.5}
      labels: [100x better INS, 100x better INS, 100x better INS, 100x better INS, 100x better INS, 100x better INS, paper INS, paper INS]
