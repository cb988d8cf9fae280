"""Figures of the shear influence range (paper Fig. 15, 16) and its effect on the traction."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dpnc.influence import DisplacementField, InfluenceFit
from dpnc.io import atomic_output


def _new_figure(width_in: float, height_in: float, rows: int = 1, columns: int = 1):
    figure = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False)


def _save(figure: Figure, path: os.PathLike | str) -> None:
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=150)


def plot_displacement_fields(
    fields: Sequence[DisplacementField], lengths: Sequence[float], threshold: float, path: os.PathLike | str
) -> None:
    """Paper Fig. 15: the discs coloured by ``|displacement|`` (mm) at each shear displacement.

    One panel per field, stacked; the pushing (upper-left) wall's face, the shear plane and the
    far edge of the influence zone ``wall + l(j)`` are marked. Colours are clipped at ``j``.
    """
    width_in = 10.0
    figure, axes = _new_figure(width_in, 2.2 * len(fields) + 0.6, rows=len(fields))
    span_mm = 1e3 * max(field.box_length + field.shear_displacement for field in fields)
    points_per_mm = 0.8 * width_in * 72.0 / span_mm  # the axes take about 80 % of the width
    for panel, field, length in zip(axes[:, 0], fields, lengths):
        j_mm = 1e3 * field.shear_displacement
        dots = panel.scatter(
            1e3 * field.position[:, 0],
            1e3 * field.position[:, 1],
            c=1e3 * field.magnitude,
            s=(2e3 * field.radius * points_per_mm) ** 2,  # discs to scale
            cmap=colormaps["viridis"],
            vmin=0.0,
            vmax=j_mm,
            linewidths=0,
        )
        panel.axhline(1e3 * field.shear_plane, color="0.4", linewidth=0.8, linestyle=":")
        panel.axvline(1e3 * field.wall_x, color="k", linewidth=1.0)
        panel.axvline(
            1e3 * (field.wall_x + length),
            color="tab:red",
            linewidth=1.2,
            linestyle="--",
            label=f"l = {1e3 * length:.1f} mm (|d| >= {threshold:g} j, upper half)",
        )
        panel.set_aspect("equal")
        panel.set_title(f"j = {j_mm:.2f} mm", fontsize=9, loc="left")
        panel.set_ylabel("y (mm)")
        panel.legend(loc="upper right", fontsize=7)
        figure.colorbar(dots, ax=panel, label="|displacement| (mm)", shrink=0.9)
    axes[-1, 0].set_xlabel("x (mm)")
    _save(figure, path)


def plot_influence_length(
    lengths: pd.DataFrame, fit: InfluenceFit, box_length: float, path: os.PathLike | str
) -> None:
    """Paper Fig. 16: the influence length ``l`` against ``j``, with the saturation fit."""
    figure, axes = _new_figure(5.5, 4.0)
    panel = axes[0, 0]
    j = lengths["shear_displacement_m"].to_numpy()
    panel.plot(1e3 * j, 1e3 * lengths["influence_length_m"], "o", color="k", label="DEM field")
    smooth = np.linspace(0.0, 1.1 * j.max(), 200)
    label = f"l_max (1 - exp(-j / j_l)): l_max = {1e3 * fit.l_max:.1f} mm, j_l = {1e3 * fit.j_l:.2f} mm" + (
        "" if fit.saturated else " (no plateau seen)"
    )
    panel.plot(1e3 * smooth, 1e3 * fit(smooth), color="tab:blue", label=label)
    panel.axhline(1e3 * box_length, color="0.5", linestyle=":", label="box length")
    panel.set_xlabel("shear displacement j (mm)")
    panel.set_ylabel("influence length l (mm)")
    panel.set_ylim(bottom=0.0)
    panel.legend(fontsize=7)
    _save(figure, path)


def plot_influence_traction(table: pd.DataFrame, path: os.PathLike | str) -> None:
    """Mean dynamic traction against lambda, without (solid) and with (dashed) the influence
    range, one colour per slip; right: the relative change."""
    figure, axes = _new_figure(10.0, 4.0, columns=2)
    force_panel, change_panel = axes[0]
    slips = sorted(table["slip"].unique())
    colors = colormaps["viridis"](np.linspace(0.0, 0.9, len(slips)))
    for slip, color in zip(slips, colors):
        rows = table[table["slip"] == slip].sort_values("grouser_ratio")
        force_panel.plot(
            rows["grouser_ratio"],
            rows["mean_n"] / 1e3,
            "-o",
            color=color,
            markersize=3,
            label=f"i = {slip:g}",
        )
        force_panel.plot(
            rows["grouser_ratio"], rows["mean_influence_n"] / 1e3, "--s", color=color, markersize=3
        )
        change_panel.plot(
            rows["grouser_ratio"],
            100 * rows["influence_change"],
            "-o",
            color=color,
            markersize=3,
            label=f"i = {slip:g}",
        )
    force_panel.set_xlabel("grouser ratio lambda = h / b")
    force_panel.set_ylabel("period-mean Fd (kN)")
    force_panel.set_title("solid: whole segment sheared; dashed: influence range", fontsize=9)
    force_panel.legend(fontsize=7, ncol=2)
    change_panel.axhline(0.0, color="0.5", linewidth=0.8)
    change_panel.set_xlabel("grouser ratio lambda = h / b")
    change_panel.set_ylabel("Fd with / without influence range - 1 (%)")
    _save(figure, path)
