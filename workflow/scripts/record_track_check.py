"""A finished track-check case as a record (Snakemake script): its DEM figures, cost, commit and
config (dpnc.track_check_records). The record goes to the rule's output and, at once, into the
tracked folder validation/track_check/runs, so that a track check cut short keeps every case it
finished."""

import datetime
import logging
from pathlib import Path

from dpnc.cost import read_job_cost
from dpnc.curves import read_summary
from dpnc.io import configure_logging, write_json
from dpnc.provenance import source_commit, store_config
from dpnc.track_check import read_track_series
from dpnc.track_check_records import track_check_record


def main(snakemake):
    configure_logging(snakemake.log[0])
    config = snakemake.config
    folder = Path(snakemake.params.records)
    costs = [read_job_cost(log) for log in snakemake.params.logs]
    if None in costs:
        missing = [log for log, cost in zip(snakemake.params.logs, costs) if cost is None]
        raise SystemExit(f"no CPU time in {missing}: the DEM job's log must end in its cost line")
    document = track_check_record(
        read_track_series(snakemake.input.series, snakemake.input.summary),
        read_summary(snakemake.input.summary, {}),
        config,
        sum(costs),
        commit=source_commit(excluded=[str(folder)]),
        config_digest=store_config(config, folder / "configs"),
        date=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    )
    figures = document["figures"]
    logging.info(
        "%s: mean %.4g N, cycle max %.4g N, limit %.4g N, p %.2g over %d steady periods; %.0f s CPU",
        document["case"],
        figures["dem_mean_n"],
        figures["dem_cycle_max_n"],
        figures["coulomb_limit_n"],
        figures["dem_periodicity_p"],
        figures["dem_steady_periods"],
        document["cost"]["cpu_time_s"],
    )
    write_json(folder / "runs" / f"{document['case']}.json", document)
    write_json(snakemake.output.record, document)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
