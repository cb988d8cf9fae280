"""One run of the convergence study as a record (Snakemake script): its knobs and figures, or the
named failure it ended in, with the commit and config it came from.  The record goes to the
rule's output and, at once, into the tracked folder validation/convergence/runs, so that a study
cut short keeps every run it finished."""

import datetime
import logging
from pathlib import Path

from dpnc.convergence import RECORDS_FOLDER, measure, record
from dpnc.curves import read_curve, read_summary
from dpnc.fidelity import read_benchmark
from dpnc.io import configure_logging, write_json
from dpnc.provenance import source_commit, store_config
from dpnc.runner import read_outcome


def main(snakemake):
    configure_logging(snakemake.log[0])
    run = snakemake.params.run
    config = snakemake.config
    outcome = read_outcome(snakemake.input.run)
    cpu_time, wall_time = read_benchmark(snakemake.input.benchmark, snakemake.params.run_log)
    bed_cpu_time = sum(
        read_benchmark(path, log)[0]
        for path, log in zip(snakemake.input.bed_benchmark, snakemake.params.bed_logs, strict=True)
    )
    figures, failure = None, None
    if outcome["status"] == "ok":
        folder = Path(snakemake.input.run)
        figures = measure(
            run,
            config,
            read_curve(folder / "curve.csv"),
            read_summary(folder / "summary.json", {}),
            cpu_time,
            wall_time,
            bed_cpu_time,
        )
        logging.info(
            "%s: tau_max %.0f Pa, tau_res %.0f Pa, K_omega %.3g m, %.0f s CPU",
            run.name,
            figures["tau_max_pa"],
            figures["tau_res_pa"],
            figures["k_omega_m"],
            cpu_time,
        )
    else:
        failure = {"reason": outcome["reason"], "detail": outcome["detail"], "cpu_time_s": cpu_time}
        logging.warning("%s failed (%s): %s", run.name, outcome["reason"], outcome["detail"])
    document = record(
        run,
        config,
        figures,
        failure,
        commit=source_commit(excluded=[str(RECORDS_FOLDER)]),
        config_digest=store_config(config, RECORDS_FOLDER / "configs"),
        date=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    )
    write_json(RECORDS_FOLDER / "runs" / f"{run.name}.json", document)
    write_json(snakemake.output.record, document)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
