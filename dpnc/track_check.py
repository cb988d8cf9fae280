"""DEM check of the dynamic traction model (paper eq. 4 against a track of entering grousers).

The track-check scene (templates/track_check.py.j2) slides a segment of ``n`` shoes over a
bonded-soil bed at slip speed ``i v_T``; every grouser period ``T = b / v_T`` the rear shoe
leaves and a new one enters at the front with ``j = 0``. Its series is the horizontal force of
the soil on the shoes, the traction, against the grouser phase ``u = v_T t``. This module reads
that series, takes its steady part (the periods after every initial shoe has left), and sets it
beside eq. 4 (:func:`dpnc.traction.dynamic_traction`) computed from the same lambda's fitted
track-shear law at the model's contact: length ``L = n b``, width the disc thickness.

Per case it reports period, mean, ``(max - min) / mean`` and ``Fd / Fs`` for the DEM and for the
model (with and without the shear influence range), and the Coulomb limit ``A c + W tan(phi)``
of the contact. SI units throughout: m, s, N, Pa.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from dpnc.curves import (
    SummaryKey,
    positive_key,
    read_numeric_csv,
    read_summary,
    summary_curve_rows,
    whole_number_key,
)
from dpnc.fitting import law_params_from_row
from dpnc.io import atomic_output, write_json
from dpnc.laws import get_law
from dpnc.traction import ShearLaw, coulomb_shear_strength, dynamic_traction, dynamic_traction_at

__all__ = [
    "TrackSeries",
    "SERIES_COLUMNS",
    "read_track_series",
    "peak_intervals",
    "steady_cycles",
    "mean_cycle_at_rows",
    "phase_locking",
    "dem_statistics",
    "model_statistics",
    "law_for_ratio",
    "compare_case",
    "track_check_table",
    "model_series",
    "join_track_check_jobs",
]

# A maximum of the traction counts as a cycle's peak when it stands out of the series by at
# least this fraction of the series' range (find_peaks' prominence): smaller bumps are the
# discs' noise, not the entry of a grouser.
PEAK_PROMINENCE = 0.25
# The traction is periodic with the grouser period when its steady periods are alike at the
# same phase more often than at random relative phases: the p-value of :func:`phase_locking`
# below this.  Shuffles of the test (fixed seed: the verdict is reproducible).
PERIODICITY_SIGNIFICANCE = 0.05
PHASE_LOCKING_SHUFFLES = 4000


@dataclass(frozen=True)
class TrackSeries:
    """One track-check run: its traction series and the geometry it ran with (SI)."""

    name: str
    ratio: float  # lambda = h / b
    slip: float  # i
    spacing: float  # b, m
    pitches_in_contact: int  # n; L = n b
    width: float  # m, the disc thickness (plane strain)
    normal_stress: float  # Pa on L x width
    track_speed: float  # v_T, m/s
    grouser_height: float  # h, m
    frame: pd.DataFrame  # the scene's rows; column "unrolled_phase_m" added

    @property
    def contact_length(self) -> float:
        return self.pitches_in_contact * self.spacing

    @property
    def steady(self) -> pd.DataFrame:
        """The rows after every initial shoe has left the contact."""
        return self.frame[self.frame["steady"] > 0.5]


SERIES_COLUMNS = ("period", "steady", "phase_m", "traction_n")
"""The series columns the check reads (the scene writes more: templates/track_check.py.j2)."""
# the summary keys the check needs, each with its physical range
SUMMARY_RANGES = {
    "grouser_spacing_m": positive_key("> 0 m"),
    "grouser_ratio": positive_key("> 0"),
    "slip": SummaryKey(lambda value: 0 <= value <= 1, "a slip in [0, 1]"),
    "pitches_in_contact": whole_number_key(1),
    "width_m": positive_key("> 0 m"),
    "normal_stress_pa": positive_key("> 0 Pa"),
    "track_speed_m_s": SummaryKey(lambda value: value >= 0, ">= 0 m/s"),
    "grouser_height_m": positive_key("> 0 m"),
}
SUMMARY_KEYS = tuple(SUMMARY_RANGES)


def read_track_series(curve_path: os.PathLike | str, summary_path: os.PathLike | str) -> TrackSeries:
    """A track-check series and its summary (the scene's series.csv and summary.json).

    The series is checked as every scene CSV (:func:`dpnc.curves.read_numeric_csv`: numbers,
    finite, inside each column's physical range) with the :data:`SERIES_COLUMNS`, its rows in
    increasing ``period`` then ``phase_m`` and, when the summary has ``curve_rows``, as many
    rows; a bad file raises ValueError naming the file, the row and the column, a summary
    without a key of :data:`SUMMARY_KEYS` or with a value that is not a finite number one naming
    the summary and the key.
    """
    cells, _ = read_numeric_csv(
        curve_path,
        SERIES_COLUMNS,
        order=("period", "phase_m"),
        expected_rows=summary_curve_rows(curve_path, summary_path),
    )
    frame = pd.read_csv(io.StringIO(cells.text))
    summary = read_summary(summary_path, SUMMARY_RANGES)
    spacing = float(summary["grouser_spacing_m"])
    frame["unrolled_phase_m"] = frame["period"] * spacing + frame["phase_m"]
    if frame["steady"].sum() < 2:
        raise ValueError(f"{curve_path} has fewer than two steady rows: run more steady_periods")
    return TrackSeries(
        name=os.path.splitext(os.path.basename(str(curve_path)))[0],
        ratio=float(summary["grouser_ratio"]),
        slip=float(summary["slip"]),
        spacing=spacing,
        pitches_in_contact=int(summary["pitches_in_contact"]),
        width=float(summary["width_m"]),
        normal_stress=float(summary["normal_stress_pa"]),
        track_speed=float(summary["track_speed_m_s"]),
        grouser_height=float(summary["grouser_height_m"]),
        frame=frame,
    )


def peak_intervals(phase: np.ndarray, force: np.ndarray, spacing: float) -> np.ndarray:
    """Phase intervals (m) between the successive cycle peaks of ``force``.

    A peak is a local maximum at least ``spacing / 2`` of phase from the next one and standing
    out by :data:`PEAK_PROMINENCE` of the range of ``force``; a series with fewer than two such
    peaks gives no interval (it is not periodic on the scale of a pitch).
    """
    phase, force = np.asarray(phase, dtype=float), np.asarray(force, dtype=float)
    if phase.size < 3 or not np.all(np.isfinite(force)):
        return np.array([])
    sample = float(np.median(np.diff(phase)))
    if not sample > 0:
        raise ValueError("phases must increase")
    force_range = float(force.max() - force.min())
    if force_range == 0:
        return np.array([])
    peaks, _ = find_peaks(
        force, distance=max(1, int(0.5 * spacing / sample)), prominence=PEAK_PROMINENCE * force_range
    )
    return np.diff(phase[peaks])


def steady_cycles(series: TrackSeries) -> np.ndarray:
    """The steady traction as one row per period (N), each row the records of that period in
    phase order, cut to the shortest period's length."""
    periods = [
        group.sort_values("phase_m")["traction_n"].to_numpy() for _, group in series.steady.groupby("period")
    ]
    length = min((cycle.size for cycle in periods), default=0)
    return np.array([cycle[:length] for cycle in periods])


def mean_cycle_at_rows(series: TrackSeries) -> pd.Series:
    """The mean cycle (:func:`steady_cycles` averaged period by period) at each steady row of the
    series, indexed as :attr:`TrackSeries.steady`: the value a row's record has in every period.
    Rows past the shortest period's length, which the mean cycle does not cover, are NaN."""
    steady = series.steady.sort_values(["period", "phase_m"])
    record = steady.groupby("period").cumcount().to_numpy()
    cycle = steady_cycles(series).mean(axis=0)
    values = np.full(record.size, np.nan)
    covered = record < cycle.size
    values[covered] = cycle[record[covered]]
    return pd.Series(values, index=steady.index).reindex(series.steady.index)


def phase_locking(
    cycles: np.ndarray, shuffles: int = PHASE_LOCKING_SHUFFLES, seed: int = 0
) -> tuple[np.ndarray, float]:
    """The mean cycle over the periods (N per phase) and the p-value of its being periodic.

    The statistic is the variance of the mean cycle: periods that repeat one another add up at
    each phase and keep their shape in the mean; periods that do not, average out.  Its null
    distribution comes from shifting each period circularly by a random phase (which keeps the
    noise's own correlation from one record to the next, so a smooth noise does not pass for a
    cycle); the p-value is the share of shuffles whose statistic reaches the measured one.  NaN
    with fewer than two periods."""
    cycles = np.asarray(cycles, dtype=float)
    if cycles.ndim != 2 or cycles.shape[0] < 2 or cycles.shape[1] < 2:
        mean = cycles.mean(axis=0) if cycles.ndim == 2 and cycles.size else np.array([])
        return mean, math.nan
    mean = cycles.mean(axis=0)
    measured = float(np.var(mean))
    generator = np.random.default_rng(seed)
    periods, length = cycles.shape
    columns = np.arange(length)
    reached = 0
    for _ in range(shuffles):
        shifts = generator.integers(0, length, size=periods)
        shifted = cycles[np.arange(periods)[:, None], (columns[None, :] + shifts[:, None]) % length]
        reached += float(np.var(shifted.mean(axis=0))) >= measured
    return mean, (reached + 1) / (shuffles + 1)


def dem_statistics(series: TrackSeries, cohesion: float, friction_angle: float) -> dict[str, float]:
    """Steady-cycle statistics of the DEM traction (N), its period and the Coulomb limit.

    ``period_m`` is the mean phase interval between cycle peaks (:func:`peak_intervals`; NaN
    with fewer than two peaks), ``period_scatter_m`` their standard deviation, never less than
    the phase between two rows (the resolution). ``coulomb_limit_n`` is ``A c + W tan(phi)``
    of the model's contact ``A = L x width`` under the scene's normal stress.
    ``dem_front_load_share`` is the front shoe's mean normal force over the mean of all the
    shoes' (1: the even share eq. 4 assumes; NaN for a series without normal forces).
    ``dem_cycle_*`` describe the mean cycle (the steady periods averaged phase by phase: the
    periodic part of the traction, without the record-to-record noise), and
    ``dem_periodicity_p`` is the p-value of its being periodic (:func:`phase_locking`) over
    the ``dem_steady_periods`` steady periods recorded.
    """
    steady = series.steady
    phase = steady["unrolled_phase_m"].to_numpy()
    force = steady["traction_n"].to_numpy()
    intervals = peak_intervals(phase, force, series.spacing)
    resolution = float(np.median(np.diff(phase))) if phase.size > 1 else math.nan
    mean = float(force.mean())
    per_period = steady.groupby("period")["traction_n"].mean()
    area = series.contact_length * series.width
    normal_columns = [f"grouser_{slot + 1}_normal_n" for slot in range(series.pitches_in_contact)]
    front_share = math.nan
    if all(column in steady for column in normal_columns):
        shoe_mean = float(steady[normal_columns].to_numpy().mean())
        front_share = float(steady[normal_columns[0]].mean()) / shoe_mean if shoe_mean else math.nan
    limit = area * coulomb_shear_strength(cohesion, friction_angle, series.normal_stress)
    cycle, periodicity_p = phase_locking(steady_cycles(series))
    return {
        "dem_mean_n": mean,
        "dem_min_n": float(force.min()),
        "dem_max_n": float(force.max()),
        "dem_fluctuation": float((force.max() - force.min()) / mean) if mean else math.nan,
        "dem_period_mean_scatter_n": float(per_period.std(ddof=1)) if len(per_period) > 1 else 0.0,
        "dem_period_m": float(intervals.mean()) if intervals.size else math.nan,
        "dem_period_scatter_m": max(float(intervals.std()) if intervals.size else 0.0, resolution),
        "dem_peaks": int(intervals.size + 1) if intervals.size else 0,
        "dem_whole_max_n": float(series.frame["traction_n"].max()),
        "coulomb_limit_n": limit,
        "dem_front_load_share": front_share,
        "dem_cycle_min_n": float(cycle.min()) if cycle.size else math.nan,
        "dem_cycle_max_n": float(cycle.max()) if cycle.size else math.nan,
        "dem_periodicity_p": periodicity_p,
        "dem_steady_periods": int(len(per_period)),
    }


def model_statistics(
    law: ShearLaw,
    series: TrackSeries,
    phases: int = 256,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, float]:
    """Eq. 4 at the model's contact (``L = n b``, width the disc thickness) and slip, N."""
    result = dynamic_traction(
        law, series.slip, series.contact_length, series.width, series.spacing, phases, influence_length
    )
    return {
        "model_mean_n": float(result.mean),
        "model_min_n": float(result.min),
        "model_max_n": float(result.max),
        "model_fluctuation": float(result.fluctuation),
        "static_n": float(result.static),
        "model_ratio": float(result.ratio),
    }


def law_for_ratio(fits: pd.DataFrame, law_name: str, ratio: float) -> ShearLaw:
    """The fitted track-shear law (model scale) of the grouser-sweep curve at ``ratio`` (the
    fits table's ``grouser_ratio``, the scene's own)."""
    if "grouser_ratio" not in fits.columns:
        raise ValueError(
            "the fits table has no grouser_ratio column: fit the grouser-shear "
            "curves again (their scene summaries give it)"
        )
    if "packing_seed" in fits.columns:  # the sweep's first packing seed (the track check runs on one bed)
        fits = fits[fits["packing_seed"] == fits["packing_seed"].min()]
    ratios = fits["grouser_ratio"].astype(float)
    rows = fits[(fits["law"] == law_name) & np.isclose(ratios, ratio, rtol=0, atol=1e-9)]
    if rows.empty:
        raise ValueError(
            f"the fits table has no {law_name!r} fit at lambda {ratio:g}: the "
            f"track check's lambdas must be among grouser.lambdas"
        )
    name, params = law_params_from_row(rows.iloc[0].to_dict())
    return partial(get_law(name).function, **params)


def compare_case(
    series: TrackSeries,
    law: ShearLaw,
    cohesion: float,
    friction_angle: float,
    phases: int = 256,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, float | str]:
    """One row of the comparison: the DEM's steady cycle beside eq. 4 with and without l(j).

    ``dem_ratio`` is the DEM mean over the model's ``Fs`` (the static traction of the same law
    at the same contact); ``dem_over_model`` is ``DEM mean / eq. 4 mean - 1``.
    """
    dem = dem_statistics(series, cohesion, friction_angle)
    model = model_statistics(law, series, phases)
    row: dict[str, float | str] = {
        "case": series.name,
        "grouser_ratio": series.ratio,
        "slip": series.slip,
        "spacing_m": series.spacing,
        "contact_length_m": series.contact_length,
        "period_s": series.spacing / series.track_speed,
        **dem,
        **model,
        "dem_ratio": dem["dem_mean_n"] / model["static_n"] if model["static_n"] else math.nan,
        "dem_over_model": dem["dem_mean_n"] / model["model_mean_n"] - 1
        if model["model_mean_n"]
        else math.nan,
    }
    if influence_length is not None:
        influenced = model_statistics(law, series, phases, influence_length)
        row.update(
            {
                "model_influence_mean_n": influenced["model_mean_n"],
                "model_influence_fluctuation": influenced["model_fluctuation"],
                "model_influence_ratio": influenced["model_ratio"],
                "dem_over_model_influence": dem["dem_mean_n"] / influenced["model_mean_n"] - 1
                if influenced["model_mean_n"]
                else math.nan,
            }
        )
    return row


def track_check_table(rows: Sequence[Mapping[str, float | str]]) -> pd.DataFrame:
    """The comparison rows, sorted by lambda then slip."""
    return pd.DataFrame(list(rows)).sort_values(["grouser_ratio", "slip"]).reset_index(drop=True)


def model_series(
    law: ShearLaw,
    series: TrackSeries,
    unrolled_phase: np.ndarray,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """Eq. 4's ``Fd`` (N) at the DEM's unrolled phases (period ``b``), for the figure."""
    return dynamic_traction_at(
        law,
        series.slip,
        np.asarray(unrolled_phase, dtype=float),
        series.contact_length,
        series.width,
        series.spacing,
        influence_length,
    )


# the summary keys that count one job's work; the joined run's are their sums
JOB_SUMS = ("settle_steps", "slide_steps", "curve_rows", "wall_time_s", "slide_wall_time_s")


def join_track_check_jobs(
    series_paths: Sequence[os.PathLike | str],
    summary_paths: Sequence[os.PathLike | str],
    series_out: os.PathLike | str,
    summary_out: os.PathLike | str,
) -> dict:
    """Join the jobs of a track-check run split by track_check.periods_per_job, in their order,
    into the series and the summary the run in one job would have written: the rows one after
    the other, the summary the last job's with each job's work (:data:`JOB_SUMS`) summed. The
    jobs must follow one another, period for period, from the first to the run's last; each
    job's rows are checked as :func:`read_track_series` checks a run's (ValueError naming the
    file; the joined series is a whole run's, :func:`read_track_series` reads it). Both outputs
    appear only whole. Returns the joined summary."""
    if not series_paths or len(series_paths) != len(summary_paths):
        raise ValueError(
            f"{len(series_paths)} series and {len(summary_paths)} summaries: "
            f"one of each per job, at least one"
        )
    header, rows, summaries, expected_first = None, [], [], 0
    for series_path, summary_path in zip(series_paths, summary_paths):
        summary = read_summary(summary_path, {})
        first, stop = int(summary["first_period"]), int(summary["stop_period"])
        if first != expected_first or stop <= first:
            raise ValueError(
                f"{summary_path}: periods {first} to {stop - 1}, but the job before it ended "
                f"before period {expected_first} (the jobs must follow one another)"
            )
        # a job's rows are checked as a whole run's are (a start-up job has no steady ones)
        read_numeric_csv(
            series_path,
            SERIES_COLUMNS,
            order=("period", "phase_m"),
            expected_rows=summary_curve_rows(series_path, summary_path),
        )
        lines = Path(series_path).read_text().splitlines(keepends=True)
        if header is not None and lines[0] != header:
            raise ValueError(f"{series_path}: header {lines[0]!r}, the first job's {header!r}")
        header = lines[0]
        rows += lines[1:]
        summaries.append(summary)
        expected_first = stop
    joined = dict(summaries[-1])
    if expected_first != int(joined["periods"]):
        raise ValueError(
            f"{summary_paths[-1]}: the last job ends before period {expected_first} "
            f"of the run's {joined['periods']}"
        )
    for key in JOB_SUMS:
        joined[key] = sum(summary[key] for summary in summaries)
    joined.update(first_period=0, jobs=len(summaries))
    with atomic_output(series_out) as temporary:
        temporary.write_text(header + "".join(rows))
    write_json(summary_out, joined)
    return joined
