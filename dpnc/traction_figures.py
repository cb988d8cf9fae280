"""Figures of the traction study: paper Fig. 11, 12, 13 and the traction-slip curves.

All figures are drawn from the two tables of :mod:`dpnc.traction` (so they can be redrawn from
the CSV files the workflow writes):

* ``table`` -- :func:`dpnc.traction.traction_table`, one row per curve and slip;
* ``series`` -- :func:`dpnc.traction.traction_series`, ``Fd`` per curve, slip and phase.

Forces are shown in kN and time as ``t / T`` (grouser periods); the data stays in SI until
drawn. The period is repeated ``periods`` times, as in the paper's figures. Figures are drawn on
:class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot, no display) and written
atomically.
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dpnc.io import atomic_output

__all__ = [
    "representative_slip",
    "plot_static_and_dynamic",
    "plot_periodicity",
    "plot_fluctuation_boxes",
    "plot_traction_slip",
]

_KN_PER_N = 1e-3
_DEFAULT_PERIODS = 3


def _new_figure(width_in: float, height_in: float) -> Figure:
    figure = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, path: os.PathLike | str) -> None:
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=150)


def _viridis(count: int) -> np.ndarray:
    """``count`` colours from viridis, dark (small grouser ratio) to light."""
    return colormaps["viridis"](np.linspace(0.0, 0.9, max(count, 1)))


def _curves_by_ratio(frame: pd.DataFrame) -> list[tuple[str, float]]:
    """(curve, grouser ratio) pairs sorted by grouser ratio."""
    pairs = frame.groupby("curve", sort=False)["grouser_ratio"].first()
    return sorted(pairs.items(), key=lambda pair: pair[1])


def _repeated_periods(one_period: pd.DataFrame, periods: int) -> tuple[np.ndarray, np.ndarray]:
    """``t / T`` and ``Fd`` over ``periods`` periods, closing the last one at ``t = periods T``."""
    ordered = one_period.sort_values("period_fraction")
    fraction = ordered["period_fraction"].to_numpy()
    force = ordered["force_n"].to_numpy()
    time = np.concatenate([fraction + period for period in range(periods)] + [[float(periods)]])
    values = np.concatenate([np.tile(force, periods), force[:1]])
    return time, values


def representative_slip(table: pd.DataFrame) -> float:
    """The study slip nearest the median of the table's slips (used by Fig. 12 and 13)."""
    slips = np.sort(table["slip"].unique())
    return float(slips[np.argmin(np.abs(slips - np.median(slips)))])


def _select_slip(frame: pd.DataFrame, slip: float) -> pd.DataFrame:
    selected = frame[np.isclose(frame["slip"], slip, rtol=0.0, atol=1e-12)]
    if selected.empty:
        raise ValueError(f"slip {slip:g} is not in the table; slips: {sorted(frame['slip'].unique())}")
    return selected


def plot_static_and_dynamic(
    series: pd.DataFrame, curve: str, path: os.PathLike | str, periods: int = _DEFAULT_PERIODS
) -> None:
    """Paper Fig. 11: ``Fd(t)`` (eq. 4) against the static ``Fs`` (eq. 3) for one curve.

    Parameters
    ----------
    series : pandas.DataFrame
        :func:`dpnc.traction.traction_series`.
    curve : str
        The curve (grouser ratio) to show, e.g. the one nearest the vehicle's own ratio.
    path : path-like
        Output image.
    periods : int, optional
        Grouser periods to draw (default 3).
    """
    selected = series[series["curve"] == curve]
    if selected.empty:
        raise ValueError(f"curve {curve!r} is not in the series")
    ratio = float(selected["grouser_ratio"].iloc[0])
    figure = _new_figure(7.5, 4.5)
    axes = figure.subplots()
    slips = sorted(selected["slip"].unique())
    for slip, color in zip(slips, _viridis(len(slips))):
        one = selected[selected["slip"] == slip]
        time, force = _repeated_periods(one, periods)
        static = float(one["static_n"].iloc[0])
        axes.plot(time, force * _KN_PER_N, color=color, label=f"Fd, i = {slip:g}")
        axes.axhline(static * _KN_PER_N, color=color, linestyle="--", linewidth=0.9)
    axes.plot([], [], color="0.3", linestyle="--", label="Fs (eq. 3)")
    axes.set_xlabel("time t / T (grouser periods)")
    axes.set_ylabel("traction (kN)")
    axes.set_xlim(0.0, periods)
    axes.set_title(f"Static and dynamic traction, {curve} (λ = {ratio:.2g})")
    axes.legend(fontsize="small", ncol=2)
    axes.grid(alpha=0.3)
    _save(figure, path)


