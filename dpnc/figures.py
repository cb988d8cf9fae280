"""Figures of the calibration (the top layer: it reads records from the layers below)."""

from __future__ import annotations

import os
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dpnc.calibration import CalibrationCheck  # noqa: E402
from dpnc.curves import (
    ShearCurve,  # noqa: E402
    moving_average,  # noqa: E402
)
from dpnc.intervals import t_interval  # noqa: E402
from dpnc.io import atomic_output  # noqa: E402


def plot_direct_shear_calibration(
    curves: Sequence[ShearCurve],
    normal_stresses_pa: Sequence[float],
    check: CalibrationCheck,
    peak_window: float,
    path: os.PathLike | str,
) -> None:
    """Paper Fig. 5: tau-j curves at each normal stress, and peaks against the envelope.

    Left: the recorded curves (thin) and their moving averages over ``peak_window`` (m, thick)
    with the peak marked; replicates of a normal stress share its colour.  Right: the peaks,
    the fitted Mohr-Coulomb line and the target line.
    """
    figure, (curve_axes, envelope_axes) = plt.subplots(1, 2, figsize=(11, 4.2))
    stresses = sorted(set(normal_stresses_pa))
    palette = dict(zip(stresses, plt.cm.viridis(np.linspace(0.0, 0.85, len(stresses)))))
    for curve, sigma in zip(curves, normal_stresses_pa):
        color = palette[sigma]
        j_mm = 1e3 * curve.shear_displacement
        smooth = moving_average(curve.shear_displacement, curve.shear_stress, peak_window)
        curve_axes.plot(j_mm, curve.shear_stress / 1e3, color=color, alpha=0.3, linewidth=0.7)
        curve_axes.plot(j_mm, smooth / 1e3, color=color, label=f"{sigma / 1e3:g} kPa ({curve.name})")
        peak = int(np.argmax(smooth))
        curve_axes.plot(j_mm[peak], smooth[peak] / 1e3, "o", color=color)
    curve_axes.set_xlabel("shear displacement j (mm)")
    curve_axes.set_ylabel("shear stress tau (kPa)")
    curve_axes.set_title(f"Direct shear (stationary half; moving average {1e3 * peak_window:g} mm)")
    curve_axes.legend(title="normal stress", fontsize=7)
    curve_axes.grid(alpha=0.3)

    fit = check.fit
    sigma_line = np.linspace(0.0, 1.1 * max(normal_stresses_pa), 50)
    envelope_axes.plot(
        np.array(fit.normal_stresses) / 1e3, np.array(fit.peak_stresses) / 1e3, "ko", label="DEM peaks"
    )
    envelope_axes.plot(
        sigma_line / 1e3,
        fit.shear_strength(sigma_line) / 1e3,
        "k-",
        label=f"fit: c = {fit.cohesion / 1e3:.2f} kPa, phi = {fit.friction_angle_deg:.2f} deg",
    )
    target = check.target_cohesion + sigma_line * np.tan(np.radians(check.target_friction_angle_deg))
    envelope_axes.plot(
        sigma_line / 1e3,
        target / 1e3,
        "r--",
        label=f"target: c = {check.target_cohesion / 1e3:.2f} kPa, "
        f"phi = {check.target_friction_angle_deg:.2f} deg",
    )
    envelope_axes.set_xlabel("normal stress sigma (kPa)")
    envelope_axes.set_ylabel("peak shear stress (kPa)")
    verdict = "within" if check.within_tolerance else "outside"
    envelope_axes.set_title(f"Mohr-Coulomb envelope ({verdict} tolerance)")
    envelope_axes.set_xlim(left=0.0)
    envelope_axes.set_ylim(bottom=0.0)
    envelope_axes.legend(fontsize=8)
    envelope_axes.grid(alpha=0.3)
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120)
    plt.close(figure)


def plot_grouser_trend(
    curves: Sequence[ShearCurve],
    ratios: Sequence[float],
    features,
    peak_window: float,
    path: os.PathLike | str,
) -> None:
    """Paper Fig. 7: track-shear curves per lambda, and tau_max, tau_res, K_omega against lambda.

    ``features`` are :class:`dpnc.curves.CurveFeatures`, one per curve (model scale, SI), e.g.
    from Wong's hump law fitted to each curve as in the paper. Several curves of one lambda (one
    per packing seed) share its colour; the trend shows their mean with the
    :func:`dpnc.intervals.t_interval` over them as error bars.
    """
    figure, (curve_axes, stress_axes) = plt.subplots(1, 2, figsize=(11, 4.2))
    distinct = sorted(set(ratios))
    palette = dict(zip(distinct, plt.cm.plasma(np.linspace(0.0, 0.85, len(distinct)))))
    labelled = set()
    for curve, ratio in zip(curves, ratios):
        smooth = moving_average(curve.shear_displacement, curve.shear_stress, peak_window)
        label = None if ratio in labelled else f"lambda = {ratio:g}"
        labelled.add(ratio)
        curve_axes.plot(
            1e3 * curve.shear_displacement, smooth / 1e3, color=palette[ratio], label=label, linewidth=1.0
        )
    curve_axes.set_xlabel("plate displacement j (mm, model scale)")
    curve_axes.set_ylabel("shear stress tau (kPa)")
    curve_axes.set_title(f"Grouser track shear (moving average {1e3 * peak_window:g} mm)")
    curve_axes.legend(fontsize=7, ncol=2)
    curve_axes.grid(alpha=0.3)

    def trend(values):
        """Per distinct lambda: the mean over its curves and the interval's half-widths."""
        means, below, above = [], [], []
        for ratio in distinct:
            mean, low, high = t_interval([value for value, r in zip(values, ratios) if r == ratio])
            means.append(mean)
            below.append(0.0 if np.isnan(low) else mean - low)
            above.append(0.0 if np.isnan(high) else high - mean)
        return np.array(means), np.array([below, above])

    for values, marker, label in (
        ([feature.peak_shear_stress / 1e3 for feature in features], "o-", "tau_max"),
        ([feature.residual_shear_stress / 1e3 for feature in features], "s-", "tau_res"),
    ):
        mean, error = trend(values)
        stress_axes.errorbar(distinct, mean, yerr=error, fmt=marker, capsize=3, label=label)
    stress_axes.set_xlabel("grouser ratio lambda = h/b")
    stress_axes.set_ylabel("shear stress (kPa)")
    stress_axes.grid(alpha=0.3)
    modulus_axes = stress_axes.twinx()
    mean, error = trend([1e3 * feature.displacement_at_peak for feature in features])
    modulus_axes.errorbar(
        distinct, mean, yerr=error, fmt="^--", color="tab:green", capsize=3, label="K_omega"
    )
    modulus_axes.set_ylabel("K_omega (mm, model scale)")
    handles = stress_axes.get_legend_handles_labels()
    more = modulus_axes.get_legend_handles_labels()
    stress_axes.legend(handles[0] + more[0], handles[1] + more[1], fontsize=8)
    seeds = max(list(ratios).count(ratio) for ratio in distinct)
    stress_axes.set_title(
        "Trend with lambda" + (f" (mean of {seeds} seeds, 95 % interval)" if seeds > 1 else "")
    )
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120)
    plt.close(figure)
