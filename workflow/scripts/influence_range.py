"""Snakemake script: the influence length l(j) from the DEM displacement fields (Fig. 15, 16).

Inputs: ``summary`` (the influence scene's JSON, listing its snapshots) and ``fields`` (the VTK
files). Params: ``threshold`` (fraction of j) and ``bin_width_mm``. Outputs: ``lengths`` (CSV,
:func:`dpnc.influence.influence_lengths`), ``fit`` (JSON, :func:`dpnc.influence.fit_saturation`
at model scale), ``fig_fields`` (Fig. 15) and ``fig_length`` (Fig. 16).
"""

import logging

from dpnc.influence import fit_saturation, influence_lengths, read_displacement_fields
from dpnc.influence_figures import plot_displacement_fields, plot_influence_length
from dpnc.io import atomic_output, configure_logging, write_json


def main(snakemake):
    configure_logging(snakemake.log[0])
    params = snakemake.params
    fields = read_displacement_fields(snakemake.input.summary, snakemake.input.fields)
    threshold, bin_width = float(params.threshold), 1e-3 * float(params.bin_width_mm)
    lengths = influence_lengths(fields, threshold, bin_width)
    fit = fit_saturation(lengths["shear_displacement_m"], lengths["influence_length_m"])
    for row in lengths.itertuples():
        logging.info(
            "j = %.3f mm: l = %.1f mm (%d discs)",
            1e3 * row.shear_displacement_m,
            1e3 * row.influence_length_m,
            row.particles,
        )
    logging.info(
        "l_max = %.1f mm, j_l = %.2f mm, rmse %.2f mm%s",
        1e3 * fit.l_max,
        1e3 * fit.j_l,
        1e3 * fit.rmse,
        "" if fit.saturated else " (no plateau within the measured j)",
    )

    with atomic_output(snakemake.output.lengths) as temporary:
        lengths.to_csv(temporary, index=False)
    write_json(
        snakemake.output.fit,
        {
            "law": "l(j) = l_max (1 - exp(-j / j_l)), model scale",
            "l_max_m": fit.l_max,
            "j_l_m": fit.j_l,
            "rmse_m": fit.rmse,
            "points": fit.points,
            "saturated": fit.saturated,
            "threshold": threshold,
            "bin_width_m": bin_width,
            "box_length_m": fields[0].box_length,
        },
    )
    plot_displacement_fields(
        fields, lengths["influence_length_m"].tolist(), threshold, snakemake.output.fig_fields
    )
    plot_influence_length(lengths, fit, fields[0].box_length, snakemake.output.fig_length)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
