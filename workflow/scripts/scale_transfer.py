"""The scale transfer's tables from the records in the tracked folder (Snakemake script): per
grouser height and bed depth, the exponents of h, the deeper bed against the standard one."""

import logging
from pathlib import Path

from dpnc.io import configure_logging
from dpnc.scale_transfer import TABLES, ScaleTransferStudy, write_scale_transfer_tables


def main(snakemake):
    configure_logging(snakemake.log[0])
    study = ScaleTransferStudy.from_config(snakemake.config)
    outputs = {name: snakemake.output[name] for name in TABLES}
    tables = write_scale_transfer_tables(
        study, sorted(Path(snakemake.params.records).glob("*.json")), outputs
    )
    logging.info("scale transfer: %d sizes with records", len(tables["scale"]))


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
