"""Confidence intervals for the report's RMSEs, efficiencies and paired comparisons.

Two methods, and the report says which one each number carries:
- bootstrap over trials (percentile interval of BOOTSTRAP_RESAMPLES resamples of the trials, with a
  fixed seed so that a report is reproducible), from the per-trial values of trials.csv (`mgtcal run
  --per-trial`). A pooled RMSE (over sensors and axes) resamples whole trials, keeping the pooled
  values of one trial together; a paired comparison of A and B resamples the trials both passed.
- chi-squared, from summary.csv alone: n * RMSE^2 / rms^2 is chi-squared with n degrees of freedom
  when the errors are normal with zero mean. A pooled RMSE is given n degrees of freedom, as if its
  components were fully correlated: wider than the truth when they are independent, never narrower.
  It cannot give a paired comparison (that needs the trials' values).
"""
import math
from statistics import NormalDist

import numpy as np

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20260
# A metric is heavy-tailed (its RMSE a poor summary, its interval unreliable) when one trial holds
# more than this share of the sum of squares: for n normal errors the largest holds about
# 2 ln(n) / n of it (12 % of 100, 1.4 % of 1000), so a half is far outside what normal errors give.
HEAVY_TAIL_SHARE = 0.5


def chi2_quantile(p, dof):
    """Wilson-Hilferty's approximation of the chi-squared quantile (Debian has no scipy here): at the
    2.5 % and 97.5 % points within 0.8 % of the exact one for dof = 10 and 0.01 % for dof >= 100,
    finer than an interval's ends are read."""
    z = NormalDist().inv_cdf(p)
    a = 2.0 / (9.0 * dof)
    return dof * (1.0 - a + z * math.sqrt(a)) ** 3


def chi2_rmse_interval(rmse, n):
    """(low, high) of the RMS error from an RMSE of n trials, normal errors assumed."""
    if not (n >= 2 and math.isfinite(rmse)):
        return (math.nan, math.nan)
    tail = (1.0 - CONFIDENCE) / 2.0
    return (rmse * math.sqrt(n / chi2_quantile(1.0 - tail, n)), rmse * math.sqrt(n / chi2_quantile(tail, n)))


def _resampled_means(squares):
    """BOOTSTRAP_RESAMPLES means of resamples (with replacement) of `squares`, one per resample."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    n = len(squares)
    picks = rng.integers(0, n, size=(BOOTSTRAP_RESAMPLES, n))
    return squares[picks].mean(axis=1)


def _percentiles(values):
    tail = 100.0 * (1.0 - CONFIDENCE) / 2.0
    lo, hi = np.percentile(values, [tail, 100.0 - tail])
    return float(lo), float(hi)


def bootstrap_rmse_interval(squares):
    """(rmse, low, high) from each passed trial's mean squared error (pooled over the rows)."""
    squares = np.asarray(squares, dtype=float)
    if len(squares) < 2:
        return (math.nan, math.nan, math.nan)
    lo, hi = _percentiles(np.sqrt(_resampled_means(squares)))
    return (float(math.sqrt(squares.mean())), lo, hi)


def bootstrap_ratio_interval(squares_a, squares_b):
    """(RMSE_A / RMSE_B, low, high) over the same trials (both arrays in the same trial order)."""
    a = np.asarray(squares_a, dtype=float)
    b = np.asarray(squares_b, dtype=float)
    if len(a) < 2 or b.mean() <= 0:
        return (math.nan, math.nan, math.nan)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    picks = rng.integers(0, len(a), size=(BOOTSTRAP_RESAMPLES, len(a)))
    denominators = b[picks].mean(axis=1)
    ratios = np.sqrt(a[picks].mean(axis=1) / np.where(denominators > 0, denominators, np.nan))
    lo, hi = _percentiles(ratios[np.isfinite(ratios)])
    return (float(math.sqrt(a.mean() / b.mean())), lo, hi)


