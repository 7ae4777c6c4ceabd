"""The GIL is released inside the solves, and two Python threads solving at once give the answers
one thread gives, bit for bit: the estimators are pure functions."""
import sys
import threading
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


def test_a_solve_lets_other_threads_run(readings):
    """With Python's thread switching off (a switch interval of an hour), a thread that holds the
    GIL keeps it until it blocks or C++ releases it. The solving thread signals, then solves; the
    main thread wakes as soon as the GIL is free: inside the solve if the binding released it,
    after the solve otherwise."""
    raw_nT, F = readings
    many = np.tile(raw_nT, (2000, 1))  # 72000 samples: a solve of tens of milliseconds
    started, finished = threading.Event(), threading.Event()

    def solve():
        started.set()
        mgtcal.calibrate_intrinsic(many, field_magnitude_nT=F, method="ml")
        finished.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(3600)
    try:
        worker = threading.Thread(target=solve)
        worker.start()
        started.wait()
        solving_meanwhile = not finished.is_set()
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert solving_meanwhile
