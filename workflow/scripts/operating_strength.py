"""The operating strength's table and line from the records in the tracked folder (Snakemake
script): per normal stress the peak over the seeds against the target, and the Mohr-Coulomb line
through them."""

import logging
from pathlib import Path

from dpnc.convergence import read_records
from dpnc.io import atomic_output, configure_logging, write_json
from dpnc.operating_strength import OperatingStrengthStudy, describe_line, operating_strength_tables


def main(snakemake):
    configure_logging(snakemake.log[0])
    study = OperatingStrengthStudy.from_config(snakemake.config)
    records = read_records(sorted(Path(snakemake.params.records).glob("*.json")))
    table, line = operating_strength_tables(study, records, snakemake.config)
    with atomic_output(snakemake.output.table) as temporary:
        table.to_csv(temporary, index=False)
    write_json(snakemake.output.line, line)
    logging.info("operating strength: %d stresses; %s", len(table), describe_line(line))


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
