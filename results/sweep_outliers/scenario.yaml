# Outliers: each fluxgate reading is, with the given probability, corrupted by an extra 500 nT
# in a random direction (a glitch, a vehicle passing). The plain least-squares estimators take
# the corrupted readings at face value; the variants below reject or down-weight them. Question:
# how fast does each estimator break as outliers become common, and what does robustness cost
# when there are none?
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_outliers
description: Outlier readings with probability 0 to 10 percent
trials: 200
seed: 107
fluxgates:
  outlier_nT: 500
estimators:
  intrinsic:
    - paper_ls
    - {name: paper_ls, label: paper_ls_reject, options: {outlier_rounds: 5}}
    - ml
    - {name: ml, label: ml_huber, options: {huber_scale: 2.0}}
  inter_sensor:
    - paper_lm
    - {name: paper_lm, label: paper_lm_huber, options: {huber_scale: 5.0}}
    - kabsch
  ins:
    - plane_normal
    - wahba
    - {name: wahba, label: wahba_huber, options: {huber_scale: 300.0}}
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: robust, intrinsic: ml_huber, inter_sensor: paper_lm_huber, ins: wahba_huber}
sweep:
  axes:
    - key: fluxgates.outlier_probability
      values: [0, 0.01, 0.03, 0.1]
