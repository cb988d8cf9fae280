# Automatic calibration of the DEM micro-parameters (snakemake -j2 calibrate): trials explored
# at a cheap fidelity, confirmed and refined at the study's; the best set is written where the
# study reads it (common.smk). The trial table is tracked (validation/calibration/trials.csv,
# commit it): it survives an interruption and the machine; a rerun replays the search from the
# rows of its own config and runs only the trials it lacks.


rule calibrate:
    input:
        templates=template_sources("direct_shear.py.j2"),
        package=script_package("calibrate"),
    output:
        calibrated=CALIBRATED_DEM_SOIL,
        trials=f"{CALIBRATE_RESULTS}/trials.csv",
        figure=report(f"{CALIBRATE_RESULTS}/figures/calibration_history.png",
                      caption="../report/calibration_history.rst", category="Calibration"),
    params:
        # the config's own micro-parameters (the search starts there), not a calibrated set
        config={**config, "dem_soil": CONFIG_DEM_SOIL},
        # the tracked trial table (validation/calibration): trials accumulate across machines
        trial_log=CALIBRATION_TRIALS,
        workdir=f"{CALIBRATE_RESULTS}/work",
        timeout_s=DEM_TIMEOUT_S,
    threads: config["calibrate"]["parallel_runs"]  # a trial's DEM runs at once (capped by --cores)
    resources:
        runtime=24 * 60,
        mem_mb=4000,
    log:
        f"{CALIBRATE_RESULTS}/logs/calibrate.log",
    benchmark:
        f"{CALIBRATE_RESULTS}/benchmarks/calibrate.tsv"
    script:
        "../scripts/calibrate.py"
