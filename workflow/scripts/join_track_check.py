"""Snakemake script: join the jobs of a track-check case split by track_check.periods_per_job.

Inputs: ``series`` and ``summaries`` (each job's, in the run's order). Outputs: ``series`` and
``summary``, the files a run in one job writes (:func:`dpnc.track_check.join_track_check_jobs`).
"""

import logging

from dpnc.io import configure_logging
from dpnc.track_check import join_track_check_jobs


def main(snakemake):
    configure_logging(snakemake.log[0])
    joined = join_track_check_jobs(
        snakemake.input.series, snakemake.input.summaries, snakemake.output.series, snakemake.output.summary
    )
    logging.info(
        "joined %d jobs: %d records of %d periods, %d slide steps, %.0f s of wall time",
        joined["jobs"],
        joined["curve_rows"],
        joined["periods"],
        joined["slide_steps"],
        joined["wall_time_s"],
    )


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
