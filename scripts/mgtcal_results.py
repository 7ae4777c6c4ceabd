"""Reading mgtcal output folders (summary.csv, failures.csv, manifest.json, trials.csv).

Shared by plot_results.py and results_readme.py. Only the standard library: the figures use
matplotlib, the tables need nothing else.
"""
import csv
import json
import math
import os

# Columns of summary.csv after the sweep-axis columns (see experiment/outputs.hpp).
STAT_COLUMNS = ["trials", "n", "failure_rate", "mean", "sd", "rmse", "median", "p05", "p95",
                "quantile_error", "bound_sd", "efficiency"]
REFERENCES = ("uncalibrated", "truth")


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


class Run:
    """One output folder: its rows, sweep axes and manifest."""

    def __init__(self, folder, trials_file=None):
        self.folder = folder
        self.trials_file = trials_file
        with open(os.path.join(folder, "manifest.json")) as f:
            self.manifest = json.load(f)
        with open(os.path.join(folder, "summary.csv"), newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            stage_column = header.index("stage")
            self.axes = header[1:stage_column]
            self.rows = []
            for cells in reader:
                row = dict(zip(header, cells))
                row["point"] = int(row["point"])
                row["sensor"] = int(row["sensor"])
                row["labels"] = tuple(cells[1:stage_column])
                for c in STAT_COLUMNS:
                    row[c] = number(row[c])
                self.rows.append(row)
        self.failures = []
        path = os.path.join(folder, "failures.csv")
        if os.path.exists(path):
            with open(path, newline="") as f:
                for row in csv.DictReader(f):
                    row["point"] = int(row["point"])
                    row["count"] = int(row["count"])
                    self.failures.append(row)
        self.points = sorted({r["point"] for r in self.rows})
        self.labels = {r["point"]: r["labels"] for r in self.rows}

    @property
    def name(self):
        return self.manifest["scenario"]["name"]

    @property
    def description(self):
        return self.manifest["scenario"].get("description", "")

    def trials_csv(self):
        """The per-trial rows: `trials_file` when set (the same run written elsewhere), else the folder's."""
        if self.trials_file:
            return self.trials_file
        path = os.path.join(self.folder, "trials.csv")
        return path if os.path.exists(path) else None

    def select(self, stage=None, estimator=None, metric=None, data=None, sensor=None, point=None):
        out = []
        for r in self.rows:
            if stage is not None and r["stage"] != stage:
                continue
            if estimator is not None and r["estimator"] != estimator:
                continue
            if metric is not None and (r["metric"] not in metric if isinstance(metric, (list, tuple)) else r["metric"] != metric):
                continue
            if data is not None and r["data"] != data:
                continue
            if sensor is not None and r["sensor"] != sensor:
                continue
            if point is not None and r["point"] != point:
                continue
            out.append(r)
        return out

    def estimators(self, stage, references=True):
        seen = []
        for r in self.rows:
            if r["stage"] == stage and r["estimator"] not in seen:
                if references or r["estimator"] not in REFERENCES:
                    seen.append(r["estimator"])
        return seen

    def data_names(self, stage, metric):
        """Experiments a stage's metric is computed on, the stage's own first."""
        seen = []
        for r in self.rows:
            if r["stage"] == stage and r["metric"] == metric and r["data"] not in seen:
                seen.append(r["data"])
        return seen

    def pooled(self, stage, estimator, metrics, data, point=None, sensor=None):
        """RMS over the matching rows of their RMSE and bound, mean of means, max failure rate."""
        rows = self.select(stage, estimator, metrics, data, sensor, point)
        if not rows:
            return None
        rmse = math.sqrt(sum(r["rmse"] ** 2 for r in rows) / len(rows))
        bounds = [r["bound_sd"] for r in rows]
        bound = math.sqrt(sum(b * b for b in bounds) / len(bounds)) if all(math.isfinite(b) for b in bounds) else math.nan
        return {
            "rmse": rmse,
            "bound": bound,
            "efficiency": rmse / bound if math.isfinite(bound) and bound > 0 else math.nan,
            "mean": sum(r["mean"] for r in rows) / len(rows),
            "failure_rate": max(r["failure_rate"] for r in rows),
            "n": min(r["n"] for r in rows),
        }


# A run localises a dipole where the exact calibration's median position error is below this at
# some sweep point: elsewhere (a target tens of metres away) the figure is noise, not a result.
LOCALISABLE_M = 1.0


def localisation_data(run):
    """The validation experiment on which the run localises a dipole, or None (see LOCALISABLE_M)."""
    for data in run.data_names("pipeline", "target_error_rms_m"):
        rows = run.select("pipeline", "truth", "target_error_rms_m", data)
        if any(r["median"] < LOCALISABLE_M for r in rows):
            return data
    return None


def xyz(stem, unit, axes="xyz"):
    return [f"{stem}_{a}_{unit}" for a in axes]


OFFSETS = xyz("offset_error", "nT")
SCALES = xyz("scale_error", "ppm")
ANGLES = ["alpha_error_arcsec", "beta_error_arcsec", "gamma_error_arcsec"]
RMSD = xyz("rmsd", "nT")
COMMON_SD = xyz("common_sd", "nT", "enu")


def fmt(x, digits=1):
    if x is None or not math.isfinite(x):
        return "-"
    if abs(x) >= 1000:
        return f"{x:,.0f}"
    return f"{x:.{digits}f}"
