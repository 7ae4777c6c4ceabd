# Drift of the field during the experiment: a linear drift of 0 to 60 nT/h on every axis, with
# the diurnal variation switched off to isolate it. An experiment of 72 poses at 30 s each
# lasts 36 minutes. The scalar reference sees the drift too (it is the same background), the
# fluxgate-only methods do not know it. Question: which estimators does drift bias?
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_drift
description: Background drift 0 to 60 nT/h
trials: 200
seed: 106
field:
  diurnal_amplitude_nT: [0, 0, 0]
estimators:
  intrinsic: [paper_ls, ellipsoid, twostep, ml]
  inter_sensor: [paper_lm, kabsch, integrated]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
sweep:
  axes:
    - key: field.drift_nT_per_h
      values: [[0, 0, 0], [1, 1, 1], [5, 5, 5], [20, 20, 20], [60, 60, 60]]
      labels: ["0", "1", "5", "20", "60"]
