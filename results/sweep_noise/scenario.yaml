# Sensor noise: fluxgate white noise from 0.1 to 10 nT per axis (the paper's Mag-03 class is
# about 0.5 nT), everything else the paper scenario (scenarios/paper.yaml, which spells out the
# simulator's defaults). Question: how does each estimator's error grow with the noise, and does
# it stay at the Cramer-Rao bound?
name: sweep_noise
description: Fluxgate noise 0.1 to 10 nT
trials: 200
seed: 101
estimators:
  intrinsic: [paper_ls, ellipsoid, twostep, ml]
  inter_sensor: [paper_lm, kabsch, integrated]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
sweep:
  axes:
    - key: fluxgates.noise_nT
      values: [0.1, 0.3, 1, 3, 10]
