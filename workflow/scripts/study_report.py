"""Snakemake script: the study report, results/<fidelity>/report/index.html (issue 9).

Inputs: ``calibration`` (``mohr_coulomb.json``), ``direct_shear_fits`` and ``grouser_shear_fits``
(:func:`dpnc.fitting.fits_table` CSVs), ``trend`` (``grouser_trend.csv``), ``traction`` and
``series`` (:func:`dpnc.traction.traction_table` and :func:`dpnc.traction.traction_series`
CSVs), ``recommendation`` (JSON), the fidelity study's ``fidelity_presets``,
``fidelity_ladders``, ``fidelity_seeds`` (CSVs) and ``fidelity_budget`` (JSON), the track check's
``track_check`` (CSV), the influence range's ``influence_fit`` (JSON) and ``influence_traction``
(CSV) and ``figures`` (the workflow's PNGs).
Params: ``fidelity``, ``convergence_tables`` (the convergence study's committed ladder and
extrapolation CSVs, shown if they exist), ``operating_strength`` (the committed strength table
and line, likewise), ``config`` (shown at the end), ``vehicle`` (its grouser
ratio picks the curve compared with the paper's Fig. 11) and ``repository`` (for the git commit).
Outputs: ``html``, ``conclusions`` (the conclusions' table, :mod:`dpnc.conclusions`) and
``figures`` (copies of the input figures next to it), written atomically by
:func:`dpnc.report.write_report`.
"""

import logging
from pathlib import Path

from dpnc.curves import read_summary, read_table
from dpnc.fitting import read_fits_table
from dpnc.io import configure_logging
from dpnc.report import ReportInputs, software_versions, write_report
from dpnc.vehicle import Vehicle


def _convergence_tables(paths):
    """The convergence study's committed tables, if it has any (it is not part of the study)."""
    ladders, extrapolation = map(Path, paths)
    if not (ladders.exists() and extrapolation.exists()):
        return None
    return read_table(ladders), read_table(extrapolation)


def _operating_strength(paths):
    """The operating strength's committed table and line, if it has run (not part of the study)."""
    table, line = map(Path, paths)
    if not table.exists():
        return None
    return read_table(table), (read_summary(line, {}) if line.exists() else None)


def main(snakemake):
    configure_logging(snakemake.log[0] if snakemake.log else None)
    source, params = snakemake.input, snakemake.params
    history = params.calibration_history  # the automatic calibration's outputs, once it has run
    inputs = ReportInputs(
        fidelity=params.fidelity,
        calibration=read_summary(source.calibration, {}),
        # every table and JSON checked (issue 26): shape, finite numbers, strict JSON
        fits={
            "direct_shear": read_fits_table(source.direct_shear_fits),
            "grouser_shear": read_fits_table(source.grouser_shear_fits, identity=("grouser_ratio",)),
        },
        trend=read_table(source.trend),
        traction=read_table(source.traction),
        series=read_table(source.series),
        recommendation=read_summary(source.recommendation, {}),
        vehicle_grouser_ratio=Vehicle.from_config(params.vehicle).grouser_ratio,
        config=params.config,
        versions=software_versions(params.repository),
        fidelity_presets=read_table(source.fidelity_presets),
        fidelity_ladders=read_table(source.fidelity_ladders),
        fidelity_seeds=read_table(source.fidelity_seeds),
        fidelity_budget=read_summary(source.fidelity_budget, {}),
        figure_paths=list(source.figures) + ([history["figure"]] if history else []),
        calibration_trials=read_table(history["trials"]) if history else None,
        calibrated_set=params.calibrated_set,
        track_check=read_table(source.track_check),
        convergence=_convergence_tables(params.convergence_tables),
        operating_strength=_operating_strength(params.operating_strength),
        traction_intervals=read_table(source.traction_intervals),
        influence_fit=read_summary(source.influence_fit, {}),
        influence_traction=read_table(source.influence_traction),
    )
    copies = write_report(inputs, snakemake.output.html)
    logging.info("report with %d figures written to %s", len(copies), snakemake.output.html)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
