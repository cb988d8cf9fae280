"""Figures of the shear-law fits: paper Fig. 8 (classical laws) and Fig. 9 (Magic Formula).

Each figure has one panel per curve (a grouser ratio or a normal stress): the DEM data as
points, the fitted laws as lines, R^2 in the legend. Axes show shear displacement in mm and
shear stress in kPa; the data and fits stay in SI until they are drawn.

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, without
pyplot, so no display and no global state is involved. Files are written atomically
(:func:`dpnc.io.atomic_output`): a reader never sees a half-written figure.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from dpnc.fitting import FitResult
from dpnc.io import atomic_output
from dpnc.laws import LAWS

__all__ = [
    "CLASSICAL_LAWS",
    "plot_fits",
    "plot_classical_fits",
    "plot_magic_formula_fits",
]

CLASSICAL_LAWS = ("janosi_hanamoto", "wong_peak", "wong_hump")
"""The land-soil laws of the paper's Fig. 8 (eq. 5-7)."""

_MM_PER_M = 1e3
_KPA_PER_PA = 1e-3
_PANEL_SIZE_IN = (4.0, 3.0)
_MAX_COLUMNS = 3
_CURVE_POINTS = 400
_LAW_STYLES = {
    "janosi_hanamoto": {"color": "tab:blue", "linestyle": "--"},
    "wong_peak": {"color": "tab:green", "linestyle": "-."},
    "wong_hump": {"color": "tab:orange", "linestyle": ":"},
    "magic_formula": {"color": "tab:red", "linestyle": "-"},
}


def plot_fits(
    curves: Mapping[str, tuple[ArrayLike, ArrayLike]],
    fits: Mapping[str, Mapping[str, FitResult]],
    laws: Sequence[str],
    title: str,
) -> Figure:
    """A figure with one panel per curve: the data and the fits of ``laws``.

    Parameters
    ----------
    curves : mapping of str to (array_like, array_like)
        Curve name to ``(j, tau)``, shear displacement in m and shear stress in Pa.
    fits : mapping of str to mapping of str to FitResult
        Curve name to its fits keyed by law name (as :func:`dpnc.fitting.fit_curves` returns).
    laws : sequence of str
        The laws to draw, by function name.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not curves:
        raise ValueError("no curves to plot")
    missing = [(name, law) for name in curves for law in laws if law not in fits.get(name, {})]
    if missing:
        raise ValueError(f"no fit for (curve, law) {missing}")
    n_columns = min(_MAX_COLUMNS, len(curves))
    n_rows = math.ceil(len(curves) / n_columns)
    figure = Figure(figsize=(_PANEL_SIZE_IN[0] * n_columns, _PANEL_SIZE_IN[1] * n_rows), layout="constrained")
    FigureCanvasAgg(figure)
    axes_grid = figure.subplots(n_rows, n_columns, squeeze=False)
    for axes, (curve_name, (j, tau)) in zip(axes_grid.flat, curves.items()):
        j = np.asarray(j, dtype=float)
        tau = np.asarray(tau, dtype=float)
        axes.plot(
            j * _MM_PER_M,
            tau * _KPA_PER_PA,
            linestyle="none",
            marker=".",
            markersize=3,
            color="0.55",
            label="DEM",
        )
        smooth_j = np.linspace(0.0, j.max(), _CURVE_POINTS)
        for law in laws:
            fit = fits[curve_name][law]
            axes.plot(
                smooth_j * _MM_PER_M,
                fit.evaluate(smooth_j) * _KPA_PER_PA,
                label=f"{LAWS[law].label} ({LAWS[law].equation}), $R^2$ = {fit.r2:.2f}",
                **_LAW_STYLES[law],
            )
        axes.set_title(curve_name)
        axes.set_xlabel("shear displacement j (mm)")
        axes.set_ylabel("shear stress τ (kPa)")
        axes.set_xlim(left=0.0)
        axes.legend(fontsize="small")
    for unused_axes in axes_grid.flat[len(curves) :]:
        unused_axes.set_visible(False)
    figure.suptitle(title)
    return figure


def _save(figure: Figure, path: os.PathLike | str) -> None:
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=150)


def plot_classical_fits(
    curves: Mapping[str, tuple[ArrayLike, ArrayLike]],
    fits: Mapping[str, Mapping[str, FitResult]],
    path: os.PathLike | str,
) -> None:
    """Paper Fig. 8: Janosi-Hanamoto, Wong peak and Wong hump fits against the data."""
    figure = plot_fits(curves, fits, CLASSICAL_LAWS, "Classical shear laws fitted to the DEM data")
    _save(figure, path)


def plot_magic_formula_fits(
    curves: Mapping[str, tuple[ArrayLike, ArrayLike]],
    fits: Mapping[str, Mapping[str, FitResult]],
    path: os.PathLike | str,
) -> None:
    """Paper Fig. 9: the Magic Formula fit against the data, written to ``path``."""
    figure = plot_fits(curves, fits, ("magic_formula",), "Magic Formula fitted to the DEM data")
    _save(figure, path)
