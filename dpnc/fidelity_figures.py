"""The fidelity study's figure: error against CPU time, the Pareto front (top layer)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from dpnc.fidelity import SCENES, pareto_front  # noqa: E402
from dpnc.io import atomic_output  # noqa: E402

SCENE_TITLES = {"direct_shear": "direct shear", "grouser_shear": "grouser track shear"}
KNOB_MARKERS = {
    "radius_scale": "o",
    "shear_speed_m_s": "s",
    "local_damping": "^",
    "timestep_safety": "v",
    "precision": "D",
}
ERROR_FLOOR = 1e-4  # a reference level has no error; it is drawn on this floor of the log axis


def _failed(failure) -> bool:
    """A run's failure cell (empty, or NaN once read back from CSV, when it ran)."""
    return isinstance(failure, str) and bool(failure)


def plot_fidelity_pareto(
    ladders: pd.DataFrame, presets: pd.DataFrame, error_budget: float, path: os.PathLike | str
) -> None:
    """Per scene: the relative error (largest of tau_max, tau_res, K_omega) of every ladder level
    against its ladder's reference, and of every preset against the finest preset, over the
    run's CPU time; the Pareto front of the presets and the error budget."""
    figure, axes_row = plt.subplots(1, len(SCENES), figsize=(12, 4.6), squeeze=False)
    for axes, scene in zip(axes_row[0], SCENES):
        scene_ladders = ladders[ladders["scene"] == scene]
        failed = [
            f"{row.knob} {row.value}: {row.failure}"
            for row in scene_ladders.itertuples()
            if _failed(row.failure)
        ]
        scene_ladders = scene_ladders[~scene_ladders["failure"].map(_failed)]
        for knob, rows in scene_ladders.groupby("knob", sort=False):
            axes.plot(
                rows["cpu_time_s"],
                np.maximum(rows["error"], ERROR_FLOOR),
                KNOB_MARKERS.get(knob, "x") + "-",
                alpha=0.6,
                linewidth=0.8,
                label=f"ladder: {knob}",
            )
            for _, row in rows.iterrows():
                axes.annotate(
                    row["value"],
                    (row["cpu_time_s"], max(row["error"], ERROR_FLOOR)),
                    fontsize=6,
                    xytext=(3, 3),
                    textcoords="offset points",
                )
        scene_presets = presets[presets["scene"] == scene]
        failed += [
            f"preset {row.preset}: {row.failure}"
            for row in scene_presets.itertuples()
            if _failed(row.failure)
        ]
        scene_presets = scene_presets[~scene_presets["failure"].map(_failed)]
        errors = np.maximum(scene_presets["error"].to_numpy(), ERROR_FLOOR)
        axes.plot(scene_presets["cpu_time_s"], errors, "k*", markersize=12, label="presets")
        for (_, row), error in zip(scene_presets.iterrows(), errors):
            axes.annotate(
                row["preset"],
                (row["cpu_time_s"], error),
                fontsize=8,
                fontweight="bold",
                xytext=(5, -10),
                textcoords="offset points",
            )
        front = pareto_front(scene_presets["cpu_time_s"], errors)
        axes.step(
            scene_presets["cpu_time_s"].to_numpy()[front],
            errors[front],
            "k--",
            where="post",
            linewidth=1,
            label="Pareto front of the presets",
        )
        axes.axhline(
            error_budget, color="tab:red", linestyle=":", label=f"error budget {100 * error_budget:g} %"
        )
        axes.set_xscale("log")
        axes.set_yscale("log")
        axes.set_xlabel("CPU time of the run (s; grouser: with its bed)")
        axes.set_ylabel("relative error against the reference (-)")
        axes.set_title(f"{SCENE_TITLES[scene]}: error against cost")
        axes.grid(alpha=0.3, which="both")
        axes.legend(fontsize=7)
        if failed:
            axes.text(
                0.01,
                0.01,
                "failed (not drawn):\n" + "\n".join(failed),
                transform=axes.transAxes,
                fontsize=6,
                color="tab:red",
                va="bottom",
            )
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120)
    plt.close(figure)
