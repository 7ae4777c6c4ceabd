"""Two Python threads solving at once (the GIL is released inside the solves) give the answers
one thread gives, bit for bit: the estimators are pure functions."""
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import mgtcal


def solve_all(trial, readings):
    raw_nT, F = readings
    many = np.tile(raw_nT, (20, 1))  # a longer solve, so that the threads overlap
    return [mgtcal.calibrate_intrinsic(many, field_magnitude_nT=F, method=m) for m in ("ml", "paper_ls", "twostep")] + \
           [mgtcal.calibrate(trial, intrinsic="ml", inter_sensor="paper_lm", ins="wahba")]


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a if k != "wall_time_s")
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b, equal_nan=True)
    return a == b or (a != a and b != b)  # NaN (a condition number without a design matrix) equals NaN


def test_two_threads_solve_as_one(trial, readings):
    alone = solve_all(trial, readings)
    with ThreadPoolExecutor(max_workers=2) as pool:
        together = list(pool.map(lambda _: solve_all(trial, readings), range(4)))
    assert all(same(alone, answer) for answer in together)


def test_two_threads_simulate_as_one():
    alone = mgtcal.simulate(seed=3).experiments
    with ThreadPoolExecutor(max_workers=2) as pool:
        together = list(pool.map(lambda _: mgtcal.simulate(seed=3).experiments, range(2)))
    assert all(same(alone, answer) for answer in together)
