"""Conclusions with their packing scatter (issue 28): every lambda of the grouser sweep runs on
several packing seeds' beds, so each figure per lambda is a sample over seeds.

* :func:`t_interval` is the mean over seeds with its Student-t confidence interval (with 3 seeds
  a bootstrap has only 10 distinct resamples; the t interval is the honest one for so few).
* :func:`per_lambda_intervals` applies it per lambda (and slip) to the columns of a table.
* :func:`recommend_with_intervals` names a lambda only where its interval of the mean traction
  separates from every other qualifying lambda's, and otherwise says which lambdas cannot be
  told apart and how many seeds, at the scatter measured, would separate them
  (:func:`seeds_to_separate`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

CONFIDENCE = 0.95
"""The two-sided confidence of every interval over seeds."""
MOST_SEEDS = 1000
"""The most seeds :func:`seeds_to_separate` considers (beyond: the lambdas are alike)."""


def t_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """Mean of ``values`` (one per seed) and its two-sided Student-t interval ``(mean, low,
    high)``; with one value the interval is unknown (NaN bounds)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f"an interval needs finite values, got {values.tolist()}")
    mean = float(values.mean())
    if values.size < 2:
        return mean, math.nan, math.nan
    half = _half_width(float(values.std(ddof=1)), values.size, confidence)
    return mean, mean - half, mean + half


