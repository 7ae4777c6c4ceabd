# A commented scenario template: copy it, delete what you do not change, and run it with
#   build/app/mgtcal validate my.yaml && build/app/mgtcal sweep my.yaml --per-trial --out runs/my
#   build/app/mgtcal report runs/my --html
# Every key is optional. Each line gives the key's meaning, unit and DEFAULT (the value the
# simulator uses when the key is absent, sim/config.hpp); the values written here are those
# defaults (the paper's experiments; scenarios/README.md, "paper.yaml and the defaults", says where
# paper.yaml differs), except in estimators, pipelines and sweep, which show the syntax.
# A SPREAD is a number (fixed), {fixed: v}, {uniform: [lo, hi]} or {normal: [mean, sd]}, drawn
# per trial (and per sensor and axis where the quantity has them).
name: template                   # names the output folder runs/<name>; DEFAULT the file's stem
description: every key with its default
trials: 100                      # Monte-Carlo trials per sweep point; DEFAULT 100 (--trials overrides)
seed: 1                          # master seed, 0 to 2^32-1; DEFAULT 1 (--seed overrides)

# Where and when: the background field is WMM2025 at this site and date.
site: {latitude_deg: 30.95, longitude_deg: 113.55, height_m: 50}  # deg, deg, m above WGS-84; DEFAULT Yingcheng
date: 2025.5                     # decimal year or "YYYY-MM-DD"; DEFAULT 2025.5
field:
  model: wmm2025                 # geomagnetic model (any installed GeographicLib model); DEFAULT wmm2025
  # B_nav_nT: [0, 30000, -40000] # an explicit ENU background field (nT) instead of the model; DEFAULT unset
  drift_nT_per_h: [0.5, -0.8, 1.0]        # linear drift per ENU axis, nT/h; DEFAULT [0.5, -0.8, 1.0]
  diurnal_amplitude_nT: [10, 20, 12]      # diurnal sine amplitude per ENU axis, nT; DEFAULT [10, 20, 12]
  diurnal_phase_deg: [30, -60, 120]       # its phase per axis, deg; DEFAULT [30, -60, 120]
  diurnal_period_h: 24                    # its period, h; DEFAULT 24
anomalies:                       # magnetic dipoles (a list; [] for none); DEFAULT the one below
  - {position_nav_m: [30, 0, -1], moment_nav_Am2: [0, 20, -40]}  # ENU m from the site, ENU A m^2
array: {baseline_m: 0.25}        # the paper's cross, sensor 1 at +x, 2 +y, 3 -x, 4 -y, m; DEFAULT 0.25
                                 # (or positions_m: [[x, y, z], ...] in the array frame, m)

fluxgates:                       # per sensor and axis; each a SPREAD or a list of one SPREAD per sensor
  non_orthogonality_deg: {normal: [0, 0.1]}   # alpha, beta, gamma of core/intrinsic.hpp, deg; DEFAULT normal(0, 0.1)
  scale_error: {normal: [0, 0.004]}           # k - 1, dimensionless; DEFAULT normal(0, 0.004)
  offset_nT: {uniform: [-120, 120]}           # h, nT; DEFAULT uniform(-120, 120)
  noise_nT: 0.5                               # white noise sd per axis, nT; DEFAULT 0.5 (Mag-03 class)
  misalignment_deg: {uniform: [0.7, 1.4]}     # sensor v >= 2 to sensor 1, about a random axis, deg; DEFAULT uniform(0.7, 1.4)
  outlier_probability: 0.0                    # chance that one reading is an outlier; DEFAULT 0
  outlier_nT: 500                             # SPREAD, an outlier's size in a random direction, nT; DEFAULT 500
ins:                             # each a SPREAD
  misalignment_deg: {uniform: [6, 8]}         # INS to array, about a random axis, deg; DEFAULT uniform(6, 8)
  roll_noise_deg: 0.3            # white noise on the reported roll, deg; DEFAULT 0.3
  pitch_noise_deg: 0.3           # on pitch, deg; DEFAULT 0.3
  yaw_noise_deg: 0.5             # on yaw, deg; DEFAULT 0.5
scalar: {enabled: true, position_nav_m: [2, 0, 0], noise_nT: 0.05}  # the total-field reference (fixed in nav):
                                 # on/off, ENU m from the site, white noise sd nT; DEFAULT on, [2, 0, 0], 0.05

