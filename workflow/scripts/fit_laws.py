"""Snakemake script: fit the four shear laws to each shear curve, write a table and Fig. 8/9.

Inputs: ``snakemake.input.curves``, curve CSVs with columns ``shear_displacement_m`` and
``shear_stress_pa``, each with its scene summary beside it (a curve is named by its file stem);
``snakemake.wildcards.kind``, the scene. Params: ``snakemake.params.seed``.
Outputs: ``table`` (CSV, one row per curve and law with the scene's identity from its summary,
see :func:`dpnc.fitting.fits_table`),
``fig_classical`` (paper Fig. 8) and ``fig_magic`` (Fig. 9).
"""

import logging

from dpnc.curves import read_curve, read_scene_summary
from dpnc.fit_figures import plot_classical_fits, plot_magic_formula_fits
from dpnc.fitting import best_fit, fit_curves, fits_table
from dpnc.io import atomic_output, configure_logging


def main(snakemake):
    configure_logging(snakemake.log[0] if snakemake.log else None)
    curves, identities = {}, {}
    for path in snakemake.input.curves:
        # the scene's summary, written beside the curve by the same job, says what the scene
        # was and how many rows it wrote
        summary = read_scene_summary(path, snakemake.wildcards.kind)
        curve = read_curve(path, expected_rows=summary["curve_rows"])
        curves[curve.name] = (curve.shear_displacement, curve.shear_stress)
        identities[curve.name] = summary
    fits = fit_curves(curves, seed=int(snakemake.params.seed))
    for curve_name, curve_fits in fits.items():
        summary = ", ".join(f"{law} R2={fit.r2:.3f}" for law, fit in curve_fits.items())
        logging.info("%s: best by AIC %s (%s)", curve_name, best_fit(curve_fits).law, summary)
    with atomic_output(snakemake.output.table) as temporary:
        fits_table(fits, identities).to_csv(temporary, index=False)
    plot_classical_fits(curves, fits, snakemake.output.fig_classical)
    plot_magic_formula_fits(curves, fits, snakemake.output.fig_magic)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
