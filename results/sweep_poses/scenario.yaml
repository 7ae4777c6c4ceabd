# Number of poses and step size: the three calibration experiments with turntable steps from
# 120 to 10 degrees (the paper: 30, 15 and 10), so 9 to 108 poses for stages 1 and 2 and 6 to
# 72 for stage 3. Question: how many poses does each stage need, and what does a finer step buy?
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_poses
description: Turntable step 120 to 10 degrees in every calibration experiment
trials: 200
seed: 102
estimators:
  intrinsic: [paper_ls, ellipsoid, twostep, ml]
  inter_sensor: [paper_lm, kabsch, integrated]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
sweep:
  mode: zip
  axes:
    - {key: experiments.intrinsic.poses.step_deg, values: [120, 90, 60, 45, 30, 15, 10]}
    - {key: experiments.inter_sensor.poses.step_deg, values: [120, 90, 60, 45, 30, 15, 10]}
    - {key: experiments.ins_alignment.poses.step_deg, values: [120, 90, 60, 45, 30, 15, 10]}
