# Rotation coverage: the same number of poses spread over one turntable axis, two, three, or
# random attitudes (36 poses for stage 1, 72 for stages 2 and 3, as in the paper). Question:
# which stages need which coverage? (One axis cannot fix the rotation about it; a random set of
# attitudes has no single-axis sweeps, which the plane-normal method needs.)
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_coverage
description: One, two, three turntable axes or random attitudes at equal pose counts
trials: 200
seed: 103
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
    - key: experiments.intrinsic.poses
      values: [{axes: [z], step_deg: 10}, {axes: [z, x], step_deg: 20}, {axes: [x, y, z], step_deg: 30}, {random: 36}]
      labels: [one axis, two axes, three axes, random]
    - key: experiments.inter_sensor.poses
      values: [{axes: [z], step_deg: 5}, {axes: [z, x], step_deg: 10}, {axes: [x, y, z], step_deg: 15}, {random: 72}]
      labels: [one axis, two axes, three axes, random]
    - key: experiments.ins_alignment.poses
      values: [{axes: [z], step_deg: 5}, {axes: [z, x], step_deg: 10}, {axes: [z, x, y], step_deg: 15}, {random: 72}]
      labels: [one axis, two axes, three axes, random]
