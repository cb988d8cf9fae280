"""Collect the direct-shear curves into one tidy table, SI units (Snakemake script)."""

import logging

import pandas as pd

from dpnc.curves import read_curve, read_scene_summary
from dpnc.io import atomic_output, configure_logging


def main(snakemake):
    configure_logging(snakemake.log[0])
    frames = []
    for path in snakemake.input.curves:
        # the scene's summary, written beside the curve by the same job, says its normal stress,
        # packing seed and the rows it wrote
        summary = read_scene_summary(path, "direct_shear")
        curve = read_curve(path, expected_rows=summary["curve_rows"])
        frame = pd.DataFrame(curve.columns)
        frame.insert(0, "packing_seed", summary["packing_seed"])
        frame.insert(0, "target_normal_stress_pa", summary["target_normal_stress_pa"])
        frame.insert(0, "curve", curve.name)
        frames.append(frame)
    with atomic_output(snakemake.output.table) as temporary:
        pd.concat(frames, ignore_index=True).to_csv(temporary, index=False)
    logging.info("collected %d curves into %s", len(frames), snakemake.output.table)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
