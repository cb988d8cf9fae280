"""The study report: one self-contained HTML page of the figures, the key tables, a side-by-side
with the paper's numbers, the config and the software versions (the top layer).

The functions take the records and tables the workflow writes (the calibration check's JSON, the
fits, trend and traction tables of :mod:`dpnc.fitting` and :mod:`dpnc.traction`, the
recommendation) and turn them into rows of formatted text; :func:`render_report` fills the
Jinja2 template ``templates/report/report.html.j2`` (``StrictUndefined``: a value the template
uses and the report lacks is an error, never an empty cell) and :func:`write_report` writes the
page and copies the figures next to it, so the folder can be moved or served as it is.

Units shown: kPa, mm, kN, per cent; the tables stay in SI until formatted here.
"""

from __future__ import annotations

import importlib.metadata
import math
import platform
import re
import shutil
import subprocess
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import jinja2
import numpy as np
import pandas as pd
import yaml

from dpnc import __version__
from dpnc.autocalibration import TRIAL_COLUMNS
from dpnc.conclusions import NOT_MEASURED, Conclusion, conclusions_table, study_conclusions
from dpnc.config import soil_strength
from dpnc.io import atomic_output
from dpnc.operating_strength import describe_line

__all__ = [
    "FIGURES",
    "PAPER",
    "Comparison",
    "ReportInputs",
    "ReportFigure",
    "Table",
    "calibration_table",
    "calibration_trials_table",
    "operating_strength_table",
    "conclusions_report_table",
    "fidelity_tables",
    "figure_caption",
    "fits_tables",
    "paper_comparison",
    "recommendation_table",
    "traction_interval_table",
    "render_report",
    "report_figures",
    "software_versions",
    "traction_tables",
    "track_check_report_table",
    "trend_table",
    "write_report",
]

REPORT_TEMPLATES_DIR = Path(__file__).resolve().parent.parent / "templates" / "report"
REPORT_TEMPLATE = "report.html.j2"

LAW_TITLES = {
    "janosi_hanamoto": "Janosi-Hanamoto (eq. 5)",
    "wong_peak": "Wong, peak (eq. 6)",
    "wong_hump": "Wong, hump (eq. 7)",
    "magic_formula": "Magic Formula (eq. 8)",
}

# The figures' captions, shared with ``snakemake --report`` (the rules' report(caption=...)): each
# workflow/report/<name>.rst is a Jinja2 template of the config and the wildcards (as Snakemake
# renders it) that starts with its title in bold, **<title>.**, and goes on with the caption.
CAPTIONS_DIR = Path(__file__).resolve().parent.parent / "workflow" / "report"

# The figures the workflow makes, by file stem: (report section, caption file in CAPTIONS_DIR,
# the wildcards of the rule output it is).
FIGURES = {
    "fig05_direct_shear_envelope": ("calibration", "fig05_direct_shear_envelope.rst", {}),
    "calibration_history": ("calibration", "calibration_history.rst", {}),
    "fig07_grouser_shear_trend": ("fits", "fig07_grouser_shear_trend.rst", {}),
    "fig08_direct_shear_classical_laws": ("fits", "fig08_classical_laws.rst", {"kind": "direct_shear"}),
    "fig08_grouser_shear_classical_laws": ("fits", "fig08_classical_laws.rst", {"kind": "grouser_shear"}),
    "fig09_direct_shear_magic_formula": ("fits", "fig09_magic_formula.rst", {"kind": "direct_shear"}),
    "fig09_grouser_shear_magic_formula": ("fits", "fig09_magic_formula.rst", {"kind": "grouser_shear"}),
    "fig11_static_and_dynamic_traction": ("traction", "fig11_static_and_dynamic_traction.rst", {}),
    "fig12_dynamic_traction_periods": ("traction", "fig12_dynamic_traction_periods.rst", {}),
    "fig13_dynamic_traction_boxes": ("traction", "fig13_dynamic_traction_boxes.rst", {}),
    "traction_slip": ("traction", "traction_slip.rst", {}),
    "fig15_displacement_fields": ("influence", "fig15_displacement_fields.rst", {}),
    "fig16_influence_length": ("influence", "fig16_influence_length.rst", {}),
    "fidelity_pareto": ("fidelity", "fidelity_pareto.rst", {}),
    "track_check_dem_and_model": ("track_check", "track_check_dem_and_model.rst", {}),
    "traction_influence_range": ("influence", "traction_influence_range.rst", {}),
}

# Report sections in page order; a section with neither tables nor figures is left out.
SECTIONS = {
    "conclusions": "Conclusions and the packing scatter",
    "calibration": "Calibration of the DEM soil",
    "fits": "Shear laws fitted to the DEM curves",
    "traction": "Static and dynamic traction",
    "influence": "Shear influence range",
    "track_check": "DEM check of the dynamic traction model",
    "fidelity": "Speed against accuracy (fidelity study)",
    "convergence": "Convergence with the shear speed and the damping",
}


@dataclass(frozen=True)
class ReportFigure:
    """A figure of the report: its file name (next to the HTML), title and caption."""

    file_name: str
    section: str
    title: str
    caption: str


@dataclass(frozen=True)
class Table:
    """A table of formatted text: column headings (with units), rows, caption."""

    title: str
    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Comparison:
    """One of the paper's numbers beside ours, whether they agree and how ours is computed."""

    quantity: str
    paper: str
    ours: str
    agrees: bool
    note: str


@dataclass(frozen=True)
class _Range:
    low: float
    high: float

    def text(self, scale: float = 100.0, unit: str = " %") -> str:
        return f"{scale * self.low:.2f}-{scale * self.high:.2f}{unit}"