def plot_periodicity(
    series: pd.DataFrame,
    table: pd.DataFrame,
    path: os.PathLike | str,
    slip: float | None = None,
    periods: int = _DEFAULT_PERIODS,
) -> None:
    """Paper Fig. 12: ``Fd(t) / Fs`` over several periods per grouser ratio, and mean ``Fd / Fs``.

    Left: ``Fd(t) / Fs`` at one slip, one line per curve. Right: the period mean ``Fd / Fs``
    against the grouser ratio, one line per slip.

    Parameters
    ----------
    series, table : pandas.DataFrame
        :func:`dpnc.traction.traction_series` and :func:`dpnc.traction.traction_table`.
    path : path-like
        Output image.
    slip : float, optional
        Slip of the left panel; default :func:`representative_slip`.
    periods : int, optional
        Grouser periods to draw (default 3).
    """
    slip = representative_slip(table) if slip is None else slip
    at_slip = _select_slip(series, slip)
    figure = _new_figure(12.0, 4.5)
    time_axes, ratio_axes = figure.subplots(1, 2)
    curves = _curves_by_ratio(at_slip)
    for (curve, ratio), color in zip(curves, _viridis(len(curves))):
        one = at_slip[at_slip["curve"] == curve]
        time, force = _repeated_periods(one, periods)
        time_axes.plot(time, force / float(one["static_n"].iloc[0]), color=color, label=f"λ = {ratio:.2g}")
    time_axes.axhline(1.0, color="0.3", linestyle="--", linewidth=0.9)
    time_axes.set_xlabel("time t / T (grouser periods)")
    time_axes.set_ylabel("Fd(t) / Fs")
    time_axes.set_xlim(0.0, periods)
    time_axes.set_title(f"Periodicity of the dynamic traction, i = {slip:g}")
    time_axes.legend(fontsize="x-small", ncol=2)
    time_axes.grid(alpha=0.3)

    slips = sorted(table["slip"].unique())
    for each_slip, color in zip(slips, _viridis(len(slips))):
        rows = table[table["slip"] == each_slip].sort_values("grouser_ratio")
        ratio_axes.plot(
            rows["grouser_ratio"], rows["ratio"], marker="o", color=color, label=f"i = {each_slip:g}"
        )
    ratio_axes.axhline(1.0, color="0.3", linestyle="--", linewidth=0.9)
    ratio_axes.set_xlabel("grouser ratio λ = h / b")
    ratio_axes.set_ylabel("period mean Fd / Fs")
    ratio_axes.set_title("Dynamic over static traction")
    ratio_axes.legend(fontsize="x-small", ncol=2)
    ratio_axes.grid(alpha=0.3)
    _save(figure, path)


