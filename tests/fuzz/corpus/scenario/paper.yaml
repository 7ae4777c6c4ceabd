# The paper's three calibration experiments (section 4), simulated.
#
# Wang Minkang, "Multi-Source Error Comprehensive Suppression Methods for Magnetic Gradient
# Tensor Detection System": four Mag-03 fluxgates in a cross with an INS, at the Yingcheng
# seismic station (Hubei), calibrated in three stages on a non-magnetic turntable.
#
# Assumptions (the paper does not give these; each is chosen so that the simulated "before"
# figures land in the paper's ranges, see results/README.md for the comparison):
# - Site 30.95 N, 113.55 E, 50 m; mid-2025; WMM2025 background (|B| about 50 uT); a quiet day:
#   drift 0.5 to 1 nT/h per axis and a diurnal variation of 10 to 20 nT amplitude.
# - One buried dipole (20, -40 A m^2 north/up) 30 m east of the site: negligible at the
#   calibration site, about 300 nT at the validation sweep 2.5 m above it.
# - Fluxgate errors per sensor and axis: non-orthogonality normal(0, 0.1 deg), scale error
#   normal(0, 3e-3), offset uniform(-100, 100) nT, white noise 0.5 nT (Table 1 before: 54 to
#   175 nT; after: 0.4 to 1.4 nT).
# - Inter-sensor misalignment 0.7 to 1.4 deg about a random axis (Table 2 before: 300 to 630 nT).
# - INS to array misalignment 4.5 to 6.5 deg (Table 3 before: 2300 to 3400 nT); INS attitude
#   noise 0.3 deg roll and pitch, 0.5 deg yaw (a GNSS-aided INS of the CGI-430 class; Table 3
#   after: a few hundred nT).
# - Cesium reference 2 m east of the rig, 0.05 nT noise.
# - Turntable: the chosen axis within 0.2 deg of the table axis, table angle good to 0.05 deg.
# Everything not written below is the simulator's default (sim/config.hpp), which is this
# scenario; the values are spelled out here so that the file documents itself.
name: paper
description: The paper's section 4 experiments with every estimator
trials: 1000
seed: 20250701

site: {latitude_deg: 30.95, longitude_deg: 113.55, height_m: 50}
date: 2025.5
field:
  model: wmm2025
  drift_nT_per_h: [0.5, -0.8, 1.0]
  diurnal_amplitude_nT: [10, 20, 12]
  diurnal_phase_deg: [30, -60, 120]
anomalies:
  - {position_nav_m: [30, 0, -1], moment_nav_Am2: [0, 20, -40]}
array: {baseline_m: 0.25}

fluxgates:
  non_orthogonality_deg: {normal: [0, 0.1]}
  scale_error: {normal: [0, 0.003]}
  offset_nT: {uniform: [-100, 100]}
  noise_nT: 0.5
  misalignment_deg: {uniform: [0.7, 1.4]}
ins:
  misalignment_deg: {uniform: [4.5, 6.5]}
  roll_noise_deg: 0.3
  pitch_noise_deg: 0.3
  yaw_noise_deg: 0.5
scalar: {enabled: true, position_nav_m: [2, 0, 0], noise_nT: 0.05}

experiments:
  # 4.1: rotations about each of the three axes in 30-degree steps, 36 poses, cesium reference.
  intrinsic:
    kind: intrinsic
    poses: {axes: [x, y, z], step_deg: 30, mounting_tilt_deg: {uniform: [0, 0.2]},
            table_angle_error_deg: {normal: [0, 0.05]}}
  # 4.2: 360-degree rotations about x, y and z in 15-degree steps, 72 poses.
  inter_sensor:
    kind: inter_sensor
    poses: {axes: [x, y, z], step_deg: 15, mounting_tilt_deg: {uniform: [0, 0.2]},
            table_angle_error_deg: {normal: [0, 0.05]}}
  # 4.3: 360-degree rotations about two axes in 10-degree steps, 72 poses (array z and x: with
  # y up the INS pitch would sit at the gimbal lock of its Euler angles).
  ins_alignment:
    kind: ins_alignment
    poses: {axes: [z, x], step_deg: 10, mounting_tilt_deg: {uniform: [0, 0.2]},
            table_angle_error_deg: {normal: [0, 0.05]}}
  # Held out: 36 random attitudes at the site, and sweeps 2.5 m above the anomaly.
  validation_random:
    kind: validation
    poses: {random: 36}
  validation_anomaly:
    kind: validation
    poses: {axes: [z, x], step_deg: 30}
    center_nav_m: [30, 0, 1.5]
seconds_between_experiments: 600

estimators:
  intrinsic: [paper_ls, ellipsoid, twostep, ml]
  inter_sensor: [paper_lm, kabsch, integrated, paper_lm_nlopt_sbplx, paper_lm_nlopt_lbfgs]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
  ins_reference_field: true
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
