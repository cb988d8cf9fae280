"""The study's conclusions, each with whether it holds beyond the packing scatter (issue 28,
point 5), beside the paper's (Song et al. 2023, sections 4.1-4.3).

Each :class:`Conclusion` is one claim of the paper tested on this study's tables:

* the trend with lambda (Fig. 7): the slope of tau_max, tau_res and K_omega against lambda,
  fitted to every lambda's curve on every packing seed (:func:`dpnc.intervals.slope_interval`);
* the fit quality (Fig. 9): the Magic Formula's R^2 less Wong's hump law's, paired by curve;
* Fd / Fs (Fig. 12): where the period mean of the dynamic traction departs from the static one,
  and the slope of ``|Fd / Fs - 1|`` and of the fluctuation against lambda (slip a covariate);
* the mean traction against lambda and the recommendation (section 4.3, from
  :func:`dpnc.intervals.recommend_with_intervals`);
* the influence range (Fig. 15-16): whether ``l(j)`` saturates, and whether the traction it
  removes exceeds the packing scatter of the traction.

``beyond_scatter`` says whether our estimate is resolved: its 95 % interval excludes no effect
(``"yes"``), includes it (``"no"``), does so for some cases only (``"in part: k of n"``), or the
scatter is not measured (one packing: ``"not measured"``). ``agrees`` says whether a resolved
estimate says what the paper says (None where ours is not resolved: it cannot agree or differ).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from dpnc.intervals import CONFIDENCE, per_lambda_intervals, slope_interval, t_interval

__all__ = ["Conclusion", "study_conclusions", "conclusions_table"]

RESOLVED, UNRESOLVED, NOT_MEASURED = "yes", "no", "not measured"

# The paper's claims (Song et al. 2023) as they are tested here.
TREND_QUANTITIES = (
    ("tau_max_pa", "tau_max", 1e-3, "kPa"),
    ("tau_res_pa", "tau_res", 1e-3, "kPa"),
    ("k_omega_m", "K_omega", 1e3, "mm"),
)
PAPER_RECOMMENDED_LAMBDA = (0.6, 0.8)


@dataclass(frozen=True)
class Conclusion:
    """One claim of the paper, the paper's figure, ours with its interval, and the verdict."""

    topic: str
    claim: str
    paper: str
    ours: str
    beyond_scatter: str  # RESOLVED, UNRESOLVED, "in part: k of n" or NOT_MEASURED
    agrees: bool | None  # None: ours is not resolved, so it neither agrees nor differs
    note: str


def _resolved(low: float, high: float, no_effect: float = 0.0) -> str:
    if math.isnan(low) or math.isnan(high):
        return NOT_MEASURED
    return RESOLVED if (low > no_effect or high < no_effect) else UNRESOLVED


def _in_part(beyond: int, cases: int) -> str:
    if cases == 0:
        return NOT_MEASURED
    if beyond == cases:
        return RESOLVED
    return UNRESOLVED if beyond == 0 else f"in part: {beyond} of {cases}"


def _sign_agrees(verdict: str, value: float, paper_sign: int) -> bool | None:
    return None if verdict != RESOLVED else bool(np.sign(value) == paper_sign)


def _seeds_of(table: pd.DataFrame) -> pd.DataFrame:
    """A per-curve table with a packing seed (tables made before seeds had one bed)."""
    if "packing_seed" in table.columns and table["packing_seed"].notna().all():
        return table
    return table.assign(packing_seed=1)


def _span(values: pd.Series) -> tuple[float, float]:
    return float(values.min()), float(values.max())


