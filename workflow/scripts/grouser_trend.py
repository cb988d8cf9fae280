"""tau_max, tau_res and K_omega of each lambda's track-shear curve, and Fig. 7 (Snakemake script)."""
import json
import logging

import pandas as pd

from dpnc.curves import curve_features, read_curve
from dpnc.figures import plot_grouser_trend
from dpnc.io import atomic_output, configure_logging

configure_logging(snakemake.log[0])
window = 1e-3 * snakemake.params.peak_window_mm
curves = [read_curve(path) for path in snakemake.input.curves]
summaries = [json.loads(open(path).read()) for path in snakemake.input.summaries]
features = [curve_features(curve.shear_displacement, curve.shear_stress, window) for curve in curves]
table = pd.DataFrame({
    "curve": [curve.name for curve in curves],
    "grouser_ratio": snakemake.params.ratios,
    "model_grouser_height_m": [summary["grouser_height_m"] for summary in summaries],
    "model_grouser_spacing_m": [summary["grouser_spacing_m"] for summary in summaries],
    "grouser_count": [summary["grouser_count"] for summary in summaries],
    "tau_max_pa": [f.peak_shear_stress for f in features],
    "tau_res_pa": [f.residual_shear_stress for f in features],
    "k_omega_m": [f.displacement_at_peak for f in features],
})
with atomic_output(snakemake.output.table) as temporary:
    table.to_csv(temporary, index=False)
plot_grouser_trend(curves, snakemake.params.ratios, features, window, snakemake.output.figure)
logging.info("grouser trend of %d curves written to %s", len(curves), snakemake.output.table)
