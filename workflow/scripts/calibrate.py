"""Automatic calibration of the DEM micro-parameters (Snakemake script)."""

import logging
from pathlib import Path

from dpnc.autocalibration import (
    DirectShearTrials,
    RunTable,
    SearchSpace,
    open_trial_table,
    run_calibration,
    write_calibrated_set,
)
from dpnc.calibration_figures import plot_calibration_history
from dpnc.io import atomic_output, configure_logging
from dpnc.provenance import source_commit, store_config

configure_logging(snakemake.log[0])
config = snakemake.params.config
space = SearchSpace.from_config(config)
trials_path = Path(snakemake.params.trial_log)
# each new row names the commit (the table itself left out) and the config, stored by hash
provenance = {
    "commit": source_commit(excluded=[str(trials_path.parent)]),
    "config": store_config(config, trials_path.parent / "configs"),
}
log = open_trial_table(config, trials_path, provenance)
if log.rows or log.foreign:
    logging.info(
        "resuming: %d trials of this config recorded in %s (%d of other configs kept)",
        len(log.rows),
        trials_path,
        len(log.foreign),
    )


def progress(row):
    verdict = (
        f"failed ({row['failure']})"
        if row["status"] == "failed"
        else (
            f"c {row['cohesion_kpa']:.2f} kPa ({100 * row['cohesion_error_relative']:+.1f} %), "
            f"phi {row['friction_angle_deg']:.2f} deg ({row['friction_angle_error_deg']:+.2f})"
        )
    )
    values = ", ".join(f"{name} {row[name]:.4g}" for name in space.names)
    logging.info(
        "trial %d (%s, %s): %s -> %s, %.0f s CPU",
        row["trial"],
        row["stage"],
        row["fidelity"],
        values,
        verdict,
        row["cpu_time_s"],
    )


# every finished run's peak, beside the trial table: a trial cut short resumes run by run on
# any machine that has the table
runs = RunTable.open(trials_path.parent / "runs.csv", provenance)
evaluate = DirectShearTrials(
    config,
    snakemake.params.workdir,
    workers=snakemake.threads,
    timeout_s=snakemake.params.timeout_s,
    run_table=runs,
    progress=logging.info,  # each trial as it starts and each run as it finishes
)
best = run_calibration(config, evaluate, log, progress)
document = write_calibrated_set(snakemake.output.calibrated, config, best, space)
with atomic_output(snakemake.output.trials) as temporary:  # this config's trials
    log.own_table().to_csv(temporary, index=False)
plot_calibration_history(log.own_table(), config, snakemake.output.figure)
logging.info(
    "best confirmed set: %s (%s the goal, %s)",
    document["dem_soil"],
    "within" if document["within_goal"] else "OUTSIDE",
    "resolved"
    if document["resolved"]
    else "not resolved: its two standard errors straddle the goal's edge (calibrate.resolve_runs adds "
    "packings; a set whose verdict would take more runs than that is left, and a larger "
    "calibrate.confirm_trials lets the search go on)",
)
