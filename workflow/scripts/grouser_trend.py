"""tau_max, tau_res and K_omega of each lambda's track-shear curve, and Fig. 7 (Snakemake script).

As in the paper, the three come from Wong's hump law (eq. 7) fitted to the curve: tau_max,
tau_res = Kr tau_max and K_omega = Kw.  The peak and residual read off the raw curve (moving
average) stand beside them. Every lambda runs on each packing seed's bed: ``table`` has a row
per curve (lambda and seed), ``intervals`` per lambda the mean over the seeds, their scatter and
interval (:func:`dpnc.intervals.per_lambda_intervals`); Fig. 7 shows the means with the interval.
"""

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from dpnc.curves import (
    CurveFeatures,
    curve_features,
    displacement_at_curve_peak,
    moving_average,
    read_curve,
    read_scene_summary,
)
from dpnc.figures import plot_grouser_trend
from dpnc.fitting import law_params_from_row, read_fits_table
from dpnc.intervals import per_lambda_intervals
from dpnc.io import atomic_output, configure_logging

TREND_QUANTITIES = (
    "tau_max_pa",
    "tau_res_pa",
    "k_omega_m",
    "curve_peak_pa",
    "curve_residual_pa",
    "tip_plane_shear_at_peak_pa",
    "tip_plane_normal_at_peak_pa",
)

CURVE_COLUMNS = (
    "shear_displacement_m",
    "shear_stress_pa",
    "tip_plane_shear_stress_pa",
    "tip_plane_normal_stress_pa",
)


def mean_near(curve, column: str, displacement: float, window: float) -> float:
    """A curve's ``column`` at ``displacement`` (a row's), averaged as the raw peak is read: the
    moving average over ``window`` (:func:`dpnc.curves.moving_average`)."""
    smooth = moving_average(curve.shear_displacement, curve.columns[column], window)
    return float(smooth[int(np.argmin(np.abs(curve.shear_displacement - displacement)))])


def main(snakemake):
    configure_logging(snakemake.log[0])
    window = 1e-3 * snakemake.params.peak_window_mm
    # each curve's scene summary (the JSON beside it, an input too) says what the scene was (its
    # lambda, grouser height and spacing) and how many rows it wrote
    summaries = {
        Path(path).stem: read_scene_summary(path, "grouser_shear") for path in snakemake.input.curves
    }
    curves = [
        read_curve(path, required=CURVE_COLUMNS, expected_rows=summaries[Path(path).stem]["curve_rows"])
        for path in snakemake.input.curves
    ]
    fits = read_fits_table(snakemake.input.fits, curves=[curve.name for curve in curves])
    hump = {
        row["curve"]: law_params_from_row(row)[1]
        for row in fits[fits["law"] == "wong_hump"].to_dict(orient="records")
    }
    unfitted = [curve.name for curve in curves if curve.name not in hump]
    if unfitted:
        raise ValueError(
            f"{snakemake.input.fits}: no wong_hump row for curve(s) {', '.join(unfitted)} "
            f"(accepted: a fits table of every grouser-shear curve)"
        )
    rows, fitted_features = [], []
    ratios = [float(summaries[curve.name]["grouser_ratio"]) for curve in curves]
    for curve, ratio in zip(curves, ratios):
        params = hump[curve.name]
        fitted = CurveFeatures(
            peak_shear_stress=params["tau_max"],
            residual_shear_stress=params["Kr"] * params["tau_max"],
            displacement_at_peak=params["Kw"],
        )
        raw = curve_features(curve.shear_displacement, curve.shear_stress, window)
        # where the curve peaks (the moving average's maximum sits at the start of an early peak)
        at_peak = displacement_at_curve_peak(curve.shear_displacement, curve.shear_stress)
        summary = summaries[curve.name]
        fitted_features.append(fitted)
        rows.append(
            {
                "curve": curve.name,
                "grouser_ratio": ratio,
                "packing_seed": summary["packing_seed"],
                "model_grouser_height_m": summary["grouser_height_m"],
                "model_grouser_spacing_m": summary["grouser_spacing_m"],
                "grouser_count": summary["grouser_count"],
                "tau_max_pa": fitted.peak_shear_stress,
                "tau_res_pa": fitted.residual_shear_stress,
                "k_omega_m": fitted.displacement_at_peak,
                "curve_peak_pa": raw.peak_shear_stress,
                "curve_residual_pa": raw.residual_shear_stress,
                "curve_displacement_at_peak_m": at_peak,
                # where the peak traction goes (issue 28, point 3; docs/scenes.md): the shear
                # and normal stress on the grousers' tip plane at the raw peak
                "tip_plane_shear_at_peak_pa": mean_near(curve, "tip_plane_shear_stress_pa", at_peak, window),
                "tip_plane_normal_at_peak_pa": mean_near(
                    curve, "tip_plane_normal_stress_pa", at_peak, window
                ),
            }
        )
    trend = pd.DataFrame(rows)
    with atomic_output(snakemake.output.table) as temporary:
        trend.to_csv(temporary, index=False)
    # per lambda: the mean over the packing seeds and its interval (issue 28, point 1)
    with atomic_output(snakemake.output.intervals) as temporary:
        per_lambda_intervals(trend, TREND_QUANTITIES).to_csv(temporary, index=False)
    plot_grouser_trend(curves, ratios, fitted_features, window, snakemake.output.figure)
    logging.info("grouser trend of %d curves written to %s", len(curves), snakemake.output.table)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
