"""Run one scene of the fidelity or convergence study; a named failure is recorded as the run's
result (Snakemake script).  A grouser run whose bed failed is recorded as failed without running.
The log ends with the job's cost line (CPU of the job and its scene; dpnc.cost)."""

from dpnc.cost import write_job_cost
from dpnc.runner import read_outcome, record_failed_run, run_scene_recording_failure


def main(snakemake):
    bed = getattr(snakemake.input, "bed", None)
    if bed is not None and not isinstance(bed, str):  # a list of at most one bed (none: direct shear)
        bed = bed[0] if len(bed) else None
    bed_outcome = read_outcome(bed) if bed else {"status": "ok"}
    if bed_outcome["status"] != "ok":
        record_failed_run(
            snakemake.output.run,
            "bed_failed",
            f"its bed {bed} failed ({bed_outcome['reason']}): {bed_outcome['detail']}",
        )
        with open(snakemake.log[0], "w") as log:
            print(f"not run: the bed failed ({bed_outcome['reason']})", file=log)
    else:
        run_scene_recording_failure(
            snakemake.input.scene,
            snakemake.output.run,
            snakemake.params.files,
            snakemake.log[0],
            timeout_s=snakemake.params.timeout_s,
            threads=snakemake.threads,
            precision=snakemake.params.precision,
        )
    write_job_cost(snakemake.log[0])


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
