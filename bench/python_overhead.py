"""Per-call overhead of mgtcal.calibrate_intrinsic (Python -> C++ -> Python) against the C++
solve time the estimator itself reports (SolveSummary wall_time_s, timed inside estimate()), and
against one `mgtcal calibrate` subprocess on a plain CSV (what Python users did before the module).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py --exe build/app/mgtcal

Prints medians over the repetitions and the machine's load (os.getloadavg, as `uptime` shows it).
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import mgtcal

METHODS = ("paper_ls", "ml")


def in_process(raw_nT, F, method, repetitions):
    calls, solves = [], []
    for _ in range(repetitions):
        start = time.perf_counter()
        result = mgtcal.calibrate_intrinsic(raw_nT, field_magnitude_nT=F, method=method)
        calls.append(time.perf_counter() - start)
        solves.append(result["wall_time_s"])
    overheads = [c - s for c, s in zip(calls, solves)]
    return statistics.median(calls), statistics.median(solves), statistics.median(overheads)


def subprocess_call(exe, csv, F, method, repetitions):
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        subprocess.run([exe, "calibrate", csv, "--intrinsic", method, "--field-magnitude", repr(F)], check=True,
                       capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--exe", help="the mgtcal program, to time a subprocess call too")
    parser.add_argument("--repetitions", type=int, default=200)
    args = parser.parse_args()
    e = next(x for x in mgtcal.simulate().experiments if x["kind"] == "intrinsic")
    raw_36, F = e["raw_nT"][:, 0, :], float(np.mean(e["scalar_nT"]))
    print("load average (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    print("| method | samples | call (us) | C++ solve (us) | overhead (us) | overhead / solve | subprocess (ms) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for samples in (len(raw_36), 100 * len(raw_36)):
            raw_nT = np.tile(raw_36, (samples // len(raw_36), 1))
            csv = os.path.join(folder, "readings.csv")
            np.savetxt(csv, raw_nT, fmt="%.17g", delimiter=",")
            for method in METHODS:
                in_process(raw_nT, F, method, 10)  # warm-up (caches, the allocator)
                call, solve, overhead = in_process(raw_nT, F, method, args.repetitions)
                sub = subprocess_call(args.exe, csv, F, method, 20) * 1e3 if args.exe else float("nan")
                print(f"| {method} | {samples} | {call * 1e6:.1f} | {solve * 1e6:.1f} | {overhead * 1e6:.1f} | "
                      f"{overhead / solve:.2f} | {sub:.1f} |")
    print("load average (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