def _number(value: Any, digits: int = 3) -> str:
    """A number with ``digits`` significant digits; empty cells for missing values."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{float(value):.{digits}g}"


def _fixed(value: Any, decimals: int = 2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{float(value):.{decimals}f}"


def _yes_no(value: bool) -> str:
    return "yes" if value else "no"


def figure_caption(
    caption_file: str, config: Mapping[str, Any], wildcards: Mapping[str, str] | None = None
) -> tuple[str, str]:
    """(title, caption) of a figure from its caption file in :data:`CAPTIONS_DIR`, rendered with
    ``config`` and ``wildcards`` as ``snakemake --report`` renders it; one line each.

    Raises
    ------
    ValueError
        For a caption file that does not start with its title in bold (``**<title>.**``).
    jinja2.UndefinedError
        For a config key or wildcard the caption uses and ``config`` or ``wildcards`` lacks.
    """
    path = CAPTIONS_DIR / caption_file
    snakemake = SimpleNamespace(config=config, wildcards=SimpleNamespace(**(wildcards or {})))
    text = jinja2.Environment(undefined=jinja2.StrictUndefined).from_string(path.read_text())
    parts = re.fullmatch(r"\*\*(.+?)\.\*\*\s*(.*)", " ".join(text.render(snakemake=snakemake).split()))
    if parts is None:
        raise ValueError(f"{path}: a caption starts with its title in bold, **<title>.**")
    return parts[1], parts[2]


def report_figures(
    paths: Sequence[Path | str], config: Mapping[str, Any] | None = None
) -> list[ReportFigure]:
    """The report's figures for the image files ``paths``, in :data:`FIGURES` order, with their
    titles and captions from their caption files (:func:`figure_caption`, with ``config``).

    Raises
    ------
    KeyError
        For a file whose stem :data:`FIGURES` does not describe (every figure needs a caption).
    """
    stems = {Path(path).stem: Path(path).name for path in paths}
    unknown = sorted(set(stems) - set(FIGURES))
    if unknown:
        raise KeyError(f"no caption for figure(s) {', '.join(unknown)}: add them to dpnc.report.FIGURES")
    figures = []
    for stem, (section, caption_file, wildcards) in FIGURES.items():
        if stem in stems:
            title, caption = figure_caption(caption_file, config or {}, wildcards)
            figures.append(ReportFigure(stems[stem], section, title, caption))
    return figures


def calibration_table(check: Mapping[str, Any]) -> Table:
    """The Mohr-Coulomb check (``calibration/mohr_coulomb.json``): c and phi against the target."""
    cohesion_ok = abs(check["cohesion_error_relative"]) <= check["cohesion_tolerance_relative"]
    friction_ok = abs(check["friction_angle_error_deg"]) <= check["friction_angle_tolerance_deg"]
    rows = (
        (
            "cohesion c (kPa)",
            _fixed(check["target_cohesion_kpa"]),
            _fixed(check["cohesion_kpa"]),
            f"{100 * check['cohesion_error_relative']:+.1f} %",
            f"± {100 * check['cohesion_tolerance_relative']:g} %",
            _yes_no(cohesion_ok),
        ),
        (
            "friction angle phi (deg)",
            _fixed(check["target_friction_angle_deg"]),
            _fixed(check["friction_angle_deg"]),
            f"{check['friction_angle_error_deg']:+.2f} deg",
            f"± {check['friction_angle_tolerance_deg']:g} deg",
            _yes_no(friction_ok),
        ),
    )
    peaks = ", ".join(
        f"{tau:.2f} kPa at {sigma:g} kPa"
        for sigma, tau in zip(check["normal_stresses_kpa"], check["peak_stresses_kpa"])
    )
    verdict = "within" if check["within_tolerance"] else "OUTSIDE"
    return Table(
        title="Calibration: Mohr-Coulomb line through the direct-shear peaks",
        caption=(
            f"Peak shear stresses: {peaks}; line fit R^2 = {check['r2']:.3f}. "
            f"The calibration is {verdict} tolerance."
        ),
        columns=("quantity", "target", "DEM", "error", "tolerance", "within tolerance"),
        rows=rows,
    )


def operating_strength_table(strength: pd.DataFrame, line: Mapping[str, Any] | None) -> Table:
    """The strength where the vehicle works (``validation/convergence/operating_strength.csv``,
    :mod:`dpnc.operating_strength`): each normal stress's peak over the seeds against the target."""
    rows = tuple(
        (
            _number(row.normal_stress_kpa, 4),
            str(int(row.seeds)),
            _mean_interval(row.peak_mean_pa, row.peak_low_pa, row.peak_high_pa, 1e-3),
            _fixed(1e-3 * row.target_pa),
            f"{100 * row.error_relative:+.1f} %",
            row.verdict,
        )
        for row in strength.sort_values("normal_stress_kpa").itertuples()
    )
    described = "" if line is None else f" The line through every seed's peak: {describe_line(line)}."
    return Table(
        title="Strength where the vehicle works: direct shear at the grouser stress and above",
        caption=(
            "The moving-average peak over the packing seeds (mean and 95 % Student-t interval; the "
            "convergence study's candidate knobs, validation/convergence/operating_strength.csv) "
            "against the target's c + sigma tan(phi). Within: the interval lies inside the "
            "calibration's cohesion tolerance about the target; outside: wholly beyond it; "
            f"unresolved: it straddles the tolerance's edge.{described}"
        ),
        columns=("normal stress (kPa)", "seeds", "peak (kPa)", "target (kPa)", "error", "verdict"),
        rows=rows,
    )


def _mean_interval(mean: float, low: float, high: float, scale: float = 1.0, decimals: int = 2) -> str:
    """``mean (low - high)`` times ``scale``; the mean alone where there is no interval."""
    middle = _fixed(scale * mean, decimals)
    if math.isnan(low):
        return middle
    return f"{middle} ({_fixed(scale * low, decimals)} - {_fixed(scale * high, decimals)})"


def calibration_trials_table(trials: pd.DataFrame, calibrated: Mapping[str, Any] | None) -> Table:
    """Every trial of the automatic calibration (``results/calibrate/trials.csv``)."""
    known = {"trial", "stage", "fidelity", *TRIAL_COLUMNS}
    parameters = [column for column in trials.columns if column not in known]

    def with_error(row, value, error, decimals=2):
        """value +- its standard error (the error left out where the table has none)"""
        spread = row.get(error, math.nan)
        return _fixed(row[value], decimals) + ("" if pd.isna(spread) else f" ± {_fixed(spread, decimals)}")

    rows = tuple(
        (
            str(row["trial"]),
            str(row["stage"]),
            str(row["fidelity"]),
            *(_number(row[name]) for name in parameters),
            (
                f"failed: {row['failure']}"
                if row["status"] != "ok"
                else f"{with_error(row, 'cohesion_kpa', 'cohesion_standard_error_kpa')} "
                f"({100 * row['cohesion_error_relative']:+.1f} %)"
            ),
            ""
            if row["status"] != "ok"
            else f"{with_error(row, 'friction_angle_deg', 'friction_angle_standard_error_deg')} "
            f"({row['friction_angle_error_deg']:+.2f})",
            _yes_no(bool(row["within_goal"])),
            "" if pd.isna(row.get("resolved", math.nan)) else _yes_no(bool(row["resolved"])),
            str(row["dem_runs"]),
            _number(row["cpu_time_s"]),
        )
        for _, row in trials.iterrows()
    )
    used = (
        "The study uses trial {trial}'s set ({fidelity}), {verdict} the goal{resolution}.".format(
            trial=calibrated["trial"],
            fidelity=calibrated["fidelity"],
            verdict="within" if calibrated["within_goal"] else "OUTSIDE",
            resolution=" (resolved)"
            if calibrated.get("resolved") is True
            else " (not resolved: the verdict is within the trial's scatter)",
        )
        if calibrated
        else "The study does not use a calibrated set."
    )
    return Table(
        title="Automatic calibration: every trial",
        caption=(
            f"Each trial runs every normal stress on every packing seed; c and phi of the "
            f"Mohr-Coulomb line through its peaks ± the fit's standard errors (the packing "
            f"scatter: a goal narrower than them is beyond the trial's resolution), their "
            f"errors against the target; resolved: the standard errors are within half the "
            f"tolerances, so the verdict stands at two standard errors (a resolve trial pools "
            f"the peaks of its set's earlier runs with those of its further packings); the "
            f"DEM runs each trial ran and their CPU time "
            f"(s). In all: {int(trials['dem_runs'].sum())} DEM runs, "
            f"{trials['cpu_time_s'].sum():.0f} s of CPU. {used}"
        ),
        columns=(
            "trial",
            "stage",
            "fidelity",
            *parameters,
            "c (kPa)",
            "phi (deg)",
            "within goal",
            "resolved",
            "DEM runs",
            "CPU (s)",
        ),
        rows=rows,
    )


