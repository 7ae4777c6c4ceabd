# Distance to an anomaly: the paper's calibration assumes a uniform field. Here a dipole
# (45 A m^2, 1 m deep) sits 2 to 30 m west of the calibration site, so the sensors (0.25 m apart)
# see a gradient across the array; the scalar reference stays 2 m east. Validation is far from
# the anomaly (200 m west), so errors there are the calibration's own. Question: how close to a
# magnetic object can one calibrate before the gradient biases each stage?
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_anomaly
description: Calibration 2 to 30 m from a dipole anomaly
trials: 200
seed: 104
anomalies:
  - {position_nav_m: [-30, 0, -1], moment_nav_Am2: [0, 20, -40]}
experiments:
  intrinsic: {}
  inter_sensor: {}
  ins_alignment: {}
  validation_clean:
    kind: validation
    poses: {random: 36}
    center_nav_m: [-200, 0, 0]
estimators:
  intrinsic: [paper_ls, ellipsoid, twostep, ml]
  inter_sensor: [paper_lm, kabsch, integrated]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
sweep:
  axes:
    - key: anomalies.0.position_nav_m
      values: [[-2, 0, -1], [-3, 0, -1], [-5, 0, -1], [-8, 0, -1], [-15, 0, -1], [-30, 0, -1]]
      labels: ["2", "3", "5", "8", "15", "30"]
