"""The convergence study's tables and figure from every record in the tracked folder (Snakemake
script; each record got there when its run finished)."""

from pathlib import Path

from dpnc.convergence import write_convergence_tables
from dpnc.io import configure_logging


def main(snakemake):
    configure_logging(snakemake.log[0])
    write_convergence_tables(
        snakemake.config,
        sorted(Path(snakemake.params.records).glob("*.json")),
        snakemake.output.ladders,
        snakemake.output.extrapolation,
        snakemake.output.figure,
        snakemake.output.preset_check,
    )


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
