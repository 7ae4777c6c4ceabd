#!/usr/bin/python3
"""The speed trial of issue 26 item 7: gyro_aided (the C++ estimator, through the Python module)
against MAGYC's NLS method (scripts/magyc_nls.py, NumPy/SciPy) on the same readings, timed in the
same run. The readings are MAGYC's simulation set-up: 6000 samples at 10 Hz, field [227, 52, 412]
mG, soft iron with upper triangle [1.10, 0.10, 0.04, 0.88, 0.02, 1.22], hard iron [20, 120, 90] mG,
gyro bias [4, -5, 2] mrad/s, magnetometer noise 10 mG and gyro noise 10 mrad/s, a wide angular
movement (each body rate three tones below 0.1 Hz, 0.5 rad/s rms). Each method runs --repetitions
times on each of --datasets data sets, alternating; CPU time per call (time.process_time), medians,
and the load average before and after. Prints one JSON object.

    PYTHONPATH=build/python scripts/speed_gyro_aided.py [--datasets 3] [--repetitions 5]
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import magyc_nls  # noqa: E402
import mgtcal  # noqa: E402

NT_PER_MG = 100.0
SOFT_IRON = np.array([[1.10, 0.10, 0.04], [0.10, 0.88, 0.02], [0.04, 0.02, 1.22]])
HARD_IRON_MG = np.array([20.0, 120.0, 90.0])
GYRO_BIAS_RAD_S = np.array([4e-3, -5e-3, 2e-3])
FIELD_MG = np.array([227.0, 52.0, 412.0])


def magyc_readings(seed, samples=6000, rate_Hz=10.0):
    """Readings m = A B + b + noise (mG) and rates omega + w + noise (rad/s) of a wide motion."""
    rng = np.random.default_rng(seed)
    t = np.arange(samples) / rate_Hz
    f = rng.uniform(0.01, 0.1, (3, 3))
    p = rng.uniform(0.0, 2.0 * np.pi, (3, 3))
    omega = 0.5 * np.sqrt(2.0 / 3.0) * np.sin(2.0 * np.pi * f[None] * t[:, None, None] + p[None]).sum(axis=2)
    # Attitude by the rotation of each interval from the rates at both ends (as the estimator's).
    steps = 0.5 * (omega[1:] + omega[:-1]) / rate_Hz + np.cross(omega[:-1], omega[1:]) / (12.0 * rate_Hz**2)
    C = [Rotation.identity()]
    for s in steps:
        C.append(C[-1] * Rotation.from_rotvec(s))
    B_body = np.array([c.inv().apply(FIELD_MG) for c in C])
    m = B_body @ SOFT_IRON.T + HARD_IRON_MG + rng.normal(0.0, 10.0, (samples, 3))
    w = omega + GYRO_BIAS_RAD_S + rng.normal(0.0, 10e-3, (samples, 3))
    return t, m, w


def gyro_aided(t, m, w):
    r = mgtcal.calibrate_intrinsic(m * NT_PER_MG, field_magnitude_nT=np.linalg.norm(FIELD_MG) * NT_PER_MG,
                                   method="gyro_aided", time_s=t, gyro_rad_s=w)
    return np.asarray(r["h_nT"]) / NT_PER_MG, np.asarray(r["gyro_bias_rad_s"]), r["status"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=int, default=3)
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    times = {"gyro_aided": [], "magyc_nls": []}
    errors = {"gyro_aided": [], "magyc_nls": []}
    for seed in range(args.datasets):
        t, m, w = magyc_readings(seed)
        for _ in range(args.repetitions):
            start = time.process_time()
            h, bias, status = gyro_aided(t, m, w)
            times["gyro_aided"].append(time.process_time() - start)
            start = time.process_time()
            h_nls, _, bias_nls, _ = magyc_nls.nls(m, w, t)
            times["magyc_nls"].append(time.process_time() - start)
        errors["gyro_aided"].append([float(np.linalg.norm(h - HARD_IRON_MG)),
                                     float(np.linalg.norm(bias - GYRO_BIAS_RAD_S)) * 1e3, status])
        errors["magyc_nls"].append([float(np.linalg.norm(h_nls - HARD_IRON_MG)),
                                    float(np.linalg.norm(bias_nls - GYRO_BIAS_RAD_S)) * 1e3])
    medians = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({
        "samples": 6000, "datasets": args.datasets, "repetitions": args.repetitions,
        "cpu_s_median": medians, "cpu_s_all": times,
        "ratio_magyc_nls_over_gyro_aided": medians["magyc_nls"] / medians["gyro_aided"],
        "hard_iron_error_mG_and_gyro_bias_error_mrad_s": errors,
        "load_average_1min": [load_before, os.getloadavg()[0]], "cpus": os.cpu_count()}, indent=1))


if __name__ == "__main__":
    main()