def _fit_row(row: Mapping[str, Any], best: bool) -> tuple[str, ...]:
    return (
        str(row["curve"]),
        LAW_TITLES.get(str(row["law"]), str(row["law"])),
        _number(row["tau_max_pa"] / 1e3),
        _number(1e3 * row["K_m"]),
        _number(1e3 * row["Kw_m"]),
        _number(row["Kr"]),
        _number(row["C"]),
        _number(row["D_per_m"] / 1e3),
        _number(row["E"]),
        _fixed(row["r2"], 3),
        _number(row["rmse_pa"] / 1e3),
        _fixed(row["aic"], 1),
        _fixed(row["bic"], 1),
        "" if pd.isna(row["at_bound"]) else str(row["at_bound"]),
        "best" if best else "",
    )


def fits_tables(fits: Mapping[str, pd.DataFrame]) -> list[Table]:
    """One table per kind of curve (``direct_shear``, ``grouser_shear``): every law fitted to
    every curve (:func:`dpnc.fitting.fits_table`), with its parameters and fit metrics."""
    titles = {
        "direct_shear": "Law fits to the direct-shear curves (one per normal stress)",
        "grouser_shear": "Law fits to the track-shear curves (one per lambda, model scale)",
    }
    tables = []
    for kind, frame in fits.items():
        best_rows = set(frame.groupby("curve", sort=False)["aic"].idxmin())
        rows = tuple(_fit_row(row, index in best_rows) for index, row in frame.iterrows())
        tables.append(
            Table(
                title=titles.get(kind, f"Law fits: {kind}"),
                caption=(
                    "Parameters of each law (empty where the law has none), R^2, RMSE, AIC and "
                    "BIC of the fit; 'best' marks the smallest AIC per curve; 'at bound' names "
                    "parameters that ended on a search bound."
                ),
                columns=(
                    "curve",
                    "law",
                    "tau_max (kPa)",
                    "K (mm)",
                    "Kw (mm)",
                    "Kr (-)",
                    "C (-)",
                    "D (1/mm)",
                    "E (-)",
                    "R^2 (-)",
                    "RMSE (kPa)",
                    "AIC",
                    "BIC",
                    "at bound",
                    "best (AIC)",
                ),
                rows=rows,
            )
        )
    return tables


def _with_packing_seed(trend: pd.DataFrame) -> pd.DataFrame:
    """A trend table with its ``packing_seed`` column (empty for a table made before seeds)."""
    return trend if "packing_seed" in trend.columns else trend.assign(packing_seed=None)


def trend_table(trend: pd.DataFrame) -> Table:
    """tau_max, tau_res and K_omega per lambda and packing seed (``fits/grouser_trend.csv``, Fig. 7)."""
    trend = _with_packing_seed(trend)
    rows = tuple(
        (
            _fixed(row.grouser_ratio),
            "" if row.packing_seed is None else str(row.packing_seed),
            _fixed(1e3 * row.model_grouser_spacing_m),
            str(row.grouser_count),
            _number(row.tau_max_pa / 1e3),
            _number(row.tau_res_pa / 1e3),
            _number(1e3 * row.k_omega_m),
            _number(row.curve_peak_pa / 1e3),
            _number(row.curve_residual_pa / 1e3),
        )
        for row in trend.sort_values(["grouser_ratio", "packing_seed"]).itertuples()
    )
    return Table(
        title="Track shear per lambda (Fig. 7)",
        caption="Wong's hump law (eq. 7) fitted per lambda on each packing seed's bed, at model "
        "scale; the raw curve's peak and residual (moving average) beside them. Fig. 7 shows the "
        "mean over the seeds with its 95 % interval (fits/grouser_trend_intervals.csv).",
        columns=(
            "lambda (-)",
            "seed",
            "spacing b (mm, model)",
            "grousers",
            "tau_max (kPa)",
            "tau_res (kPa)",
            "K_omega (mm)",
            "curve peak (kPa)",
            "curve residual (kPa)",
        ),
        rows=rows,
    )


TIP_PLANE_COLUMNS = ("tip_plane_shear_at_peak_pa", "tip_plane_normal_at_peak_pa")


def traction_split_table(trend: pd.DataFrame, soil: Mapping[str, Any]) -> list[Table]:
    """Where the grouser scene's peak traction goes (issue 28, point 3): per lambda and seed the
    curve's peak against the shear the soil bears on the grousers' tip plane at that peak, and
    that shear against the target soil's Coulomb strength at the plane's normal stress.  No
    table for a trend without the tip-plane columns (curves made before 2026-12-18)."""
    if not set(TIP_PLANE_COLUMNS) <= set(trend.columns):
        return []
    trend = _with_packing_seed(trend)
    cohesion, friction = soil_strength(soil)
    rows = []
    for row in trend.sort_values(["grouser_ratio", "packing_seed"]).itertuples():
        strength = cohesion + row.tip_plane_normal_at_peak_pa * math.tan(friction)
        rows.append(
            (
                _fixed(row.grouser_ratio),
                "" if row.packing_seed is None else str(row.packing_seed),
                _number(row.curve_peak_pa / 1e3),
                _number(row.tip_plane_shear_at_peak_pa / 1e3),
                _number(row.tip_plane_shear_at_peak_pa / row.curve_peak_pa),
                _number(row.tip_plane_normal_at_peak_pa / 1e3),
                _number(strength / 1e3),
                _number(row.tip_plane_shear_at_peak_pa / strength),
            )
        )
    return [
        Table(
            title="Where the peak traction goes",
            caption="At each curve's raw peak: the shear that the soil below the grousers' tips "
            "exerts on the soil above them (every disc contact across the tip plane, over the "
            "plate's area), its share of the plate's reading (the rest enters the soil below the "
            "tips through the grousers, or is the soil's inertia; the smooth plate between the "
            "grousers takes none), and that shear against the target soil's Coulomb strength "
            "c + sigma tan phi at the plane's normal stress (docs/scenes.md).",
            columns=(
                "lambda (-)",
                "seed",
                "curve peak (kPa)",
                "tip-plane shear (kPa)",
                "share of the peak",
                "tip-plane normal (kPa)",
                "target strength there (kPa)",
                "shear / strength",
            ),
            rows=tuple(rows),
        )
    ]