def plot_fluctuation_boxes(
    table: pd.DataFrame,
    path: os.PathLike | str,
    slip: float | None = None,
    fluctuation_limit: float | None = None,
) -> None:
    """Paper Fig. 13: box plot of ``Fd`` over one period per grouser ratio, at one slip.

    Boxes span the quartiles with the median; whiskers reach the period's minimum and maximum
    (no outliers: the force is a deterministic periodic signal). Each box is labelled with its
    fluctuation ``(max - min) / mean``; boxes above ``fluctuation_limit`` are hatched.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`dpnc.traction.traction_table`.
    path : path-like
        Output image.
    slip : float, optional
        Slip to show; default :func:`representative_slip`.
    fluctuation_limit : float, optional
        The design limit on the fluctuation (config ``traction.fluctuation_limit``).
    """
    slip = representative_slip(table) if slip is None else slip
    rows = _select_slip(table, slip).sort_values("grouser_ratio")
    statistics = [
        {
            "label": f"{row.grouser_ratio:.2g}",
            "whislo": row.min_n * _KN_PER_N,
            "q1": row.q1_n * _KN_PER_N,
            "med": row.median_n * _KN_PER_N,
            "q3": row.q3_n * _KN_PER_N,
            "whishi": row.max_n * _KN_PER_N,
            "mean": row.mean_n * _KN_PER_N,
        }
        for row in rows.itertuples()
    ]
    figure = _new_figure(max(6.0, 0.7 * len(statistics) + 2.0), 4.5)
    axes = figure.subplots()
    boxes = axes.bxp(statistics, showmeans=True, showfliers=False, patch_artist=True)
    for box, row, color in zip(boxes["boxes"], rows.itertuples(), _viridis(len(statistics))):
        box.set_facecolor(color)
        box.set_alpha(0.6)
        if fluctuation_limit is not None and row.fluctuation > fluctuation_limit:
            box.set_hatch("//")
    for position, row in enumerate(rows.itertuples(), start=1):
        axes.annotate(
            f"{100.0 * row.fluctuation:.1f} %",
            (position, row.max_n * _KN_PER_N),
            textcoords="offset points",
            xytext=(0, 4),
            ha="center",
            fontsize="x-small",
        )
    limit_text = (
        "" if fluctuation_limit is None else (f"; hatched: fluctuation > {100.0 * fluctuation_limit:g} %")
    )
    axes.set_xlabel("grouser ratio λ = h / b")
    axes.set_ylabel("dynamic traction Fd over one period (kN)")
    axes.set_title(f"Fluctuation of the dynamic traction, i = {slip:g}{limit_text}", fontsize="medium")
    axes.grid(alpha=0.3, axis="y")
    _save(figure, path)


def plot_traction_slip(table: pd.DataFrame, path: os.PathLike | str) -> None:
    """Traction-slip curves: ``Fs`` (eq. 3) and the ``Fd`` period mean and range per curve.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`dpnc.traction.traction_table`.
    path : path-like
        Output image.
    """
    figure = _new_figure(7.5, 4.8)
    axes = figure.subplots()
    curves = _curves_by_ratio(table)
    for (curve, ratio), color in zip(curves, _viridis(len(curves))):
        rows = table[table["curve"] == curve].sort_values("slip")
        axes.fill_between(
            rows["slip"],
            rows["min_n"] * _KN_PER_N,
            rows["max_n"] * _KN_PER_N,
            color=color,
            alpha=0.15,
            linewidth=0,
        )
        axes.plot(
            rows["slip"],
            rows["mean_n"] * _KN_PER_N,
            color=color,
            marker="o",
            markersize=3,
            label=f"λ = {ratio:.2g}",
        )
        axes.plot(rows["slip"], rows["static_n"] * _KN_PER_N, color=color, linestyle="--", linewidth=0.9)
    axes.plot([], [], color="0.3", linestyle="--", label="Fs (eq. 3)")
    axes.set_xlabel("slip i")
    axes.set_ylabel("traction (kN)")
    axes.set_xlim(left=0.0)
    axes.set_ylim(bottom=0.0)
    axes.set_title("Traction against slip: Fd period mean (band: min-max) and Fs")
    axes.legend(fontsize="x-small", ncol=2)
    axes.grid(alpha=0.3)
    _save(figure, path)
