# The scale transfer (snakemake -j2 scale_transfer, issue 28 point 4; dpnc/scale_transfer.py):
# the grouser scene at one lambda with the grousers and the bed scaled at the same discs, and the
# first height on a deeper bed, every scene on every packing seed. Its runs are the convergence
# study's (convergence.smk renders, runs and records them; common.smk adds them to its runs), so
# their records go to validation/convergence/runs and a rerun runs only what has none.


rule scale_transfer:
    input:
        new_records=[f"{CONVERGENCE_RESULTS}/records/{name}.json" for name in SCALE_TRANSFER_NEW_RUNS],
        package=script_package("scale_transfer"),
    output:
        **{name: str(path) for name, path in SCALE_TRANSFER_TABLES.items()},
    params:
        records=CONVERGENCE_RECORDS,
    log:
        f"{CONVERGENCE_RESULTS}/logs/scale_transfer.log",
    script:
        "../scripts/scale_transfer.py"