def traction_tables(table: pd.DataFrame) -> list[Table]:
    """Fs, the Fd statistics and Fd / Fs per slip, one table per lambda (``traction.csv``)."""
    tables = []
    for ratio, rows in table.sort_values(["grouser_ratio", "slip"]).groupby("grouser_ratio", sort=True):
        spacing = float(rows["grouser_spacing_m"].iloc[0])
        tables.append(
            Table(
                title=f"Traction at lambda = {ratio:g} (grouser spacing b = {spacing:.3f} m)",
                caption=(
                    "Static traction Fs (eq. 3) and the dynamic traction Fd (eq. 4) over one "
                    "grouser period: mean, minimum, maximum; Fd / Fs of the period mean; the "
                    "fluctuation (max - min) / mean."
                ),
                columns=(
                    "slip i (-)",
                    "Fs (kN)",
                    "Fd mean (kN)",
                    "Fd min (kN)",
                    "Fd max (kN)",
                    "Fd / Fs (-)",
                    "fluctuation (%)",
                ),
                rows=tuple(
                    (
                        _number(row.slip, 2),
                        _fixed(row.static_n / 1e3),
                        _fixed(row.mean_n / 1e3),
                        _fixed(row.min_n / 1e3),
                        _fixed(row.max_n / 1e3),
                        _fixed(row.ratio, 4),
                        _fixed(100 * row.fluctuation, 1),
                    )
                    for row in rows.itertuples()
                ),
            )
        )
    return tables


def track_check_report_table(table: pd.DataFrame, law: str = "magic_formula") -> Table:
    """The DEM track against eq. 4 per lambda and slip (``track_check.csv``); ``law`` is the
    fitted law eq. 4 used (``traction.law``)."""
    return Table(
        title="DEM track segment against eq. 4 (model scale, per disc layer)",
        caption=(
            "Steady cycle of the DEM track (the periods after every initial shoe has left): "
            "period between traction peaks (mm of track travel, +- its scatter) against the "
            "grouser spacing b, and p, the chance that periods with no common cycle look as "
            "alike phase by phase (periodic with period b if below 0.05), over the steady "
            "periods recorded (a p above 0.05 says that they do not show a cycle through the "
            "discs' noise: a weak one needs more of them, track_check.steady_periods); mean traction; "
            "fluctuation (max - min) / mean; mean over Fs of the same law. Eq. 4 from the lambda's "
            f"fitted {LAW_TITLES.get(law, law)} at the same "
            "contact L = n b, without and with the influence range l(j). The DEM differs "
            "from eq. 4 where its assumptions fail: the rigid track shares the load among "
            "the shoes by the soil's stiffness, not evenly (the front shoe's share of the "
            "mean, 1 if even, is the last column); soil ahead of a grouser slumps "
            "into the gap it leaves behind, so a new grouser does not start on intact soil; "
            "and the law comes from a single plate of whole pitches dragged from rest. "
            "A new grouser starts at the slip speed at once, and its jolt is part of the DEM's "
            "cycle where eq. 4's fresh grouser carries nothing. At a fast preset the shear is "
            "not quasi-static at the track's low normal stress: much of the DEM traction is "
            "the soil's resistance to the rate of shearing, which the Coulomb limit leaves "
            "out (docs/track-check.md: at draft's 0.2 m/s the mean is over twice that at "
            "slow_draft's 0.05 m/s). "
            "The DEM max is the largest record; the cycle max that of the mean cycle (the "
            "steady periods averaged phase by phase), which leaves out the discs' "
            "record-to-record noise; both against the Coulomb limit of the contact."
        ),
        columns=(
            "lambda (-)",
            "slip i (-)",
            "b (mm)",
            "DEM period (mm)",
            "periodic, p (-)",
            "steady periods",
            "DEM mean (N)",
            "eq. 4 mean (N)",
            "eq. 4 with l(j) (N)",
            "DEM / eq. 4 (-)",
            "DEM fluct. (%)",
            "eq. 4 fluct. (%)",
            "DEM Fd/Fs (-)",
            "eq. 4 Fd/Fs (-)",
            "DEM max (N)",
            "DEM cycle max (N)",
            "A c + W tan(phi) (N)",
            "front shoe's load share (-)",
        ),
        rows=tuple(
            (
                _number(row.grouser_ratio, 3),
                _number(row.slip, 2),
                _fixed(1e3 * row.spacing_m),
                f"{_fixed(1e3 * row.dem_period_m)} +- {_fixed(1e3 * row.dem_period_scatter_m)}",
                _fixed(getattr(row, "dem_periodicity_p", math.nan), 3),
                _number(getattr(row, "dem_steady_periods", math.nan)),
                _number(row.dem_mean_n),
                _number(row.model_mean_n),
                _number(getattr(row, "model_influence_mean_n", math.nan)),
                _fixed(1 + row.dem_over_model, 3),
                _fixed(100 * row.dem_fluctuation, 1),
                _fixed(100 * row.model_fluctuation, 1),
                _fixed(row.dem_ratio, 3),
                _fixed(row.model_ratio, 3),
                _number(row.dem_max_n),
                _number(getattr(row, "dem_cycle_max_n", math.nan)),
                _number(row.coulomb_limit_n),
                _fixed(row.dem_front_load_share),
            )
            for row in table.sort_values(["grouser_ratio", "slip"]).itertuples()
        ),
    )


def _percent(value: Any) -> str:
    return "n/a" if value is None or not math.isfinite(float(value)) else f"{100 * float(value):.1f} %"


def _status(row) -> str:
    failure = getattr(row, "failure", "")
    if isinstance(failure, str) and failure:
        return f"failed: {failure}"
    return "reference" if row.reference else ""


