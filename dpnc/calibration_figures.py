"""The calibration history figure (top layer)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from dpnc.io import atomic_output  # noqa: E402

STAGE_STYLES = {
    "explore": ("tab:blue", "o"),
    "confirm": ("tab:orange", "s"),
    "refine": ("tab:green", "D"),
    "resolve": ("tab:red", "^"),
}


def plot_calibration_history(
    trials: pd.DataFrame, config: Mapping[str, Any], path: os.PathLike | str
) -> None:
    """c and phi of every trial against its number, coloured by stage, with the goal bands."""
    soil, goal = config["soil"], config["calibrate"]
    figure, (cohesion_axes, friction_axes) = plt.subplots(1, 2, figsize=(11, 4))
    targets = (
        (
            cohesion_axes,
            "cohesion_kpa",
            soil["cohesion_kpa"],
            goal["cohesion_tolerance"] * soil["cohesion_kpa"],
            "cohesion c (kPa)",
        ),
        (
            friction_axes,
            "friction_angle_deg",
            soil["friction_angle_deg"],
            goal["friction_angle_tolerance_deg"],
            "friction angle phi (deg)",
        ),
    )
    ok = trials[trials["status"] == "ok"]
    failed = trials[trials["status"] != "ok"]
    for axes, column, target, band, label in targets:
        axes.axhspan(target - band, target + band, color="0.85", label="goal")
        axes.axhline(target, color="k", linewidth=0.8, label="target")
        for stage, rows in ok.groupby("stage", sort=False):
            color, marker = STAGE_STYLES.get(stage, ("0.4", "x"))
            axes.plot(
                rows["trial"],
                rows[column],
                marker,
                color=color,
                label=f"{stage} ({rows['fidelity'].iloc[0]})",
            )
        if not failed.empty:
            axes.plot(failed["trial"], [axes.get_ylim()[0]] * len(failed), "rx", label="failed")
        axes.set_xlabel("trial")
        axes.set_ylabel(label)
        axes.grid(alpha=0.3)
    cohesion_axes.legend(fontsize=7)
    cohesion_axes.set_title("Calibration history: cohesion")
    friction_axes.set_title("Calibration history: friction angle")
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120)
    plt.close(figure)
