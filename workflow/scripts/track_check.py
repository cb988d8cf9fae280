"""Snakemake script: the track check's DEM series beside eq. 4 (issue 11).

Inputs: ``series`` and ``summaries`` (one per lambda and slip, in the same order), ``fits`` (the
track-shear fits table: each lambda's law at model scale) and ``influence_fit`` (l(j) at model
scale, rule influence_range). Params: ``soil`` (the config's target soil: the Coulomb
limit), ``phases`` and ``law``. Outputs: ``table`` (CSV, :func:`dpnc.track_check.compare_case`
rows) and ``figure``.
"""

import logging

from dpnc.config import soil_strength
from dpnc.curves import read_summary
from dpnc.fitting import read_fits_table
from dpnc.influence import InfluenceFit
from dpnc.io import atomic_output, configure_logging
from dpnc.track_check import compare_case, law_for_ratio, read_track_series, track_check_table
from dpnc.track_check_figures import plot_track_check


def main(snakemake):
    configure_logging(snakemake.log[0])
    params = snakemake.params
    fits = read_fits_table(snakemake.input.fits, identity=("grouser_ratio",))
    measured = read_summary(snakemake.input.influence_fit, {})
    influence = InfluenceFit.from_record(measured)
    cohesion, friction_angle = soil_strength(params.soil)
    cases, rows = [], []
    for series_path, summary_path in zip(snakemake.input.series, snakemake.input.summaries):
        series = read_track_series(series_path, summary_path)
        law = law_for_ratio(fits, params.law, series.ratio)
        row = compare_case(series, law, cohesion, friction_angle, int(params.phases), influence)
        logging.info(
            "lambda %g, slip %g: DEM mean %.4g N (period %.3g mm over %d peaks), eq. 4 %.4g N "
            "(%+.1f %%), with l(j) %.4g N; Coulomb limit %.4g N",
            series.ratio,
            series.slip,
            row["dem_mean_n"],
            1e3 * row["dem_period_m"],
            row["dem_peaks"],
            row["model_mean_n"],
            100 * row["dem_over_model"],
            row["model_influence_mean_n"],
            row["coulomb_limit_n"],
        )
        cases.append((series, law))
        rows.append(row)
    table = track_check_table(rows)
    with atomic_output(snakemake.output.table) as temporary:
        table.to_csv(temporary, index=False)
    plot_track_check(cases, table, snakemake.output.figure, influence)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