def _figure_cells(row) -> tuple[str, ...]:
    """tau_max, tau_res, K_omega, their errors and the status of a fidelity preset or ladder row
    (the columns ``quantities`` and "status" of :func:`fidelity_tables`)."""
    return (
        _number(row.tau_max_pa / 1e3),
        _number(row.tau_res_pa / 1e3),
        _number(1e3 * row.k_omega_m),
        _percent(row.error_tau_max),
        _percent(row.error_tau_res),
        _percent(row.error_k_omega),
        _status(row),
    )


def fidelity_tables(
    presets: pd.DataFrame, ladders: pd.DataFrame, seeds: pd.DataFrame, budget: Mapping[str, Any]
) -> list[Table]:
    """The fidelity study (``results/fidelity_study``): the presets' cost and error, the ladder
    of each knob, the scatter over packing seeds, and the preset within the error budget."""
    chosen = budget["preset"]
    verdict = (
        f"Cheapest preset within the {_percent(budget['error_budget_relative'])} budget: {chosen}."
        if chosen
        else f"No preset cheaper than the reference ({budget['reference_preset']}) is within the "
        f"{_percent(budget['error_budget_relative'])} budget."
    )
    preset_rows = tuple(
        (
            row.scene,
            row.preset,
            str(row.particles),
            _number(row.cpu_time_s),
            *_figure_cells(row),
        )
        for row in presets.itertuples()
    )
    ladder_rows = tuple(
        (
            row.scene,
            row.knob,
            row.value,
            str(row.particles),
            _number(row.cpu_time_s),
            _number(row.inertial_number),
            *_figure_cells(row),
        )
        for row in ladders.itertuples()
    )
    seed_rows = tuple(
        (
            _number(row.radius_scale),
            str(row.particles),
            str(row.seeds),
            _number(row.tau_max_pa_mean / 1e3),
            _number(row.tau_max_pa_std / 1e3),
            _percent(row.tau_max_pa_scatter_relative),
            _percent(row.tau_res_pa_scatter_relative),
            _percent(row.k_omega_m_scatter_relative),
        )
        for row in seeds.itertuples()
    )
    quantities = (
        "tau_max (kPa)",
        "tau_res (kPa)",
        "K_omega (mm)",
        "error tau_max",
        "error tau_res",
        "error K_omega",
    )
    return [
        Table(
            title="Fidelity presets: cost and error",
            caption=(
                "Each preset runs the reference scenes whole; errors are against the last "
                "(finest) preset. CPU time in s; a grouser run includes its bed. " + verdict
            ),
            columns=("scene", "preset", "discs", "CPU (s)", *quantities, "status"),
            rows=preset_rows,
        ),
        Table(
            title="Fidelity ladders: one knob at a time",
            caption=(
                "Each knob varied alone, the others at the base preset's levels; errors "
                "against the ladder's last (finest) level. On the direct-shear radius "
                "ladder the figures are means over the packing seeds. I: inertial number."
            ),
            columns=("scene", "knob", "level", "discs", "CPU (s)", "I (-)", *quantities, "status"),
            rows=ladder_rows,
        ),
        Table(
            title="Scatter over packing seeds (direct shear)",
            caption="Mean and standard deviation of tau_max over the packing seeds at each "
            "particle size, and the relative scatter (std / mean) of the three figures.",
            columns=(
                "radius scale",
                "discs",
                "seeds",
                "tau_max mean (kPa)",
                "tau_max std (kPa)",
                "tau_max scatter",
                "tau_res scatter",
                "K_omega scatter",
            ),
            rows=seed_rows,
        ),
    ]


def _mean_std(mean: Any, std: Any, scale: float) -> str:
    if mean is None or not math.isfinite(float(mean)):
        return ""
    if std is None or not math.isfinite(float(std)):
        return _number(scale * float(mean))
    return f"{_number(scale * float(mean))} +- {_number(scale * float(std), 2)}"


def convergence_tables(ladders: pd.DataFrame, extrapolation: pd.DataFrame) -> list[Table]:
    """The convergence study as its committed tables in ``validation/convergence`` stand: each
    rung's seed mean and standard deviation, and the rate extrapolation with its check."""
    rung_rows = tuple(
        (
            row.case,
            row.ladder,
            _number(row.shear_speed_m_s),
            _number(row.shear_local_damping),
            _number(row.inertial_number),
            f"{int(row.seeds_ran)}/{int(row.seeds_ran + row.seeds_failed + row.seeds_missing)}",
            _mean_std(row.tau_max_pa_mean, row.tau_max_pa_std, 1e-3),
            _mean_std(row.tau_res_pa_mean, row.tau_res_pa_std, 1e-3),
            _mean_std(row.k_omega_m_mean, row.k_omega_m_std, 1e3),
            _number(row.cpu_time_s_mean),
            row.failures if isinstance(row.failures, str) else "",
        )
        for row in ladders.itertuples()
    )
    scale = {"tau_max_pa": (1e-3, "kPa"), "tau_res_pa": (1e-3, "kPa"), "k_omega_m": (1e3, "mm")}
    fit_rows = []
    for row in extrapolation.itertuples():
        factor, unit = scale[row.quantity]
        checked = getattr(row, "prediction_within_scatter", None)
        fit_rows.append(
            (
                row.case,
                f"{row.quantity.rsplit('_', 1)[0]} ({unit})",
                str(int(row.rungs)),
                _mean_std(getattr(row, "q0", math.nan), getattr(row, "q0_std", math.nan), factor),
                _number(getattr(row, "n", math.nan)),
                _mean_std(
                    getattr(row, "slowest_measured", math.nan),
                    getattr(row, "slowest_scatter", math.nan),
                    factor,
                ),
                _number(factor * getattr(row, "slowest_predicted", math.nan)),
                ""
                if checked is None or (isinstance(checked, float) and math.isnan(checked))
                else _yes_no(bool(checked)),
            )
        )
    return [
        Table(
            title="Convergence ladders (validation/convergence/ladders.csv)",
            caption=(
                "Seed mean +- standard deviation of Wong's hump law fitted to each run; seeds: "
                "ran / planned (the rest failed or have no record yet). I: inertial number. "
                "CPU: mean seconds per run, a grouser run without its bed."
            ),
            columns=(
                "case",
                "ladder",
                "speed (m/s)",
                "shear damping",
                "I (-)",
                "seeds",
                "tau_max (kPa)",
                "tau_res (kPa)",
                "K_omega (mm)",
                "CPU (s)",
                "failures",
            ),
            rows=rung_rows,
        ),
        Table(
            title="Rate extrapolation q(I) = q0 + a I^n",
            caption=(
                "q0 +- its bootstrap uncertainty over seeds, from the rungs with at least two "
                "seeds; the check: fitted without the slowest rung, does the law predict it "
                "within its seed scatter?"
            ),
            columns=("case", "quantity", "rungs", "q0", "n", "slowest rung", "predicted", "within scatter"),
            rows=tuple(fit_rows),
        ),
    ]


