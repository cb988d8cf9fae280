"""Collect the direct-shear curves into one tidy table, SI units (Snakemake script)."""
import logging

import pandas as pd

from dpnc.curves import read_curve, summary_curve_rows
from dpnc.io import atomic_output, configure_logging

configure_logging(snakemake.log[0])
frames = []
for path, sigma_kpa in zip(snakemake.input.curves, snakemake.params.normal_stresses_kpa):
    # as many rows as the scene's summary, written beside the curve by the same job, says
    curve = read_curve(path, expected_rows=summary_curve_rows(path))
    frame = pd.DataFrame(curve.columns)
    frame.insert(0, "target_normal_stress_pa", 1e3 * sigma_kpa)
    frame.insert(0, "curve", curve.name)
    frames.append(frame)
with atomic_output(snakemake.output.table) as temporary:
    pd.concat(frames, ignore_index=True).to_csv(temporary, index=False)
logging.info("collected %d curves into %s", len(frames), snakemake.output.table)