def trend_conclusions(trend: pd.DataFrame, confidence: float = CONFIDENCE) -> list[Conclusion]:
    """Fig. 7: 'with the decrease in lambda, tau_max, tau_res and K_omega exhibit an increasing
    trend'. Ours: the least-squares slope against lambda over every curve (each lambda on each
    seed's bed), given as the change from the smallest lambda to the largest."""
    trend = _seeds_of(trend)
    low_ratio, high_ratio = _span(trend["grouser_ratio"])
    conclusions = []
    for column, name, scale, unit in TREND_QUANTITIES:
        if trend["grouser_ratio"].nunique() < 2:
            verdict, ours, slope = NOT_MEASURED, "one lambda", math.nan
        else:
            slope, low, high = slope_interval(trend["grouser_ratio"], trend[column], confidence=confidence)
            verdict = _resolved(low, high)
            width = high_ratio - low_ratio
            interval = (
                "" if math.isnan(low) else f" ({low * width * scale:+.3g} to {high * width * scale:+.3g})"
            )
            ours = (
                f"{slope * width * scale:+.3g} {unit} from lambda {low_ratio:g} to {high_ratio:g}{interval}"
            )
        conclusions.append(
            Conclusion(
                topic="trend with lambda",
                claim=f"{name} rises as lambda falls",
                paper="rises as lambda falls (Fig. 7, lambda 1.4 to 0.4)",
                ours=ours,
                beyond_scatter=verdict,
                agrees=_sign_agrees(verdict, slope, -1),
                note=(
                    f"Least-squares slope over {len(trend)} curves ({trend['packing_seed'].nunique()} "
                    f"packing seeds), {100 * confidence:g} % interval from the residual scatter."
                ),
            )
        )
    return conclusions


def fit_quality_conclusion(grouser_fits: pd.DataFrame, confidence: float = CONFIDENCE) -> Conclusion:
    """Fig. 9: the Magic Formula fits the track-shear curves better than Wong's hump law (R 0.92
    and 0.90 against 0.52 and 0.27 at lambda 1.2 and 0.4). Ours: R^2 of the Magic Formula less
    that of the hump law, paired by curve, over every curve."""
    r2 = grouser_fits.pivot_table(index="curve", columns="law", values="r2", aggfunc="first")
    pairs = (
        r2[["magic_formula", "wong_hump"]].dropna() if {"magic_formula", "wong_hump"} <= set(r2) else r2[[]]
    )
    if pairs.empty:
        verdict, ours, mean = NOT_MEASURED, "no curve with both fits", math.nan
    else:
        difference = pairs["magic_formula"] - pairs["wong_hump"]
        mean, low, high = t_interval(difference.to_numpy(), confidence)
        verdict = _resolved(low, high)
        interval = "" if math.isnan(low) else f" ({low:+.3f} to {high:+.3f})"
        ours = (
            f"R^2 {pairs['magic_formula'].mean():.3f} against {pairs['wong_hump'].mean():.3f}: "
            f"difference {mean:+.3f}{interval}"
        )
    return Conclusion(
        topic="fit quality",
        claim="the Magic Formula (eq. 8) fits the track-shear curves better than Wong's hump law (eq. 7)",
        paper="R 0.92 / 0.90 against 0.52 / 0.27 at lambda 1.2 / 0.4 (Fig. 9)",
        ours=ours,
        beyond_scatter=verdict,
        agrees=_sign_agrees(verdict, mean, +1),
        note=f"Paired by curve over {len(pairs)} curves (every lambda and seed), Student-t interval.",
    )