def slope_interval(
    x: Sequence[float],
    y: Sequence[float],
    covariates: Sequence[Sequence[float]] = (),
    confidence: float = CONFIDENCE,
) -> tuple[float, float, float]:
    """Least-squares slope of ``y`` on ``x`` (with an intercept and any ``covariates``, each a
    column as long as ``x``) and its two-sided Student-t interval ``(slope, low, high)`` from the
    residual scatter; NaN bounds where the points leave no degree of freedom."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    design = np.column_stack([np.ones_like(x), x, *(np.asarray(c, dtype=float) for c in covariates)])
    if x.size != y.size or design.shape[0] != x.size:
        raise ValueError(f"x, y and the covariates need one value per point, got {x.size} and {y.size}")
    if not (np.all(np.isfinite(design)) and np.all(np.isfinite(y))):
        raise ValueError("a slope needs finite values")
    coefficients, _, rank, _ = np.linalg.lstsq(design, y, rcond=None)
    if rank < design.shape[1]:
        raise ValueError(f"the slope is not determined: x takes {np.unique(x).size} distinct values")
    slope = float(coefficients[1])
    freedom = x.size - design.shape[1]
    if freedom < 1:
        return slope, math.nan, math.nan
    residual = y - design @ coefficients
    variance = float(residual @ residual) / freedom
    standard_error = math.sqrt(variance * float(np.linalg.inv(design.T @ design)[1, 1]))
    half = _t_quantile(confidence, freedom) * standard_error
    return slope, slope - half, slope + half


def _t_quantile(confidence: float, freedom: int) -> float:
    """The Student-t quantile of a two-sided ``confidence`` interval with ``freedom`` degrees."""
    return float(stats.t.ppf(0.5 + confidence / 2, freedom))


def _half_width(std: float, seeds: int, confidence: float) -> float:
    return _t_quantile(confidence, seeds - 1) * std / math.sqrt(seeds)


def per_lambda_intervals(
    table: pd.DataFrame,
    columns: Sequence[str],
    by: Sequence[str] = ("grouser_ratio",),
    confidence: float = CONFIDENCE,
) -> pd.DataFrame:
    """One row per group of ``by`` (lambda, or lambda and slip): ``seeds``, and for each of
    ``columns`` its ``_mean``, ``_std`` (over seeds, ddof 1; NaN with one seed), ``_low`` and
    ``_high`` (:func:`t_interval`)."""
    rows = []
    for key, group in table.groupby(list(by), sort=True):
        key = key if isinstance(key, tuple) else (key,)
        row = dict(zip(by, key))
        row["seeds"] = len(group)
        for column in columns:
            values = group[column].to_numpy(dtype=float)
            mean, low, high = t_interval(values, confidence)
            row[f"{column}_mean"] = mean
            row[f"{column}_std"] = float(values.std(ddof=1)) if values.size > 1 else math.nan
            row[f"{column}_low"], row[f"{column}_high"] = low, high
        rows.append(row)
    return pd.DataFrame(rows)


def seeds_to_separate(
    mean_a: float, std_a: float, mean_b: float, std_b: float, confidence: float = CONFIDENCE
) -> int | None:
    """The fewest seeds per lambda at which the two t intervals (at these means and seed
    scatters) no longer overlap; None where no number up to :data:`MOST_SEEDS` does (equal
    means, or a scatter unknown from one seed)."""
    gap = abs(mean_a - mean_b)
    spread = std_a + std_b
    if not (math.isfinite(gap) and math.isfinite(spread)) or gap == 0:
        return None
    if spread == 0:
        return 2
    for seeds in range(2, MOST_SEEDS + 1):
        if _half_width(spread, seeds, confidence) < gap:
            return seeds
    return None


def recommend_with_intervals(
    table: pd.DataFrame, fluctuation_limit: float, confidence: float = CONFIDENCE
) -> dict:
    """The grouser ratio to recommend, with the packing scatter.

    ``table``: :func:`dpnc.traction.traction_table` rows with a ``packing_seed`` column (one
    row per lambda, seed and slip). Per lambda and seed the score is the mean traction over the
    slips (``mean_n``) and the fluctuation the largest over the slips; a lambda qualifies where
    the mean over seeds of that fluctuation is within ``fluctuation_limit``. The lambda with the
    largest mean score is recommended only where its interval separates from every other
    qualifying lambda's; otherwise ``recommended`` is None and ``indistinguishable`` lists the
    lambdas whose interval overlaps the best one's, each with ``seeds_to_separate``.
    """
    if not fluctuation_limit > 0:
        raise ValueError(f"fluctuation_limit must be > 0 (dimensionless), got {fluctuation_limit!r}")
    missing = {"grouser_ratio", "packing_seed", "slip", "mean_n", "fluctuation"} - set(table.columns)
    if missing:
        raise ValueError(f"the traction table lacks {', '.join(sorted(missing))}")
    per_seed = table.groupby(["grouser_ratio", "packing_seed"], as_index=False).agg(
        mean_traction_n=("mean_n", "mean"), max_fluctuation=("fluctuation", "max")
    )
    lambdas = per_lambda_intervals(per_seed, ["mean_traction_n", "max_fluctuation"], confidence=confidence)
    lambdas["meets_limit"] = lambdas["max_fluctuation_mean"] <= fluctuation_limit
    candidates = [
        {
            "grouser_ratio": float(row.grouser_ratio),
            "seeds": int(row.seeds),
            "mean_traction_n": float(row.mean_traction_n_mean),
            "mean_traction_std_n": float(row.mean_traction_n_std),
            "mean_traction_low_n": float(row.mean_traction_n_low),
            "mean_traction_high_n": float(row.mean_traction_n_high),
            "max_fluctuation": float(row.max_fluctuation_mean),
            "meets_limit": bool(row.meets_limit),
        }
        for row in lambdas.itertuples()
    ]
    qualifying = [candidate for candidate in candidates if candidate["meets_limit"]]
    result = {
        "criterion": (
            "largest mean dynamic traction (period mean, averaged over the slips, then over the "
            "packing seeds) among the lambdas whose fluctuation (max - min) / mean, largest over "
            "the slips and averaged over the seeds, does not exceed the limit; named only where "
            f"its {100 * confidence:g} % interval over the seeds separates from every other "
            "qualifying lambda's"
        ),
        "confidence": confidence,
        "fluctuation_limit": fluctuation_limit,
        "slips": sorted(float(slip) for slip in table["slip"].unique()),
        "seeds": sorted(int(seed) for seed in table["packing_seed"].unique()),
        "candidates": candidates,
        "best": None,
        "recommended": None,
        "indistinguishable": [],
        "verdict": "no lambda meets the fluctuation limit",
    }
    if not qualifying:
        return result
    best = max(qualifying, key=lambda candidate: candidate["mean_traction_n"])
    result["best"] = best
    others = [candidate for candidate in qualifying if candidate is not best]
    overlapping = [
        candidate
        for candidate in others
        if not candidate["mean_traction_high_n"] < best["mean_traction_low_n"]  # NaN: overlap
    ]
    for candidate in overlapping:
        result["indistinguishable"].append(
            {
                "grouser_ratio": candidate["grouser_ratio"],
                "mean_traction_n": candidate["mean_traction_n"],
                "seeds_to_separate": seeds_to_separate(
                    best["mean_traction_n"],
                    best["mean_traction_std_n"],
                    candidate["mean_traction_n"],
                    candidate["mean_traction_std_n"],
                    confidence,
                ),
            }
        )
    if not overlapping:
        result["recommended"] = best
        result["verdict"] = (
            f"lambda {best['grouser_ratio']:g}: its interval separates from every other qualifying "
            f"lambda's over {best['seeds']} seeds"
        )
    else:
        alike = ", ".join(f"{item['grouser_ratio']:g}" for item in result["indistinguishable"])
        needed = [item["seeds_to_separate"] for item in result["indistinguishable"]]
        known = [count for count in needed if count is not None]
        how_many = (
            f"about {max(known)} seeds per lambda would separate them at the scatter measured"
            if known and len(known) == len(needed)
            else "the scatter of one seed is unknown, or the means are equal: more seeds are needed to tell"
        )
        result["verdict"] = (
            f"no lambda is named: the best mean, lambda {best['grouser_ratio']:g}, cannot be told "
            f"apart from lambda {alike} over {best['seeds']} seed(s) at this fidelity; {how_many}"
        )
    return result
