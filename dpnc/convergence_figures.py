"""The convergence study's figure: tau_max, tau_res and K_omega against the inertial number (speed
ladder) and against the shear damping (damping ladder), seed scatter as error bars."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from dpnc.convergence import QUANTITIES  # noqa: E402
from dpnc.io import atomic_output  # noqa: E402

QUANTITY_LABELS = {
    "tau_max_pa": ("tau_max, kPa", 1e-3),
    "tau_res_pa": ("tau_res, kPa", 1e-3),
    "k_omega_m": ("K_omega, mm", 1e3),
}


def plot_convergence(ladders: pd.DataFrame, extrapolation: pd.DataFrame, path: os.PathLike | str) -> None:
    """Two rows of panels per quantity: against the inertial number on the speed ladder (with
    the extrapolated q0 at the left edge, if fitted) and against the damping on the damping
    ladder; one line per case."""
    cases = list(dict.fromkeys(ladders["case"]))
    figure, axes = plt.subplots(2, len(QUANTITIES), figsize=(4.4 * len(QUANTITIES), 8), squeeze=False)
    colours = plt.get_cmap("tab10")
    for column, quantity in enumerate(QUANTITIES):
        label, scale = QUANTITY_LABELS[quantity]
        for index, case in enumerate(cases):
            colour = colours(index % 10)
            for row, ladder, x_name in (
                (0, "speed", "inertial_number"),
                (1, "damping", "shear_local_damping"),
            ):
                rungs = ladders[(ladders["case"] == case) & (ladders["ladder"] == ladder)]
                rungs = rungs[np.isfinite(rungs[f"{quantity}_mean"])]
                if rungs.empty:
                    continue
                errors = np.nan_to_num(rungs[f"{quantity}_std"].to_numpy(dtype=float)) * scale
                axes[row][column].errorbar(
                    rungs[x_name],
                    rungs[f"{quantity}_mean"] * scale,
                    yerr=errors,
                    marker="o",
                    capsize=3,
                    color=colour,
                    label=case,
                )
            fit = extrapolation[(extrapolation["case"] == case) & (extrapolation["quantity"] == quantity)]
            if not fit.empty and "q0" in fit and np.isfinite(fit["q0"].iloc[0]):
                speed = ladders[(ladders["case"] == case) & (ladders["ladder"] == "speed")]
                least = float(speed["inertial_number"].min())
                axes[0][column].errorbar(
                    [0.5 * least],
                    [fit["q0"].iloc[0] * scale],
                    yerr=[np.nan_to_num(fit["q0_std"].iloc[0]) * scale],
                    marker="*",
                    markersize=11,
                    color=colour,
                    linestyle="none",
                )
        axes[0][column].set_xscale("log")
        axes[0][column].set_xlabel("inertial number I (star: extrapolated q0)")
        axes[1][column].set_xlabel("local damping while shearing")
        for row in (0, 1):
            axes[row][column].set_ylabel(label)
            axes[row][column].grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7)
    figure.suptitle("Convergence: seed means with their standard deviation")
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=110, format="png")
    plt.close(figure)
