"""Snakemake script: static and dynamic traction over the grouser ratios (paper Fig. 11-13).

Inputs: ``snakemake.input.fits``, the track-shear fits table (CSV,
:func:`dpnc.fitting.fits_table`: one row per curve and law, columns ``curve``, ``law`` and the
law parameters, with each scene's ``grouser_ratio`` and ``grouser_height_m``, from its summary);
the model grouser height scales each fitted law to the vehicle's grouser height
(:func:`dpnc.traction.full_scale_law`).

Params: ``vehicle`` (the config's vehicle mapping), ``slips``, ``phases`` (per grouser period),
``fluctuation_limit`` and ``law`` (the fitted law to use, default ``magic_formula``).

Outputs: ``table`` (CSV, :func:`dpnc.traction.traction_table` with each curve's
``packing_seed``), ``intervals`` (CSV, :func:`dpnc.intervals.per_lambda_intervals`: per lambda
and slip the mean over the seeds and its interval of Fs, the Fd statistics, the fluctuation and
Fd/Fs), ``series`` (CSV, :func:`dpnc.traction.traction_series`), ``recommendation`` (JSON,
:func:`dpnc.intervals.recommend_with_intervals`) and the figures, of the curves on the first
seed's bed: ``fig_static_dynamic`` (Fig. 11, the curve nearest the vehicle's own grouser ratio),
``fig_periodicity`` (Fig. 12), ``fig_fluctuation`` (Fig. 13) and ``fig_traction_slip``. Every
file is written atomically.
"""

import logging

from dpnc.fitting import read_fits_table, track_laws_from_fits
from dpnc.intervals import per_lambda_intervals, recommend_with_intervals
from dpnc.io import atomic_output, configure_logging, write_json
from dpnc.traction import (
    grouser_ratio_study,
    traction_series,
    traction_table,
)
from dpnc.traction_figures import (
    plot_fluctuation_boxes,
    plot_periodicity,
    plot_static_and_dynamic,
    plot_traction_slip,
)
from dpnc.vehicle import Vehicle

# the figures per lambda and slip that carry an interval over the packing seeds
INTERVAL_COLUMNS = ("static_n", "mean_n", "min_n", "max_n", "fluctuation", "ratio")


def main(snakemake):
    configure_logging(snakemake.log[0] if snakemake.log else None)
    params = snakemake.params
    vehicle = Vehicle.from_config(params.vehicle)
    law_name = params.get("law", "magic_formula") or "magic_formula"
    # checked: a bad cell is refused naming the file, row and column (issue 26); each curve's
    # lambda and model grouser height are the table's (from the scene's summary)
    fits = read_fits_table(
        snakemake.input.fits, identity=("grouser_ratio", "grouser_height_m", "packing_seed")
    )
    curves = track_laws_from_fits(fits, law_name, vehicle.grouser_height, float(params.displacement_exponent))
    logging.info(
        "traction of %s for %d curves (%s), slips %s",
        vehicle.name,
        len(curves),
        law_name,
        list(params.slips),
    )

    cases = grouser_ratio_study(curves, vehicle, params.slips, int(params.phases))
    table = traction_table(cases)
    # each curve's packing seed (its bed's), from the fits table: the traction is a sample over seeds
    seeds = fits.groupby("curve")["packing_seed"].first()
    table.insert(2, "packing_seed", table["curve"].map(seeds).astype(int))
    series = traction_series(cases)
    intervals = per_lambda_intervals(table, INTERVAL_COLUMNS, by=("grouser_ratio", "slip"))
    recommendation = recommend_with_intervals(table, float(params.fluctuation_limit))
    recommendation["law"] = law_name
    recommendation["displacement_scale_exponent"] = float(params.displacement_exponent)
    recommendation["vehicle"] = vehicle.name

    with atomic_output(snakemake.output.table) as temporary:
        table.to_csv(temporary, index=False)
    with atomic_output(snakemake.output.intervals) as temporary:
        intervals.to_csv(temporary, index=False)
    with atomic_output(snakemake.output.series) as temporary:
        series.to_csv(temporary, index=False)
    write_json(snakemake.output.recommendation, recommendation)
    logging.info("recommendation: %s", recommendation["verdict"])

    # the figures show the curves on the first seed's bed (the intervals are in the tables)
    first_seed = int(table["packing_seed"].min())
    shown = table[table["packing_seed"] == first_seed]
    shown_curves = set(shown["curve"])
    shown_series = series[series["curve"].isin(shown_curves)]
    own_ratio_curve = min(
        (case for case in cases if case.curve in shown_curves),
        key=lambda case: abs(case.vehicle.grouser_ratio - vehicle.grouser_ratio),
    ).curve
    plot_static_and_dynamic(shown_series, own_ratio_curve, snakemake.output.fig_static_dynamic)
    plot_periodicity(shown_series, shown, snakemake.output.fig_periodicity)
    plot_fluctuation_boxes(
        shown, snakemake.output.fig_fluctuation, fluctuation_limit=float(params.fluctuation_limit)
    )
    plot_traction_slip(shown, snakemake.output.fig_traction_slip)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