CONCLUSIONS_FILE = "conclusions.csv"
"""The conclusions' table, next to the report page (:func:`write_report`)."""


def conclusions_report_table(conclusions: Sequence[Conclusion]) -> Table:
    """Every conclusion of the study: the paper's claim and figure, ours with its interval,
    whether ours holds beyond the packing scatter and, where it does, whether it says what the
    paper says (:mod:`dpnc.conclusions`)."""

    def same(conclusion: Conclusion) -> str:
        if conclusion.agrees is None:
            return "-" if conclusion.beyond_scatter != NOT_MEASURED else "not measured"
        return _yes_no(conclusion.agrees)

    rows = tuple(
        (
            conclusion.topic,
            conclusion.claim,
            conclusion.paper,
            conclusion.ours,
            conclusion.beyond_scatter,
            same(conclusion),
            conclusion.note,
        )
        for conclusion in conclusions
    )
    return Table(
        title="The study's conclusions, each against the packing scatter",
        caption=(
            "Each claim of the paper tested on this run's tables (dpnc.conclusions; "
            f"{CONCLUSIONS_FILE} next to this page). Beyond the scatter: our estimate's 95 % "
            "interval over the packing seeds excludes no effect (yes), includes it (no), does so "
            "for some cases only (in part), or the scatter is not measured (one packing). Same as "
            "the paper: only where ours is beyond the scatter; '-' where it is not, so that it "
            "neither agrees nor differs."
        ),
        columns=(
            "topic",
            "claim",
            "paper",
            "ours (95 % interval)",
            "beyond the scatter",
            "same as the paper",
            "how ours is computed",
        ),
        rows=rows,
    )


def _transfer_text(exponent: float) -> str:
    """How the model-scale laws were carried to the vehicle's grouser (traction.
    displacement_scale_exponent)."""
    how = "geometric similarity" if exponent == 1.0 else "a measured exponent, not geometric similarity"
    return f"The fitted laws are carried to the vehicle with j (h_model / h_vehicle)^{exponent:g} ({how})."


def recommendation_table(recommendation: Mapping[str, Any]) -> Table:
    """Every candidate lambda of ``recommendation.json`` (:func:`dpnc.intervals.recommend_with_intervals`):
    its mean traction over the packing seeds with the interval, its fluctuation, whether it meets
    the limit and whether it can be told apart from the best."""
    chosen = recommendation["recommended"]
    best = recommendation["best"]
    limit = 100 * recommendation["fluctuation_limit"]
    confidence = 100 * recommendation["confidence"]
    alike = {item["grouser_ratio"]: item for item in recommendation["indistinguishable"]}

    def standing(candidate):
        if chosen and candidate["grouser_ratio"] == chosen["grouser_ratio"]:
            return "recommended"
        if best and candidate["grouser_ratio"] == best["grouser_ratio"]:
            return "best mean, not separated"
        if candidate["grouser_ratio"] in alike:
            needed = alike[candidate["grouser_ratio"]]["seeds_to_separate"]
            return "alike the best" + (f" ({needed} seeds would separate)" if needed else "")
        return ""

    rows = tuple(
        (
            _fixed(candidate["grouser_ratio"]),
            str(candidate["seeds"]),
            _fixed(candidate["mean_traction_n"] / 1e3),
            f"{_fixed(candidate['mean_traction_low_n'] / 1e3)} - "
            f"{_fixed(candidate['mean_traction_high_n'] / 1e3)}"
            if candidate["seeds"] > 1
            else "(one seed)",
            _fixed(100 * candidate["max_fluctuation"], 1),
            _yes_no(candidate["meets_limit"]),
            standing(candidate),
        )
        for candidate in sorted(recommendation["candidates"], key=lambda item: item["grouser_ratio"])
    )
    return Table(
        title=f"Recommended lambda for {recommendation['vehicle']} ({recommendation['law']})",
        caption=(
            f"Criterion: {recommendation['criterion']}; limit {limit:g} %, intervals {confidence:g} % "
            f"(Student t over the packing seeds {', '.join(str(seed) for seed in recommendation['seeds'])}). "
            f"{recommendation['verdict'][0].upper()}{recommendation['verdict'][1:]}. "
            f"{_transfer_text(recommendation.get('displacement_scale_exponent', 1.0))}"
        ),
        columns=(
            "lambda (-)",
            "seeds",
            "mean Fd over the slips (kN)",
            f"{confidence:g} % interval (kN)",
            "largest fluctuation (%)",
            "meets the limit",
            "",
        ),
        rows=rows,
    )


def traction_interval_table(intervals: pd.DataFrame) -> Table:
    """Fs, the mean Fd, Fd / Fs and the fluctuation per lambda and slip: the mean over the
    packing seeds and its interval (``traction_intervals.csv``)."""

    def spread(row, column, scale=1.0, decimals=2):
        return _mean_interval(
            getattr(row, f"{column}_mean"),
            getattr(row, f"{column}_low"),
            getattr(row, f"{column}_high"),
            scale,
            decimals,
        )

    rows = tuple(
        (
            _fixed(row.grouser_ratio),
            _fixed(row.slip),
            str(int(row.seeds)),
            spread(row, "static_n", 1e-3),
            spread(row, "mean_n", 1e-3),
            spread(row, "ratio", 1.0, 3),
            spread(row, "fluctuation", 100.0, 1),
        )
        for row in intervals.sort_values(["grouser_ratio", "slip"]).itertuples()
    )
    return Table(
        title="Traction per lambda and slip over the packing seeds",
        caption=(
            "Mean over the seeds' beds, with its 95 % Student-t interval in brackets (none with one "
            "seed): the static traction Fs, the period mean of Fd, Fd / Fs and the fluctuation "
            "(max - min) / mean."
        ),
        columns=(
            "lambda (-)",
            "slip (-)",
            "seeds",
            "Fs (kN)",
            "mean Fd (kN)",
            "Fd / Fs (-)",
            "fluctuation (%)",
        ),
        rows=rows,
    )


def _relative_gap_over_period(series: pd.DataFrame, curve: str) -> _Range:
    """min and max of |Fd(t) - Fs| / Fs over every phase and slip of one curve."""
    one = series[series["curve"] == curve]
    gap = np.abs(one["force_n"] - one["static_n"]) / one["static_n"]
    return _Range(float(gap.min()), float(gap.max()))


def _within(ours: _Range, paper: _Range, slack: float) -> bool:
    return paper.low - slack <= ours.low and ours.high <= paper.high + slack


