#!/usr/bin/python3
"""Figure of one sensor's stage-1 calibration: what people look at to judge it.

Usage: scripts/plot_calibration.py CALIBRATION INPUT --out FIG.png

CALIBRATION: the JSON that `mgtcal calibrate INPUT --out CALIBRATION` wrote for a plain table of
one sensor's readings; INPUT: that table (read by the same rules: '#' comments, an optional
header row, comma, semicolon, tab or space separators, the columns the calibration names).
Draws the raw readings with the fitted ellipsoid and the calibrated readings with the sphere of
the field magnitude in 3-D, the magnitude before and after per sample against the field, and the
histogram of the total-field residual |B| - F after calibration. Rows rejected as outliers are
marked. A failed calibration is drawn too, titled with its status: its estimate is what it is.
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def cells_of(line, separator):
    if separator == " ":
        return line.split()
    return [c.strip() for c in line.split(separator)]


def read_table(path, positions):
    """Rows (file line, x, y, z) by the rules of app/plain_csv.hpp."""
    rows, separator, header_done = [], None, False
    with open(path) as f:
        for number, raw in enumerate(f, start=1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            if separator is None:
                separator = next((c for c in ",;\t" if c in line), " ")
            cells = cells_of(line, separator)
            try:
                values = [float(c) for c in cells]
            except ValueError:
                if header_done or rows:
                    sys.exit(f"{path}:{number}: not a row of numbers: {line!r}")
                header_done = True
                continue
            rows.append((number, *(values[p - 1] for p in positions)))
    return np.array(rows)


def ellipsoid_surface(Q, h, F, n=40):
    """Points b with |Q (b - h)| = F: b = h + Q^-1 F u over the unit sphere."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi, n // 2))
    sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1) * F
    points = sphere @ np.linalg.inv(Q).T + h
    return points[..., 0], points[..., 1], points[..., 2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("calibration")
    parser.add_argument("input")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    with open(args.calibration) as f:
        cal = json.load(f)
    sensor = cal["sensors"][0]
    if sensor["Q"] is None:
        sys.exit(f"{args.calibration}: the calibration has no estimate to draw "
                 f"({cal['stages']['intrinsic']['sensors'][0]['reason']})")
    stage = cal["stages"]["intrinsic"]["sensors"][0]
    if "coverage" not in stage:
        sys.exit(f"{args.calibration}: a {cal['stages']['intrinsic']['estimator']} calibration has no sphere to draw")
    # "field_magnitude" in the calibrated unit ("unit"), "field_magnitude_nT" before units were carried.
    Q, h = np.array(sensor["Q"]), np.array(sensor["h"])
    F = cal.get("field_magnitude", cal.get("field_magnitude_nT"))
    unit = cal.get("unit", {"calibrated": "nT"})
    before_scale = unit.get("scale_nT_per_count", 1.0)  # counts against a model's nT: "before" in nT
    table = read_table(args.input, cal["input"]["columns"]["positions"])
    lines, raw = table[:, 0].astype(int), table[:, 1:]
    calibrated = (raw - h) @ Q.T
    rejected = np.isin(lines, [r["line"] for r in stage["rejected"]["rows"]])
    before, after = before_scale * np.linalg.norm(raw, axis=1), np.linalg.norm(calibrated, axis=1)

    fig = plt.figure(figsize=(13, 9))
    title = (f"{cal['stages']['intrinsic']['estimator']}: {stage['status']}, "
             f"{100 * stage['coverage']['fraction']:.0f} % of directions covered, "
             f"rms |B| - F {stage['before']['rms_residual']:.4g} -> {stage['after']['rms_residual']:.4g}")
    fig.suptitle(title)
    for k, (points, label, surface) in enumerate([
            (raw, "raw readings and the fitted ellipsoid", ellipsoid_surface(Q, h, F)),
            (calibrated, "calibrated readings and the sphere |B| = F", ellipsoid_surface(np.eye(3), 0 * h, F))]):
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        ax.plot_wireframe(*surface, color="0.7", linewidth=0.4)
        ax.scatter(*points[~rejected].T, s=6, color="C0", depthshade=False)
        if rejected.any():
            ax.scatter(*points[rejected].T, s=20, color="C3", marker="x", label="rejected")
            ax.legend(loc="upper left")
        ax.set_title(label)
        ax.set_box_aspect((1, 1, 1))
        span = np.abs(points - points.mean(axis=0)).max()
        for axis, centre in zip("xyz", points.mean(axis=0)):
            getattr(ax, f"set_{axis}lim")(centre - span, centre + span)
    ax = fig.add_subplot(2, 2, 3)
    ax.plot(before, ".", ms=3, label="|raw|")
    ax.plot(after, ".", ms=3, label="|calibrated|")
    ax.axhline(F, color="k", linewidth=0.8, label="F")
    ax.set_xlabel("sample")
    ax.set_ylabel(f"magnitude ({unit['calibrated']})")
    ax.set_title("magnitude per sample, before and after")
    ax.legend()
    ax = fig.add_subplot(2, 2, 4)
    ax.hist(after[~rejected] - F, bins=40, color="C1", label="kept")
    if rejected.any():
        ax.hist(after[rejected] - F, bins=40, color="C3", label="rejected")
    ax.set_xlabel(f"|B| - F after calibration ({unit['calibrated']})")
    ax.set_ylabel("samples")
    ax.set_title("total-field residual")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=80)


if __name__ == "__main__":
    main()
