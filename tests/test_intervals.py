"""The per-lambda intervals over packing seeds and the recommendation that names a lambda only
where its interval separates from the others' (issue 28, points 1-2)."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from dpnc.intervals import per_lambda_intervals, recommend_with_intervals, seeds_to_separate, t_interval


def test_the_t_interval_of_three_seeds():
    mean, low, high = t_interval([1.0, 2.0, 3.0])
    half = stats.t.ppf(0.975, 2) * 1.0 / math.sqrt(3)  # std 1 over 3 seeds
    assert (mean, low, high) == pytest.approx((2.0, 2.0 - half, 2.0 + half))
    assert half == pytest.approx(2.484, abs=1e-3)


def test_one_seed_has_no_interval_and_a_non_finite_value_is_refused():
    mean, low, high = t_interval([5.0])
    assert mean == 5.0 and math.isnan(low) and math.isnan(high)
    with pytest.raises(ValueError, match="finite"):
        t_interval([1.0, math.nan])


def test_seeds_to_separate_is_the_first_count_whose_intervals_part():
    needed = seeds_to_separate(10.0, 1.0, 12.0, 1.0)
    assert needed == 7  # t(0.975, 6) 2 / sqrt(7) = 1.85 < 2 < t(0.975, 5) 2 / sqrt(6) = 2.10

    def half(seeds):
        return stats.t.ppf(0.975, seeds - 1) * 2.0 / math.sqrt(seeds)

    assert half(needed) < 2.0 <= half(needed - 1)
    assert seeds_to_separate(10.0, 1.0, 10.0, 1.0) is None  # equal means never part
    assert seeds_to_separate(10.0, math.nan, 12.0, 1.0) is None  # one seed: scatter unknown


def traction(means: dict[float, list[float]], fluctuation: float = 0.05) -> pd.DataFrame:
    """A traction table: per lambda one mean traction per seed, at two slips."""
    rows = []
    for ratio, per_seed in means.items():
        for seed, value in enumerate(per_seed, start=1):
            for slip, scale in ((0.1, 0.9), (0.2, 1.1)):  # slip mean = value
                rows.append(
                    {
                        "curve": f"c{ratio}_{seed}",
                        "grouser_ratio": ratio,
                        "packing_seed": seed,
                        "slip": slip,
                        "mean_n": value * scale,
                        "fluctuation": fluctuation,
                    }
                )
    return pd.DataFrame(rows)


def test_a_lambda_whose_interval_separates_is_recommended():
    table = traction({0.4: [100.0, 101.0, 99.0], 0.8: [120.0, 121.0, 119.0], 1.2: [110.0, 111.0, 109.0]})
    result = recommend_with_intervals(table, 0.1)
    assert result["recommended"]["grouser_ratio"] == 0.8
    assert result["indistinguishable"] == []
    assert result["seeds"] == [1, 2, 3]
    best = result["recommended"]
    assert best["mean_traction_n"] == pytest.approx(120.0)
    assert best["mean_traction_low_n"] < 120.0 < best["mean_traction_high_n"]


def test_overlapping_lambdas_are_named_alike_with_the_seeds_that_would_separate_them():
    table = traction({0.4: [100.0, 110.0, 90.0], 0.8: [104.0, 114.0, 94.0]})
    result = recommend_with_intervals(table, 0.1)
    assert result["recommended"] is None
    assert result["best"]["grouser_ratio"] == 0.8
    (alike,) = result["indistinguishable"]
    assert alike["grouser_ratio"] == 0.4
    assert alike["seeds_to_separate"] == seeds_to_separate(104.0, 10.0, 100.0, 10.0)
    assert "cannot be told apart from lambda 0.4 over 3 seed(s)" in result["verdict"]
    assert f"about {alike['seeds_to_separate']} seeds per lambda" in result["verdict"]


def test_with_one_seed_no_lambda_is_named():
    result = recommend_with_intervals(traction({0.4: [100.0], 0.8: [150.0]}), 0.1)
    assert result["recommended"] is None and result["best"]["grouser_ratio"] == 0.8
    assert "scatter of one seed is unknown" in result["verdict"]


def test_the_fluctuation_limit_excludes_a_lambda():
    table = traction({0.4: [100.0, 101.0, 99.0]}, fluctuation=0.05)
    table = pd.concat([table, traction({0.8: [150.0, 151.0, 149.0]}, fluctuation=0.3)], ignore_index=True)
    result = recommend_with_intervals(table, 0.1)
    assert result["recommended"]["grouser_ratio"] == 0.4  # alone among those within the limit
    assert [candidate["meets_limit"] for candidate in result["candidates"]] == [True, False]
    assert recommend_with_intervals(traction({0.8: [1.0, 2.0]}, 0.3), 0.1)["verdict"].startswith(
        "no lambda meets"
    )
    with pytest.raises(ValueError, match="packing_seed"):
        recommend_with_intervals(table.drop(columns="packing_seed"), 0.1)


def test_per_lambda_intervals_per_lambda_and_slip():
    table = traction({0.4: [100.0, 102.0], 0.8: [120.0, 124.0]})
    intervals = per_lambda_intervals(table, ["mean_n"], by=("grouser_ratio", "slip"))
    assert len(intervals) == 4 and set(intervals["seeds"]) == {2}
    row = intervals[(intervals["grouser_ratio"] == 0.8) & (intervals["slip"] == 0.2)].iloc[0]
    assert row["mean_n_mean"] == pytest.approx(1.1 * 122.0)
    assert row["mean_n_std"] == pytest.approx(np.std([1.1 * 120.0, 1.1 * 124.0], ddof=1))
    assert row["mean_n_low"] < row["mean_n_mean"] < row["mean_n_high"]