def _nearest_curve(
    frame: pd.DataFrame, ratio: float, ratio_column: str = "grouser_ratio"
) -> tuple[str, float]:
    pairs = frame.groupby("curve", sort=False)[ratio_column].first()
    curve = min(pairs.index, key=lambda name: abs(pairs[name] - ratio))
    return str(curve), float(pairs[curve])


def _fit_r(fits: pd.DataFrame, curve: str, law: str) -> float:
    r2 = float(fits[(fits["curve"] == curve) & (fits["law"] == law)]["r2"].iloc[0])
    return math.sqrt(r2) if r2 >= 0 else float("nan")


# The paper's numbers the report sets ours beside (Song et al. 2023, section 4), in one table.
PAPER = {
    # |Fd(t) - Fs| / Fs over a grouser period for Kunlong 500 (Fig. 11): low, high
    "relative_gap_over_period": (0.0011, 0.0525),
    # |Fd / Fs - 1| of the period mean over lambda = 1.4 ... 0.4 (Fig. 12): low, high
    "mean_gap_over_lambda": (0.007, 0.056),
    # R of the laws fitted to the track-shear curves (Fig. 9): (law, lambda, R)
    "fit_r": (
        ("magic_formula", 1.2, 0.92),
        ("magic_formula", 0.4, 0.90),
        ("wong_hump", 1.2, 0.52),
        ("wong_hump", 0.4, 0.27),
    ),
    # the recommended grouser ratio lambda = h / b (section 4.3): low, high
    "recommended_lambda": (0.6, 0.8),
}


def paper_comparison(
    table: pd.DataFrame,
    series: pd.DataFrame,
    grouser_fits: pd.DataFrame,
    recommendation: Mapping[str, Any],
    vehicle_grouser_ratio: float,
) -> list[Comparison]:
    """The paper's headline numbers (Song et al. 2023, section 4; :data:`PAPER`) beside ours.

    * |Fd - Fs| / Fs over a period for Kunlong 500 (Fig. 11): ours over every phase and slip
      of the lambda nearest the vehicle's own (``series``).
    * |Fd / Fs - 1| of the period mean over lambda = 1.4 ... 0.4 (Fig. 12): ours over every
      lambda and slip of ``table``.
    * R of the Magic Formula and of Wong's law, eq. 7, at two lambdas (Fig. 9): ours is
      sqrt(R^2) of the fit to the track-shear curve nearest that lambda.
    * The recommended lambda (section 4.3).

    Ranges agree when ours lies inside the paper's widened by 0.5 percentage points each side;
    an R when it is within 0.05 of the paper's; the recommendation when it is in the paper's range.
    """
    slack = 0.005
    comparisons = []

    own_curve, own_ratio = _nearest_curve(series, vehicle_grouser_ratio)
    paper_gap = _Range(*PAPER["relative_gap_over_period"])
    our_gap = _relative_gap_over_period(series, own_curve)
    agrees = _within(our_gap, paper_gap, slack)
    comparisons.append(
        Comparison(
            quantity="|Fd(t) - Fs| / Fs over a grouser period, Kunlong 500 (Fig. 11)",
            paper=paper_gap.text(),
            ours=our_gap.text(),
            agrees=agrees,
            note=(
                f"Ours: every phase and slip of lambda = {own_ratio:g} (the vehicle's own is "
                f"{vehicle_grouser_ratio:.2f}), from the dynamic-traction series."
                + (
                    ""
                    if agrees
                    else f" Ours differs: {our_gap.text()} against the paper's {paper_gap.text()}."
                )
            ),
        )
    )

    mean_gap = (table["ratio"] - 1.0).abs()
    our_mean_gap = _Range(float(mean_gap.min()), float(mean_gap.max()))
    paper_mean_gap = _Range(*PAPER["mean_gap_over_lambda"])
    ratios = sorted(table["grouser_ratio"].unique())
    agrees = _within(our_mean_gap, paper_mean_gap, slack)
    comparisons.append(
        Comparison(
            quantity="|Fd / Fs - 1| of the period mean over lambda (Fig. 12)",
            paper=f"{paper_mean_gap.text()} (lambda 1.4 to 0.4)",
            ours=our_mean_gap.text(),
            agrees=agrees,
            note=(
                f"Ours: every slip at lambda = {', '.join(f'{ratio:g}' for ratio in ratios)}, from "
                "the traction table."
                + (
                    ""
                    if agrees
                    else f" Ours differs: {our_mean_gap.text()} against the paper's {paper_mean_gap.text()}."
                )
            ),
        )
    )

    for law, paper_ratio, paper_value in PAPER["fit_r"]:
        curve, ratio = _nearest_curve(grouser_fits, paper_ratio)
        ours = _fit_r(grouser_fits, curve, law)
        agrees = math.isfinite(ours) and abs(ours - paper_value) <= 0.05
        where = (
            ""
            if math.isclose(ratio, paper_ratio)
            else (f" This run has no lambda = {paper_ratio:g}: the nearest, {ratio:g}, is used.")
        )
        if not math.isfinite(ours):
            verdict = " Ours differs: R^2 < 0, the fit is worse than the curve's mean (R undefined)."
        elif not agrees:
            verdict = (
                f" Ours differs: {'higher' if ours > paper_value else 'lower'} than the "
                f"paper's by {abs(ours - paper_value):.2f}."
            )
        else:
            verdict = ""
        comparisons.append(
            Comparison(
                quantity=f"R of {LAW_TITLES[law]}, track shear at lambda = {paper_ratio:g} (Fig. 9)",
                paper=f"{paper_value:.2f}",
                ours="n/a" if not math.isfinite(ours) else f"{ours:.2f}",
                agrees=agrees,
                note=f"Ours: sqrt(R^2) of the fit to {curve}.{where}{verdict}",
            )
        )

    chosen = recommendation["recommended"]
    low, high = PAPER["recommended_lambda"]
    paper_range = f"{low:g}-{high:g}"
    agrees = chosen is not None and low - 1e-9 <= chosen["grouser_ratio"] <= high + 1e-9
    if chosen is None:
        ours, verdict = "none", f" Ours differs: {recommendation['verdict']}."
    else:
        ours = f"{chosen['grouser_ratio']:g}"
        verdict = "" if agrees else f" Ours differs: outside the paper's {paper_range}."
    comparisons.append(
        Comparison(
            quantity="Recommended grouser ratio lambda = h / b (section 4.3)",
            paper=paper_range,
            ours=ours,
            agrees=agrees,
            note=f"Ours: recommendation.json, among lambda = "
            f"{', '.join(f'{ratio:g}' for ratio in ratios)}.{verdict}",
        )
    )
    return comparisons