def traction_conclusions(traction: pd.DataFrame, confidence: float = CONFIDENCE) -> list[Conclusion]:
    """Fig. 12-13: Fd departs from Fs by 0.7-5.6 % over lambda 1.4-0.4, the more the larger
    lambda; the larger lambda, the stronger the fluctuation. Ours: per lambda and slip, the
    interval of Fd / Fs over seeds against 1; the slopes of |Fd / Fs - 1| and of the fluctuation
    against lambda over every seed's row, the slip a covariate."""
    traction = _seeds_of(traction).assign(error=lambda frame: (frame["ratio"] - 1.0).abs())
    per_case = per_lambda_intervals(traction, ["ratio"], by=("grouser_ratio", "slip"), confidence=confidence)
    measured = per_case.dropna(subset=["ratio_low"])
    departing = int(((measured["ratio_low"] > 1.0) | (measured["ratio_high"] < 1.0)).sum())
    gap_low, gap_high = _span(traction["error"])
    conclusions = [
        Conclusion(
            topic="Fd / Fs",
            claim="the dynamic traction's period mean departs from the static traction",
            paper="|Fd / Fs - 1| 0.7 % to 5.6 % over lambda 1.4 to 0.4 (Fig. 12)",
            ours=f"|Fd / Fs - 1| {100 * gap_low:.2g} % to {100 * gap_high:.2g} %",
            beyond_scatter=_in_part(departing, len(measured)),
            agrees=None if not departing else True,
            note=(
                f"Fd / Fs's {100 * confidence:g} % interval over seeds excludes 1 for {departing} of "
                f"{len(measured)} lambda-slip cases with more than one seed."
            ),
        )
    ]
    slip_covariate = [traction["slip"]] if traction["slip"].nunique() > 1 else []
    for column, claim, paper in (
        ("error", "|Fd / Fs - 1| grows with lambda", "grows with lambda (section 4.2)"),
        (
            "fluctuation",
            "the fluctuation (max - min) / mean grows with lambda",
            "the larger lambda, the stronger the fluctuation (section 4.2)",
        ),
    ):
        if traction["grouser_ratio"].nunique() < 2:
            verdict, ours, slope = NOT_MEASURED, "one lambda", math.nan
        else:
            slope, low, high = slope_interval(
                traction["grouser_ratio"], traction[column], slip_covariate, confidence
            )
            verdict = _resolved(low, high)
            interval = "" if math.isnan(low) else f" ({100 * low:+.3g} to {100 * high:+.3g})"
            ours = f"{100 * slope:+.3g} percentage points per unit lambda{interval}"
        conclusions.append(
            Conclusion(
                topic="Fd / Fs",
                claim=claim,
                paper=paper,
                ours=ours,
                beyond_scatter=verdict,
                agrees=_sign_agrees(verdict, slope, +1),
                note="Least-squares slope over every lambda, seed and slip, the slip a covariate.",
            )
        )
    return conclusions


def recommendation_conclusions(recommendation: Mapping[str, Any]) -> list[Conclusion]:
    """Section 4.2-4.3: the mean traction rises, then falls, with lambda, and lambda 0.6-0.8 is
    recommended. Ours: the candidates' intervals of the mean traction over seeds, and
    ``recommendation.json``'s verdict."""
    candidates = sorted(recommendation["candidates"], key=lambda candidate: candidate["grouser_ratio"])
    best = max(candidates, key=lambda candidate: candidate["mean_traction_n"]) if candidates else None
    if best is None or len(candidates) < 3:
        peak_verdict, peak_agrees = NOT_MEASURED, None
        peak_ours = "fewer than three lambdas"
    else:
        ends = [candidates[0], candidates[-1]]
        interior = best not in ends
        separated = [
            end["mean_traction_high_n"] < best["mean_traction_low_n"] for end in ends if end is not best
        ]
        if math.isnan(best["mean_traction_low_n"]):
            peak_verdict = NOT_MEASURED
        else:
            peak_verdict = _in_part(sum(separated), len(separated))
        peak_agrees = None if peak_verdict != RESOLVED else interior
        peak_ours = (
            f"largest at lambda {best['grouser_ratio']:g} ({best['mean_traction_n'] / 1e3:.3g} kN)"
            + ("" if interior else ", an end of the range")
        )
    chosen = recommendation.get("recommended")
    low, high = PAPER_RECOMMENDED_LAMBDA
    if chosen is None:
        pick_verdict, pick_agrees = UNRESOLVED if candidates else NOT_MEASURED, None
        pick_ours = f"none: {recommendation['verdict']}"
    else:
        pick_verdict = RESOLVED
        pick_agrees = low - 1e-9 <= chosen["grouser_ratio"] <= high + 1e-9
        pick_ours = f"lambda {chosen['grouser_ratio']:g}"
    seeds = len(recommendation.get("seeds", []))
    return [
        Conclusion(
            topic="recommendation",
            claim="the mean traction rises, then falls, as lambda grows",
            paper="rises first, then falls (section 4.2)",
            ours=peak_ours,
            beyond_scatter=peak_verdict,
            agrees=peak_agrees,
            note=(
                f"The largest mean traction's {100 * recommendation['confidence']:g} % interval over "
                f"{seeds} seeds against those of the smallest and the largest lambda."
            ),
        ),
        Conclusion(
            topic="recommendation",
            claim=f"lambda {low:g} to {high:g} gives the best traction performance",
            paper=f"{low:g} to {high:g} (section 4.3)",
            ours=pick_ours,
            beyond_scatter=pick_verdict,
            agrees=pick_agrees,
            note="recommendation.json: named only where its interval separates from the others'.",
        ),
    ]


