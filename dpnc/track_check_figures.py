"""The track check's figure: DEM traction series over eq. 4's (like the paper's Fig. 12)."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dpnc.io import atomic_output
from dpnc.track_check import TrackSeries, mean_cycle_at_rows, model_series
from dpnc.traction import ShearLaw


def plot_track_check(
    cases: Sequence[tuple[TrackSeries, ShearLaw]],
    table: pd.DataFrame,
    path: os.PathLike | str,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> None:
    """One panel per case: the DEM traction against time (start-up shaded), its mean cycle over
    the steady periods (what the periodicity test and the Coulomb check read), eq. 4's ``Fd``
    over the same phases (with the influence range if given), ``Fs`` and the Coulomb limit."""
    columns = min(3, len(cases))
    rows = -(-len(cases) // columns)
    figure = Figure(figsize=(4.6 * columns, 3.2 * rows), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, columns, squeeze=False)
    by_case = table.set_index("case")
    for panel, (series, law) in zip(axes.ravel(), cases):
        frame = series.frame
        time_ms = 1e3 * frame["time_s"].to_numpy()
        row = by_case.loc[series.name]
        start_up_end = 1e3 * series.pitches_in_contact * series.spacing / series.track_speed
        panel.axvspan(0.0, start_up_end, color="0.92", label="start-up")
        panel.plot(time_ms, frame["traction_n"], color="tab:blue", linewidth=1.2, label="DEM")
        steady = series.steady
        phase = steady["unrolled_phase_m"].to_numpy()
        steady_ms = 1e3 * steady["time_s"].to_numpy()
        panel.plot(
            steady_ms,
            mean_cycle_at_rows(series).to_numpy(),
            color="navy",
            linewidth=1.6,
            label="DEM mean cycle",
        )
        panel.plot(
            steady_ms, model_series(law, series, phase), color="tab:orange", linewidth=1.2, label="eq. 4"
        )
        if influence_length is not None:
            panel.plot(
                steady_ms,
                model_series(law, series, phase, influence_length),
                color="tab:green",
                linewidth=1.0,
                linestyle="--",
                label="eq. 4 with l(j)",
            )
        panel.axhline(row["static_n"], color="k", linewidth=0.8, linestyle=":", label="Fs")
        panel.axhline(
            row["coulomb_limit_n"], color="tab:red", linewidth=0.8, linestyle="-.", label="A c + W tan(phi)"
        )
        panel.set_title(
            f"lambda {series.ratio:g}, slip {series.slip:g}: DEM/eq. 4 "
            f"{1 + row['dem_over_model']:.2f}, periodic p {row['dem_periodicity_p']:.2g} "
            f"({row['dem_steady_periods']} periods)",
            fontsize=9,
        )
        panel.set_xlabel("time t (ms, model scale)")
        panel.set_ylabel("traction (N per disc layer)")
        panel.grid(alpha=0.3)
    for panel in axes.ravel()[len(cases) :]:
        panel.set_visible(False)
    axes[0, 0].legend(fontsize=7)
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=130)