def _command_output(arguments: Sequence[str], cwd: Path | str | None = None) -> str | None:
    try:
        result = subprocess.run(list(arguments), capture_output=True, text=True, timeout=30, cwd=cwd)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return result.stdout.strip() if result.returncode == 0 else None


def software_versions(repository: Path | str) -> dict[str, str]:
    """yade (Debian package), snakemake, dpnc, Python and the libraries, and the git commit of
    ``repository`` (with a note when its work tree has uncommitted changes)."""
    versions = {
        "yade": _command_output(["dpkg-query", "-W", "-f=${Version}", "yade"])
        or "not installed (dpkg-query -W yade found no package)"
    }
    for package in ("snakemake", "numpy", "pandas", "scipy", "matplotlib", "Jinja2"):
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = "not installed"
    versions["dpnc"] = __version__
    versions["python"] = platform.python_version()
    commit = _command_output(["git", "rev-parse", "HEAD"], cwd=repository)
    if commit is None:
        versions["git commit"] = f"unknown ({repository} is not a git work tree)"
    else:
        changes = _command_output(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repository)
        versions["git commit"] = commit + (" (with uncommitted changes)" if changes else "")
    return versions


@dataclass(frozen=True)
class ReportInputs:
    """Everything the report shows, read from the workflow's outputs."""

    fidelity: str
    calibration: Mapping[str, Any]
    fits: Mapping[str, pd.DataFrame]
    trend: pd.DataFrame
    traction: pd.DataFrame
    series: pd.DataFrame
    recommendation: Mapping[str, Any]
    vehicle_grouser_ratio: float
    config: Mapping[str, Any]
    versions: Mapping[str, str]
    fidelity_presets: pd.DataFrame
    fidelity_ladders: pd.DataFrame
    fidelity_seeds: pd.DataFrame
    fidelity_budget: Mapping[str, Any]
    figure_paths: Sequence[Path | str] = field(default_factory=tuple)
    calibration_trials: pd.DataFrame | None = None  # results/calibrate/trials.csv, if any
    calibrated_set: Mapping[str, Any] | None = None  # the set the study uses, if calibrated
    track_check: pd.DataFrame | None = None  # results/<fidelity>/track_check/track_check.csv
    convergence: tuple[pd.DataFrame, pd.DataFrame] | None = None  # validation/convergence's tables
    traction_intervals: pd.DataFrame | None = None  # traction/traction_intervals.csv (over seeds)
    influence_fit: Mapping[str, Any] | None = None  # influence/influence_fit.json
    # validation/convergence/operating_strength.csv and its line's JSON, if committed
    operating_strength: tuple[pd.DataFrame, Mapping[str, Any] | None] | None = None
    influence_traction: pd.DataFrame | None = None  # influence/traction_influence.csv

    def conclusions(self) -> list[Conclusion]:
        """The study's conclusions with whether each holds beyond the scatter (dpnc.conclusions)."""
        return study_conclusions(
            self.trend,
            self.fits["grouser_shear"],
            self.traction,
            self.recommendation,
            self.influence_fit,
            self.influence_traction,
        )


def render_report(
    inputs: ReportInputs,
    templates_dir: Path | str = REPORT_TEMPLATES_DIR,
    conclusions: Sequence[Conclusion] | None = None,
) -> str:
    """The report page as HTML text; figures are referenced by file name (next to the page).
    ``conclusions``: the inputs' (:meth:`ReportInputs.conclusions`), if already drawn."""
    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir)),
        undefined=jinja2.StrictUndefined,
        autoescape=True,
        keep_trailing_newline=True,
    )
    figures = report_figures(inputs.figure_paths, inputs.config)
    comparisons = paper_comparison(
        inputs.traction,
        inputs.series,
        inputs.fits["grouser_shear"],
        inputs.recommendation,
        inputs.vehicle_grouser_ratio,
    )
    tables = {
        "conclusions": [
            conclusions_report_table(inputs.conclusions() if conclusions is None else conclusions)
        ],
        "calibration": [
            calibration_table(inputs.calibration),
            *(
                [operating_strength_table(*inputs.operating_strength)]
                if inputs.operating_strength is not None
                else []
            ),
            *(
                [calibration_trials_table(inputs.calibration_trials, inputs.calibrated_set)]
                if inputs.calibration_trials is not None
                else []
            ),
        ],
        "fits": [
            *fits_tables(inputs.fits),
            trend_table(inputs.trend),
            *traction_split_table(inputs.trend, inputs.config["soil"]),
        ],
        "traction": [
            *(
                [traction_interval_table(inputs.traction_intervals)]
                if inputs.traction_intervals is not None
                else traction_tables(inputs.traction)
            ),
            recommendation_table(inputs.recommendation),
        ],
        "track_check": [
            track_check_report_table(
                inputs.track_check, inputs.config.get("traction", {}).get("law", "magic_formula")
            )
        ]
        if inputs.track_check is not None
        else [],
        "fidelity": fidelity_tables(
            inputs.fidelity_presets, inputs.fidelity_ladders, inputs.fidelity_seeds, inputs.fidelity_budget
        ),
        "convergence": convergence_tables(*inputs.convergence) if inputs.convergence is not None else [],
    }
    sections = [
        {
            "key": key,
            "title": title,
            "tables": tables.get(key, []),
            "figures": [figure for figure in figures if figure.section == key],
        }
        for key, title in SECTIONS.items()
    ]
    return environment.get_template(REPORT_TEMPLATE).render(
        fidelity=inputs.fidelity,
        vehicle=inputs.recommendation["vehicle"],
        sections=[section for section in sections if section["tables"] or section["figures"]],
        comparisons=comparisons,
        agreeing=sum(comparison.agrees for comparison in comparisons),
        config_text=yaml.safe_dump(dict(inputs.config), sort_keys=False),
        versions=inputs.versions,
    )


def write_report(inputs: ReportInputs, html_path: Path | str) -> list[Path]:
    """Write the page to ``html_path``, copy the figures next to it and write the conclusions'
    table there (``conclusions.csv``), each atomically.

    Returns the paths of the copied figures.
    """
    html_path = Path(html_path)
    conclusions = inputs.conclusions()
    html = render_report(inputs, conclusions=conclusions)
    with atomic_output(html_path.parent / CONCLUSIONS_FILE) as temporary:
        conclusions_table(conclusions).to_csv(temporary, index=False)
    copies = []
    for figure in inputs.figure_paths:
        copy = html_path.parent / Path(figure).name
        with atomic_output(copy) as temporary:
            shutil.copyfile(figure, temporary)
        copies.append(copy)
    with atomic_output(html_path) as temporary:
        temporary.write_text(html, encoding="utf-8")
    return copies
