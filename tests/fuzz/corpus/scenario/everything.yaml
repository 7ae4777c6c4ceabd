name: small
trials: 2
seed: 5
field: {B_nav_nT: [0, 30000, -40000], drift_nT_per_h: [1, 2, 3]}
array: {positions_m: [[0.1, 0, 0], [0, 0.1, 0]]}
anomalies: [{latitude_deg: 30.9502, longitude_deg: 113.55, height_m: 45, moment_nav_Am2: [0, 0, 10]}]
experiments:
  intrinsic: {poses: {attitudes_deg: [[0, 0, 0], [90, 0, 0], [0, 90, 0], [0, 0, 90], [45, 45, 45], [10, 20, 30], [80, -30, 170]]}}
  held_out: {kind: validation, poses: {random: 5}, seconds_per_pose: 1}
estimators: {intrinsic: [paper_ls, {name: ml, label: ml2, options: {solver: ceres}}], inter_sensor: [kabsch], ins: [wahba]}
pipelines: all
outputs: {per_trial_csv: true}
sweep: {mode: zip, axes: [{key: fluxgates.noise_nT, values: [0.1, {uniform: [0.1, 1]}]}, {key: seed, values: [1, 2], labels: [a, b]}]}
