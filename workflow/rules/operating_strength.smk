# The strength where the vehicle works (snakemake -j2 operating_strength, issue 28 point 3;
# dpnc/operating_strength.py): direct shear at the grouser scenes' normal stress and a little
# above on more seeds. Its runs are the convergence study's (convergence.smk renders, runs and
# records them; common.smk adds them), so a rerun runs only what has no record.


rule operating_strength:
    input:
        new_records=[f"{CONVERGENCE_RESULTS}/records/{name}.json" for name in OPERATING_STRENGTH_NEW_RUNS],
        package=script_package("operating_strength"),
    output:
        table=str(OPERATING_STRENGTH_TABLE),
        line=str(OPERATING_STRENGTH_LINE),
    params:
        records=CONVERGENCE_RECORDS,
    log:
        f"{CONVERGENCE_RESULTS}/logs/operating_strength.log",
    script:
        "../scripts/operating_strength.py"
