"""Snakemake script: dynamic traction per lambda with and without the shear influence range.

Inputs: ``fits`` (the track-shear fits table, whose ``grouser_height_m`` of each scene scales
its law to the vehicle) and ``influence_fit`` (JSON of rule influence_range). Params:
``vehicle``, ``slips``, ``phases``, ``law`` and ``model_grouser_height_mm``: l(j) is carried to
the vehicle like the laws, by the ratio of the vehicle's grouser height to the model's
(:meth:`dpnc.influence.InfluenceFit.scaled`).
Outputs: ``table`` (CSV, :func:`dpnc.influence.influence_traction_table`) and ``figure``.
"""

import logging

from dpnc.curves import read_summary
from dpnc.fitting import read_fits_table, track_laws_from_fits
from dpnc.influence import InfluenceFit, influence_traction_table
from dpnc.influence_figures import plot_influence_traction
from dpnc.io import atomic_output, configure_logging
from dpnc.vehicle import Vehicle


def main(snakemake):
    configure_logging(snakemake.log[0])
    params = snakemake.params
    vehicle = Vehicle.from_config(params.vehicle)
    fits = read_fits_table(
        snakemake.input.fits, identity=("grouser_ratio", "grouser_height_m", "packing_seed")
    )
    # the influence range's effect is a comparison of two models of one law: the laws of the first
    # packing seed's bed (the seeds' scatter is in the traction study's intervals)
    fits = fits[fits["packing_seed"] == fits["packing_seed"].min()]
    laws = track_laws_from_fits(fits, params.law, vehicle.grouser_height, float(params.displacement_exponent))
    measured = read_summary(snakemake.input.influence_fit, {})
    scale = vehicle.grouser_height / (1e-3 * float(params.model_grouser_height_mm))
    influence = InfluenceFit.from_record(measured).scaled(scale)
    logging.info(
        "influence length at full scale (x %.3g): l_max = %.3f m, j_l = %.4f m",
        scale,
        influence.l_max,
        influence.j_l,
    )
    table = influence_traction_table(laws, vehicle, params.slips, int(params.phases), influence)
    for row in table.itertuples():
        logging.info(
            "lambda %.2f, slip %.2f: Fd %.0f N, with influence range %.0f N (%+.2f %%)",
            row.grouser_ratio,
            row.slip,
            row.mean_n,
            row.mean_influence_n,
            100 * row.influence_change,
        )
    with atomic_output(snakemake.output.table) as temporary:
        table.to_csv(temporary, index=False)
    plot_influence_traction(table, snakemake.output.figure)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
