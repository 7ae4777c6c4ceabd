# MAGYC's simulation set-up (Rodriguez-Martinez and Troni, IEEE JOE 2025) on the paper's array
# (issue 26 item 4): the intrinsic experiment is a hand-held tumble of 600 s sampled at 10 Hz
# (6000 samples), calibrated from the readings and the gyro rates alone (gyro_aided, and the
# offsets-only baseline gyro_offsets) beside the scalar-referenced stage-1 methods (ml, ellipsoid).
#
# - Fluxgates as MAGYC's magnetometer: noise 10 mG (1000 nT) per axis; soft iron of its size
#   (scale errors within +-0.2, non-orthogonality within +-5 deg: its upper triangle [1.10, 0.10, 0.04, 0.88,
#   0.02, 1.22] has scales 0.88 to 1.22 and 2 to 6 degrees off the axes) and hard iron of its size
#   (uniform within +-12000 nT: its [20, 120, 90] mG).
# - Gyro: bias of MAGYC's size (sd 850 deg/h, 4.1 mrad/s: its [4, -5, 2] mrad/s) and white noise of
#   10 mrad/s per sample at 10 Hz (10.9 deg/sqrt(h)); the INS at the fluxgates' 10 Hz.
# - Field: MAGYC's m0 = [227, 52, 412] mG in magnitude (47,300 nT), no drift, no anomaly near.
# - The sweep: wide, mid and low angular movement as the tumble's rms rate (30, 10 and 3 deg/s;
#   MAGYC's WAM, MAM, LAM differ in how much of the sphere the field directions cover).
# Scored by the suite's stage-1 metrics (offset error, scale and angle errors against the truth,
# |B| on held-out data); the other stages are the paper's static ones at this noise.
name: gyro_aided
description: MAGYC's simulation set-up (6000 samples at 10 Hz, 10 mG, 10 mrad/s) on the paper's array, wide, mid and low motion
trials: 100
seed: 2026

field:
  B_nav_nT: [5200, 22700, -41200]
  drift_nT_per_h: [0, 0, 0]
  diurnal_amplitude_nT: [0, 0, 0]
anomalies: []
fluxgates:
  noise_nT: 1000
  scale_error: {uniform: [-0.2, 0.2]}
  non_orthogonality_deg: {uniform: [-5, 5]}
  offset_nT: {uniform: [-12000, 12000]}
ins:
  rate_Hz: 10
  gyro:
    bias_deg_per_h: {normal: [0, 850]}
    noise_deg_per_sqrt_h: 10.9

experiments:
  intrinsic:
    motion: {kind: tumble, rms_rate_deg_per_s: 30, bandwidth_Hz: 0.1, duration_s: 600, sample_rate_Hz: 10}
  inter_sensor:
  ins_alignment:
  validation_random:

estimators:
  intrinsic: [gyro_aided, gyro_offsets, ml, ellipsoid]
  inter_sensor: [kabsch]
  ins: [wahba]
pipelines:
  - {label: gyro_aided, intrinsic: gyro_aided, inter_sensor: kabsch, ins: wahba}
  - {label: ml, intrinsic: ml, inter_sensor: kabsch, ins: wahba}

sweep:
  axes:
    - key: experiments.intrinsic.motion.rms_rate_deg_per_s
      values: [30, 10, 3]
      labels: [wide, mid, low]
