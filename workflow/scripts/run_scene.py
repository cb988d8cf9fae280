"""Run one rendered DEM scene; its outputs appear only if it succeeded (Snakemake script).  The
log ends with the job's cost line (CPU of the job and its scene), which the study's progress
line reads (dpnc.cost)."""

import sys

from dpnc.cost import write_job_cost
from dpnc.runner import SceneFailed, run_scene


def main(snakemake):
    # params.outputs: file name the scene writes -> name of the rule's output it becomes
    outputs = {
        scene_file: snakemake.output[output] for scene_file, output in snakemake.params.outputs.items()
    }
    try:
        run_scene(
            snakemake.input.scene,
            outputs,
            snakemake.log[0],
            timeout_s=snakemake.params.timeout_s,
            threads=snakemake.threads,
            precision=snakemake.params.precision,
        )
    except SceneFailed as failure:
        with open(snakemake.log[0], "a") as log:
            print(f"scene failed, reason {failure.reason}: {failure.detail}", file=log)
        write_job_cost(snakemake.log[0])
        sys.exit(f"DEM scene {snakemake.input.scene} failed ({failure.reason}): {failure.detail}")
    write_job_cost(snakemake.log[0])


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