# Experiments: a name -> plan mapping. Given, it replaces the default list; an entry named like a
# default (intrinsic, inter_sensor, ins_alignment, validation_random, validation_anomaly) starts from
# that default, so only what changes need be written. DEFAULT: the paper's five, as below.
experiments:
  intrinsic:                     # kind: intrinsic (stage 1's data); the paper's 4.1
    kind: intrinsic
    poses:                       # turntable sweeps: a full turn about each axis in steps
      axes: [x, y, z]            # array axes turned about, in order
      step_deg: 30               # table step, deg
      mounting_tilt_deg: {uniform: [0, 0.2]}    # SPREAD per sweep: the chosen array axis is this far
                                                # from the table's axis (a mounting error), deg;
                                                # DEFAULT 0 for a sweep you write, uniform(0, 0.2) in the paper's
      table_angle_error_deg: {normal: [0, 0.05]}  # SPREAD per pose: added to the commanded table angle
                                                  # (the table's angular error), deg; DEFAULT as mounting_tilt_deg
    seconds_per_pose: 30         # time per pose (drift and diurnal variation act over it), s; DEFAULT 30
  inter_sensor:                  # kind: inter_sensor (stage 2's data); the paper's 4.2
    kind: inter_sensor
    poses: {axes: [x, y, z], step_deg: 15, mounting_tilt_deg: {uniform: [0, 0.2]}, table_angle_error_deg: {normal: [0, 0.05]}}
  ins_alignment:                 # kind: ins_alignment (stage 3's data); the paper's 4.3
    kind: ins_alignment
    poses: {axes: [z, x], step_deg: 10, mounting_tilt_deg: {uniform: [0, 0.2]}, table_angle_error_deg: {normal: [0, 0.05]}}
  validation_random:             # kind: validation (held out: scored, never calibrated on)
    kind: validation
    poses: {random: 36}          # 36 uniformly random attitudes (or {attitudes_deg: [[roll, pitch, yaw], ...]})
  validation_anomaly:
    kind: validation
    poses: {axes: [z, x], step_deg: 30}
    center_nav_m: [30, 0, 1.5]   # where the rig stands, ENU m from the site; DEFAULT [0, 0, 0]
                                 # (here 2.5 m above the default anomaly: localisation is scored on it)
seconds_between_experiments: 600 # idle time between experiments (the clock runs on), s; DEFAULT 600

# Who is scored. Each stage's estimators are scored with the true calibration of the earlier stages.
estimators:                      # DEFAULT: every registered estimator of the stage
  intrinsic: [paper_ls, ellipsoid, twostep, ml]   # also {name: ml, label: ml_robust, options: {outlier_rounds: 3}}
  inter_sensor: [paper_lm, kabsch, integrated]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
  ins_reference_field: true      # hand the model's field to the stage-3 estimators that use one; DEFAULT true
  system_bound: false            # also score every pipeline against the whole-system Cramer-Rao bound; DEFAULT false
pipelines:                       # end to end, each with its own upstream answers; DEFAULT one of the first estimators
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
  # - {label: joint, intrinsic: ml, inter_sensor: kabsch, ins: wahba, joint: {}}  # the joint ML estimate (slow)
  # - {label: pooled, intrinsic: ml, inter_sensor: kabsch, ins: wahba, pool_stage1: true}  # stage 1 on every calibration experiment's readings and scalar readings; DEFAULT false
outputs: {per_trial_csv: false}  # write trials.csv (the report's bootstrap intervals need it); DEFAULT false

# A sweep: each point is this scenario with the axes' values put in. A value REPLACES the setting
# at its key whole: a mapping (`key: ins`, value {roll_noise_deg: 0.01}) replaces the block, and
# the keys it leaves out are the simulator's DEFAULTS, not this file's (write them all, as
# scenarios/sweep_target.yaml does). Key paths join mapping keys and list indices with dots
# (anomalies.0.position_nav_m, experiments.intrinsic.poses.step_deg).
sweep:
  mode: grid                     # grid: every combination (last axis fastest); zip: the i-th values together
  axes:
    - key: fluxgates.noise_nT
      values: [0.5, 2]
      labels: ["0.5 nT", "2 nT"] # optional: the tables' and figures' names of the values
    - key: ins.yaw_noise_deg
      values: [0.1, 0.5]
