"""The convergence study's tables and figure from its records (Snakemake script)."""
from dpnc.convergence import write_convergence_tables
from dpnc.io import configure_logging

configure_logging(snakemake.log[0])
write_convergence_tables(snakemake.config, snakemake.input.records, snakemake.output.ladders,
                         snakemake.output.extrapolation, snakemake.output.figure)