def largest_share(squares):
    """The share of the sum of squares that the largest trial holds (HEAVY_TAIL_SHARE)."""
    squares = np.asarray(squares, dtype=float)
    total = squares.sum()
    return float(squares.max() / total) if len(squares) and total > 0 else math.nan


def _heavy_in_summary(rows):
    """A row whose RMSE exceeds both of its 5 % and 95 % quantiles' magnitudes: normal errors (signed
    or as magnitudes) cannot do that, a few huge trials can."""
    return any(math.isfinite(r["rmse"]) and r["rmse"] > max(abs(r["p05"]), abs(r["p95"])) for r in rows if r["n"] > 0)


class Intervals:
    """The RMSEs, efficiencies and paired ratios of one run with their intervals: bootstrap when the
    run has its trials' values, else chi-squared (no paired ratios)."""

    def __init__(self, run):
        self.run = run
        self.bootstrap = run.has_trials()
        self._cache = {}  # the report and its figures ask for the same intervals: resample once

    def _cached(self, key, compute):
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    def method(self):
        pct = f"{100 * CONFIDENCE:g} %"
        if self.bootstrap:
            return (f"Intervals are {pct} bootstrap percentile intervals over trials ({BOOTSTRAP_RESAMPLES} resamples "
                    "of the trials, from `trials.csv`); a paired comparison \"A against B\" is the ratio of A's RMSE "
                    "to B's over the trials both passed, resampled together.")
        return (f"Intervals are {pct} chi-squared intervals from `summary.csv` (normal errors assumed; a pooled RMSE "
                "gets n degrees of freedom, which is wide when its components are independent). The run holds no "
                "per-trial values, so there are no paired comparisons: run with `--per-trial` (or pass "
                "`--trials-csv`) for bootstrap intervals and paired ratios.")

    def rmse(self, stage, estimator, metrics, data, point=None, sensor=None):
        """{rmse, lo, hi, bound, eff, eff_lo, eff_hi, failure_rate, n, heavy}, or None."""
        key = ("rmse", stage, estimator, tuple(metrics), data, point, sensor)
        return self._cached(key, lambda: self._rmse(stage, estimator, metrics, data, point, sensor))

    def _rmse(self, stage, estimator, metrics, data, point, sensor):
        pooled = self.run.pooled(stage, estimator, metrics, data, point, sensor)
        if not pooled or pooled["n"] == 0:
            return None
        rows = self.run.select(stage, estimator, metrics, data, sensor, point)
        heavy = _heavy_in_summary(rows)
        if self.bootstrap:
            squares = list(self.run.trial_squares(stage, estimator, metrics, data, point, sensor).values())
            value, lo, hi = bootstrap_rmse_interval(squares)
            heavy = heavy or largest_share(squares) > HEAVY_TAIL_SHARE
        else:
            value = pooled["rmse"]
            lo, hi = chi2_rmse_interval(value, pooled["n"])
        bound = pooled["bound"]
        usable = math.isfinite(bound) and bound > 0
        return {"rmse": value, "lo": lo, "hi": hi, "bound": bound,
                "eff": value / bound if usable else math.nan, "eff_lo": lo / bound if usable else math.nan,
                "eff_hi": hi / bound if usable else math.nan, "failure_rate": pooled["failure_rate"],
                "n": pooled["n"], "heavy": heavy}

    def ratio(self, stage, a, b, metrics, data, point=None, sensor=None):
        """(RMSE_A / RMSE_B, low, high) over the trials both passed, or None without trials' values."""
        if not self.bootstrap:
            return None
        key = ("ratio", stage, a, b, tuple(metrics), data, point, sensor)
        return self._cached(key, lambda: self._ratio(stage, a, b, metrics, data, point, sensor))

    def _ratio(self, stage, a, b, metrics, data, point, sensor):
        sa = self.run.trial_squares(stage, a, metrics, data, point, sensor)
        sb = self.run.trial_squares(stage, b, metrics, data, point, sensor)
        both = [t for t in sa if t in sb]
        if len(both) < 2:
            return None
        return bootstrap_ratio_interval([sa[t] for t in both], [sb[t] for t in both])