def influence_conclusions(
    influence_fit: Mapping[str, Any] | None,
    influence_traction: pd.DataFrame | None,
    traction: pd.DataFrame,
    confidence: float = CONFIDENCE,
) -> list[Conclusion]:
    """Section 4.3, Fig. 15-16: the influence range grows with j and then saturates; without it
    eq. 3-4 overestimate the traction. Ours: the saturation fit of l(j) (one packing: its scatter
    is not measured) and the traction the influence range removes, per lambda and slip, against
    the half width of the mean traction's interval over seeds there."""
    saturation_claim = {
        "topic": "influence range",
        "claim": "l(j) grows with j, then saturates",
        "paper": "grows, then no longer changes significantly (Fig. 15)",
    }
    overestimate_claim = {
        "topic": "influence range",
        "claim": "without the influence range, eq. 4 overestimates the traction",
        "paper": "overestimates (section 4.3)",
    }
    if influence_fit is None:
        ours, note = "not run", "The influence-range scene has not run."
    else:
        ours = (
            f"l_max {1e3 * influence_fit['l_max_m']:.3g} mm, "
            f"j_l {1e3 * influence_fit['j_l_m']:.3g} mm (model scale), "
            + ("a plateau seen" if influence_fit["saturated"] else "no plateau within the measured shear")
        )
        note = "One packing: the scatter of l(j) over packings is not measured."
    saturation = Conclusion(
        **saturation_claim, ours=ours, beyond_scatter=NOT_MEASURED, agrees=None, note=note
    )
    if influence_traction is None:
        not_run = "The influence-range traction has not run."
        return [
            saturation,
            Conclusion(
                **overestimate_claim, ours="not run", beyond_scatter=NOT_MEASURED, agrees=None, note=not_run
            ),
        ]
    spread = per_lambda_intervals(
        _seeds_of(traction), ["mean_n"], by=("grouser_ratio", "slip"), confidence=confidence
    ).dropna(subset=["mean_n_low"])
    spread = spread.assign(
        relative_half_width=(spread["mean_n_high"] - spread["mean_n_low"]) / (2.0 * spread["mean_n_mean"])
    )
    merged = influence_traction.merge(
        spread[["grouser_ratio", "slip", "relative_half_width"]], on=["grouser_ratio", "slip"]
    )
    merged = merged[merged["slip"] > 0]
    beyond = int((merged["influence_change"].abs() > merged["relative_half_width"]).sum())
    change_low, change_high = _span(influence_traction["influence_change"])
    verdict = _in_part(beyond, len(merged))
    return [
        saturation,
        Conclusion(
            **overestimate_claim,
            ours=(
                f"the influence range changes the mean traction by {100 * change_low:+.3g} % "
                f"to {100 * change_high:+.3g} %"
            ),
            beyond_scatter=verdict,
            agrees=None if verdict == NOT_MEASURED or beyond == 0 else bool(change_high < 0),
            note=(
                f"The change exceeds the half width of the mean traction's {100 * confidence:g} % "
                f"interval over seeds in {beyond} of {len(merged)} lambda-slip cases (slip > 0); "
                "l(j) from one packing, the laws of the first seed."
            ),
        ),
    ]


def study_conclusions(
    trend: pd.DataFrame,
    grouser_fits: pd.DataFrame,
    traction: pd.DataFrame,
    recommendation: Mapping[str, Any],
    influence_fit: Mapping[str, Any] | None = None,
    influence_traction: pd.DataFrame | None = None,
) -> list[Conclusion]:
    """Every conclusion of the study, in the paper's order (sections 4.1-4.3)."""
    return [
        *trend_conclusions(trend),
        fit_quality_conclusion(grouser_fits),
        *traction_conclusions(traction),
        *recommendation_conclusions(recommendation),
        *influence_conclusions(influence_fit, influence_traction, traction),
    ]


def conclusions_table(conclusions: list[Conclusion]) -> pd.DataFrame:
    """The conclusions as a table (one row each, the :class:`Conclusion` fields as columns)."""
    return pd.DataFrame([asdict(conclusion) for conclusion in conclusions])
