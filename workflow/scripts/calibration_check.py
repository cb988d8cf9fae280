"""Mohr-Coulomb check of the direct-shear peaks against the soil target (Snakemake script)."""

import logging

import pandas as pd

from dpnc.calibration import CalibrationCheck, fit_mohr_coulomb
from dpnc.curves import peak_shear_stress, read_curve, read_scene_summary
from dpnc.figures import plot_direct_shear_calibration
from dpnc.io import atomic_output, configure_logging, write_json


def main(snakemake):
    configure_logging(snakemake.log[0])
    params = snakemake.params
    window = 1e-3 * params.peak_window_mm
    # each scene's summary, written beside its curve by the same job, says its normal stress and
    # the rows it wrote
    summaries = [read_scene_summary(path, "direct_shear") for path in snakemake.input.curves]
    curves = [
        read_curve(path, expected_rows=summary["curve_rows"])
        for path, summary in zip(snakemake.input.curves, summaries)
    ]
    sigmas = [float(summary["target_normal_stress_pa"]) for summary in summaries]
    peaks = [peak_shear_stress(curve.shear_displacement, curve.shear_stress, window) for curve in curves]
    check = CalibrationCheck(
        fit=fit_mohr_coulomb(sigmas, [peak for peak, _ in peaks]),
        target_cohesion=1e3 * params.cohesion_kpa,
        target_friction_angle_deg=params.friction_angle_deg,
        cohesion_tolerance=params.cohesion_tolerance,
        friction_angle_tolerance_deg=params.friction_angle_tolerance_deg,
    )
    with atomic_output(snakemake.output.peaks) as temporary:
        pd.DataFrame(
            {
                "curve": [curve.name for curve in curves],
                "normal_stress_kpa": [sigma / 1e3 for sigma in sigmas],
                "peak_shear_stress_kpa": [peak / 1e3 for peak, _ in peaks],
                "shear_displacement_at_peak_mm": [1e3 * j for _, j in peaks],
                "mean_normal_stress_kpa": [curve.normal_stress.mean() / 1e3 for curve in curves],
            }
        ).to_csv(temporary, index=False)
    write_json(snakemake.output.check, check.as_dict())
    plot_direct_shear_calibration(curves, sigmas, check, window, snakemake.output.figure)
    summary = check.as_dict()
    logging.info(
        "c = %.3f kPa (target %.3f, error %+.1f %%), phi = %.2f deg (target %.2f, error %+.2f deg): %s",
        summary["cohesion_kpa"],
        summary["target_cohesion_kpa"],
        100 * summary["cohesion_error_relative"],
        summary["friction_angle_deg"],
        summary["target_friction_angle_deg"],
        summary["friction_angle_error_deg"],
        "within tolerance" if check.within_tolerance else "OUTSIDE tolerance",
    )


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
