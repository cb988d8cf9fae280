"""Render one DEM scene template with its parameters (Snakemake script)."""

import logging

from dpnc.io import atomic_output, configure_logging
from dpnc.scenes import render_scene


def main(snakemake):
    configure_logging(snakemake.log[0])
    source = render_scene(snakemake.params.template, snakemake.params.parameters)
    with atomic_output(snakemake.output.scene) as temporary:
        temporary.write_text(source)
    logging.info("rendered %s from %s", snakemake.output.scene, snakemake.params.template)


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
