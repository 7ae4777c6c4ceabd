"""The report's statistics (scripts/mgtcal_stats.py) and its reading of a sweep's design
(mgtcal_results.Layout): intervals that cover at their stated rate, paired ratios that are exact
where the answer is known, and factors found from the labels."""
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import mgtcal_stats as stats  # noqa: E402
from mgtcal_results import Layout  # noqa: E402

# Chi-squared quantiles from a table (Abramowitz and Stegun 26.8): (p, dof, quantile).
TABLE = [(0.025, 10, 3.24697), (0.975, 10, 20.4832), (0.025, 100, 74.2219), (0.975, 100, 129.561)]


@pytest.mark.parametrize("p,dof,exact", TABLE)
def test_chi2_quantile_matches_the_table(p, dof, exact):
    tolerance = 0.008 if dof < 100 else 1e-4  # the approximation's stated accuracy
    assert stats.chi2_quantile(p, dof) == pytest.approx(exact, rel=tolerance)


def test_chi2_interval_covers_the_true_rms_at_its_level():
    rng = np.random.default_rng(1)
    sigma, n, repeats = 2.5, 50, 4000
    rmse = np.sqrt((rng.normal(0.0, sigma, size=(repeats, n)) ** 2).mean(axis=1))
    covered = np.mean([lo <= sigma <= hi for lo, hi in (stats.chi2_rmse_interval(r, n) for r in rmse)])
    # 4000 repeats: the coverage's own sd is sqrt(0.95 * 0.05 / 4000) = 0.0034; allow 3 of them.
    assert covered == pytest.approx(stats.CONFIDENCE, abs=3 * math.sqrt(0.95 * 0.05 / repeats))


def test_bootstrap_interval_holds_the_rmse_and_narrows_with_trials():
    rng = np.random.default_rng(2)
    few = rng.normal(0.0, 1.0, 50) ** 2
    many = rng.normal(0.0, 1.0, 5000) ** 2
    r, lo, hi = stats.bootstrap_rmse_interval(few)
    assert lo < r < hi
    r2, lo2, hi2 = stats.bootstrap_rmse_interval(many)
    assert lo2 < 1.0 < hi2
    assert (hi2 - lo2) < (hi - lo) / 5  # 100 times the trials: a tenth of the width, within sampling


def test_paired_ratio_is_exact_when_one_error_is_a_multiple_of_the_other():
    squares = np.random.default_rng(3).exponential(1.0, 200)
    assert stats.bootstrap_ratio_interval(4.0 * squares, squares) == pytest.approx((2.0, 2.0, 2.0))
    assert stats.bootstrap_ratio_interval(squares, squares) == pytest.approx((1.0, 1.0, 1.0))


def test_paired_ratio_tells_apart_what_unpaired_intervals_cannot():
    """Two estimators sharing most of their error (the same trials' noise): their RMSEs' own intervals
    overlap, the paired ratio's interval excludes 1."""
    rng = np.random.default_rng(4)
    common = rng.normal(0.0, 1.0, 100)
    a = (1.05 * common) ** 2
    b = (common + rng.normal(0.0, 0.01, 100)) ** 2
    _, lo_a, hi_a = stats.bootstrap_rmse_interval(a)
    _, lo_b, hi_b = stats.bootstrap_rmse_interval(b)
    assert lo_a < hi_b and lo_b < hi_a
    ratio, lo, hi = stats.bootstrap_ratio_interval(a, b)
    assert lo > 1.0 and ratio == pytest.approx(1.05, abs=0.01)


def test_largest_share_flags_one_trial_holding_the_sum_of_squares():
    normal = np.random.default_rng(5).normal(0.0, 1.0, 200) ** 2
    assert stats.largest_share(normal) < stats.HEAVY_TAIL_SHARE
    tailed = np.append(normal, 1e6)
    assert stats.largest_share(tailed) > stats.HEAVY_TAIL_SHARE


class FakeRun:
    def __init__(self, axes, labels):
        self.axes = axes
        self.points = list(range(len(labels)))
        self.labels = dict(enumerate(labels))


def test_layout_merges_axes_that_move_together_and_keeps_crossed_ones_apart():
    # A zip of two experiments' steps (one setting) and a crossed, incomplete second factor.
    run = FakeRun(["a.step", "b.step", "noise"],
                  [("10", "10", "0.1"), ("20", "20", "0.1"), ("10", "10", "2"), ("20", "20", "2"), ("10", "10", "5")])
    layout = Layout(run)
    assert layout.names == ["{a,b}.step", "noise"]
    assert layout.levels(0) == ["10", "20"] and layout.levels(1) == ["0.1", "2", "5"]
    assert layout.point_at(("20", "2")) == 3
    assert layout.point_at(("20", "5")) is None  # not run: the figure leaves a gap
    assert layout.x() == ([10.0, 20.0], ["10", "20"], False)


def test_layout_of_a_grid_of_three_axes_has_small_multiples():
    labels = [(a, b, c) for a in ("1", "2") for b in ("x", "y") for c in ("p", "q", "r")]
    layout = Layout(FakeRun(["A", "B", "C"], labels))
    assert layout.names == ["A", "B", "C"]
    # Keys of one setting that differ in more than one part stay whole.
    zipped = FakeRun(["x.a.p", "y.b.p"], [("1", "1"), ("2", "2")])
    assert Layout(zipped).names == ["x.a.p + y.b.p"]
    assert layout.multiples() == [("p",), ("q",), ("r",)]
