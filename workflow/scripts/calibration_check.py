"""Mohr-Coulomb check of the direct-shear peaks against the soil target (Snakemake script)."""
import logging

import pandas as pd

from dpnc.calibration import CalibrationCheck, fit_mohr_coulomb
from dpnc.curves import peak_shear_stress
from dpnc.curves import read_curve, summary_curve_rows
from dpnc.figures import plot_direct_shear_calibration
from dpnc.io import atomic_output, configure_logging, write_json

configure_logging(snakemake.log[0])
params = snakemake.params
window = 1e-3 * params.peak_window_mm
# as many rows as the scene's summary, written beside the curve by the same job, says
curves = [read_curve(path, expected_rows=summary_curve_rows(path)) for path in snakemake.input.curves]
sigmas = [1e3 * sigma for sigma in params.normal_stresses_kpa]
peaks = [peak_shear_stress(curve.shear_displacement, curve.shear_stress, window) for curve in curves]
check = CalibrationCheck(fit=fit_mohr_coulomb(sigmas, [peak for peak, _ in peaks]),
                         target_cohesion=1e3 * params.cohesion_kpa,
                         target_friction_angle_deg=params.friction_angle_deg,
                         cohesion_tolerance=params.cohesion_tolerance,
                         friction_angle_tolerance_deg=params.friction_angle_tolerance_deg)
with atomic_output(snakemake.output.peaks) as temporary:
    pd.DataFrame({"curve": [curve.name for curve in curves],
                  "normal_stress_kpa": params.normal_stresses_kpa,
                  "peak_shear_stress_kpa": [peak / 1e3 for peak, _ in peaks],
                  "shear_displacement_at_peak_mm": [1e3 * j for _, j in peaks],
                  "mean_normal_stress_kpa": [curve.normal_stress.mean() / 1e3 for curve in curves]}
                 ).to_csv(temporary, index=False)
write_json(snakemake.output.check, check.as_dict())
plot_direct_shear_calibration(curves, sigmas, check, window, snakemake.output.figure)
summary = check.as_dict()
logging.info("c = %.3f kPa (target %.3f, error %+.1f %%), phi = %.2f deg (target %.2f, error %+.2f deg): %s",
             summary["cohesion_kpa"], summary["target_cohesion_kpa"], 100 * summary["cohesion_error_relative"],
             summary["friction_angle_deg"], summary["target_friction_angle_deg"],
             summary["friction_angle_error_deg"],
             "within tolerance" if check.within_tolerance else "OUTSIDE tolerance")
