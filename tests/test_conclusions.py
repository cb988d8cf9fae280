"""The study's conclusions with whether each holds beyond the packing scatter (issue 28, point 5):
dpnc.conclusions on tables whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from dpnc.conclusions import (
    NOT_MEASURED,
    RESOLVED,
    UNRESOLVED,
    conclusions_table,
    fit_quality_conclusion,
    influence_conclusions,
    recommendation_conclusions,
    study_conclusions,
    traction_conclusions,
    trend_conclusions,
)
from dpnc.intervals import recommend_with_intervals, slope_interval

RATIOS = (0.4, 0.8, 1.4)
SEEDS = (1, 2, 3)


def test_the_slope_interval_is_that_of_ordinary_least_squares():
    rng = np.random.default_rng(3)
    x = np.repeat(RATIOS, 3)
    y = 5.0 - 2.0 * x + rng.normal(0.0, 0.3, x.size)
    slope, low, high = slope_interval(x, y)
    reference = stats.linregress(x, y)
    half = stats.t.ppf(0.975, x.size - 2) * reference.stderr
    assert slope == pytest.approx(reference.slope)
    assert (low, high) == pytest.approx((reference.slope - half, reference.slope + half))


def test_a_slope_on_two_points_has_no_interval_and_one_x_value_none_at_all():
    slope, low, high = slope_interval([0.4, 1.4], [2.0, 1.0])
    assert slope == pytest.approx(-1.0) and math.isnan(low) and math.isnan(high)
    with pytest.raises(ValueError, match="not determined"):
        slope_interval([0.6, 0.6, 0.6], [1.0, 2.0, 3.0])


def test_a_covariate_is_held_apart_from_the_slope():
    rng = np.random.default_rng(5)
    x = np.tile(RATIOS, 4)
    covariate = np.repeat([0.1, 0.2, 0.3, 0.4], len(RATIOS))
    y = 1.0 * x + 10.0 * covariate + rng.normal(0.0, 0.01, x.size)
    slope, low, high = slope_interval(x, y, [covariate])
    assert low < 1.0 < high and high - low < 0.1


def _trend(slope_pa: float, noise_pa: float, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for ratio in RATIOS:
        for packing_seed in SEEDS:
            rows.append(
                {
                    "curve": f"grouser_shear_lambda{ratio:g}_seed{packing_seed}",
                    "grouser_ratio": ratio,
                    "packing_seed": packing_seed,
                    "tau_max_pa": 4000.0 + slope_pa * ratio + rng.normal(0.0, noise_pa),
                    "tau_res_pa": 900.0 + 0.2 * slope_pa * ratio + rng.normal(0.0, noise_pa),
                    "k_omega_m": 2e-4 + 1e-8 * slope_pa * ratio + rng.normal(0.0, 1e-8 * noise_pa),
                }
            )
    return pd.DataFrame(rows)


def test_a_trend_well_beyond_the_scatter_holds_and_agrees_when_it_falls_with_lambda():
    falling = trend_conclusions(_trend(-1000.0, 20.0))
    assert [c.beyond_scatter for c in falling] == [RESOLVED] * 3
    assert [c.agrees for c in falling] == [True] * 3
    rising = trend_conclusions(_trend(+1000.0, 20.0))
    assert [c.agrees for c in rising] == [False] * 3


def test_a_trend_within_the_scatter_is_not_resolved_and_neither_agrees_nor_differs():
    flat = trend_conclusions(_trend(0.0, 300.0, seed=1))
    tau_max = flat[0]
    assert tau_max.beyond_scatter == UNRESOLVED and tau_max.agrees is None
    assert "kPa from lambda 0.4 to 1.4" in tau_max.ours


def _fits(magic_r2: float, hump_r2: float) -> pd.DataFrame:
    rng = np.random.default_rng(2)
    curves = [f"grouser_shear_lambda{ratio:g}_seed{seed}" for ratio in RATIOS for seed in SEEDS]
    return pd.DataFrame(
        [
            {"curve": curve, "law": law, "r2": r2 + rng.normal(0.0, 0.01)}
            for curve in curves
            for law, r2 in (("magic_formula", magic_r2), ("wong_hump", hump_r2), ("janosi_hanamoto", 0.1))
        ]
    )


def test_the_magic_formula_fitting_better_on_every_curve_holds_beyond_the_scatter():
    better = fit_quality_conclusion(_fits(0.9, 0.5))
    assert better.beyond_scatter == RESOLVED and better.agrees is True
    worse = fit_quality_conclusion(_fits(0.5, 0.9))
    assert worse.beyond_scatter == RESOLVED and worse.agrees is False
    alike = fit_quality_conclusion(_fits(0.8, 0.8))
    assert alike.beyond_scatter == UNRESOLVED and alike.agrees is None


def _traction(error_per_lambda: float, spread: float) -> pd.DataFrame:
    rng = np.random.default_rng(4)
    rows = []
    for ratio in RATIOS:
        for seed in SEEDS:
            for slip in (0.1, 0.3):
                mean = 50e3 * (1 - 0.2 * (ratio - 0.8) ** 2) * (1 + rng.normal(0.0, spread))
                rows.append(
                    {
                        "curve": f"grouser_shear_lambda{ratio:g}_seed{seed}",
                        "grouser_ratio": ratio,
                        "packing_seed": seed,
                        "slip": slip,
                        "static_n": mean,
                        "mean_n": mean,
                        "ratio": 1.0 + error_per_lambda * ratio + rng.normal(0.0, 0.001),
                        "fluctuation": 0.05 * ratio + rng.normal(0.0, 0.001),
                    }
                )
    return pd.DataFrame(rows)


def test_fd_departing_from_fs_in_every_case_and_growing_with_lambda_holds():
    departs, grows, fluctuates = traction_conclusions(_traction(0.04, 0.01))
    assert departs.beyond_scatter == RESOLVED and departs.agrees is True
    assert grows.beyond_scatter == RESOLVED and grows.agrees is True
    assert fluctuates.beyond_scatter == RESOLVED and fluctuates.agrees is True


def test_fd_equal_to_fs_within_the_scatter_is_not_resolved():
    departs, grows, _ = traction_conclusions(_traction(0.0, 0.01))
    assert departs.beyond_scatter in (UNRESOLVED,) or departs.beyond_scatter.startswith("in part")
    assert grows.agrees is not True or grows.beyond_scatter != RESOLVED


def test_the_recommendation_holds_only_when_named():
    separated = recommend_with_intervals(_traction(0.02, 0.001), 1.0)
    peak, pick = recommendation_conclusions(separated)
    assert separated["recommended"]["grouser_ratio"] == 0.8
    assert peak.beyond_scatter == RESOLVED and peak.agrees is True
    assert pick.beyond_scatter == RESOLVED and pick.agrees is True
    overlapping = recommend_with_intervals(_traction(0.02, 0.2), 1.0)
    assert overlapping["recommended"] is None
    _, pick = recommendation_conclusions(overlapping)
    assert pick.beyond_scatter == UNRESOLVED and pick.agrees is None and "none" in pick.ours


def test_the_influence_range_from_one_packing_has_no_measured_scatter():
    traction = _traction(0.02, 0.01)
    saturation, overestimate = influence_conclusions(None, None, traction)
    assert saturation.beyond_scatter == overestimate.beyond_scatter == NOT_MEASURED
    fit = {"l_max_m": 0.02, "j_l_m": 0.002, "saturated": True}
    cases = traction[traction["packing_seed"] == 1][["grouser_ratio", "slip"]]
    large = cases.assign(influence_change=-0.2)
    saturation, overestimate = influence_conclusions(fit, large, traction)
    assert saturation.beyond_scatter == NOT_MEASURED and "a plateau seen" in saturation.ours
    assert overestimate.beyond_scatter == RESOLVED and overestimate.agrees is True
    tiny = cases.assign(influence_change=-1e-6)
    _, overestimate = influence_conclusions(fit, tiny, traction)
    assert overestimate.beyond_scatter == UNRESOLVED and overestimate.agrees is None


def test_every_topic_the_issue_names_is_in_one_table():
    traction = _traction(0.02, 0.01)
    table = conclusions_table(
        study_conclusions(
            _trend(-1000.0, 20.0),
            _fits(0.9, 0.5),
            traction,
            recommend_with_intervals(traction, 1.0),
            {"l_max_m": 0.02, "j_l_m": 0.002, "saturated": False},
            traction[traction["packing_seed"] == 1][["grouser_ratio", "slip"]].assign(influence_change=-0.1),
        )
    )
    assert set(table["topic"]) == {
        "trend with lambda",
        "fit quality",
        "Fd / Fs",
        "recommendation",
        "influence range",
    }
    assert table["paper"].str.len().min() > 0 and table["ours"].str.len().min() > 0
    allowed = {RESOLVED, UNRESOLVED, NOT_MEASURED}
    assert all(value in allowed or value.startswith("in part: ") for value in table["beyond_scatter"])
