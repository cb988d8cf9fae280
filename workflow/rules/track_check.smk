# The track check, the DEM check of the dynamic traction model (paper eq. 4, issue 11;
# docs/model.md section 5.4): for each lambda and slip of track_check a bed (the grouser-bed
# scene in a cell long enough for the run, consolidated with the run's grousers in place), and
# on it a track segment sliding at that slip, whose grousers enter one pitch apart; the series
# are set beside eq. 4 from the same lambda's fitted track-shear law at the model's contact.
# A case whose run track_check.periods_per_job splits runs as a chain of jobs (run_track_check_job:
# each goes on from the state the one before saved, a temporary file) that join_track_check joins
# into the series and summary a run in one job (run_track_check) writes.
from dpnc.scenes.grouser_bed import track_check_bed_parameters
from dpnc.scenes.track_check import track_check_parameters


wildcard_constraints:
    slip=r"\d+(\.\d+)?",
    job=r"\d+",


# renderings, like every rendering (direct_shear.smk): no cluster job
localrules: render_track_bed, render_track_check, render_track_check_job, join_track_check,
    record_track_check, track_check_records


use rule render_grouser_bed as render_track_bed with:
    output:
        scene=f"{RESULTS}/scenes/track_check/bed_lambda{{ratio}}_slip{{slip}}.py",
    params:
        parameters=lambda wildcards: track_check_bed_parameters(config, TRACK_RATIOS[wildcards.ratio],
                                                                TRACK_SLIPS[wildcards.slip]),
    log:
        f"{RESULTS}/logs/render_track_bed_lambda{{ratio}}_slip{{slip}}.log",


use rule run_direct_shear as run_track_bed with:
    input:
        scene=rules.render_track_bed.output.scene,
    output:
        state=TRACK_BED,
        summary=f"{RESULTS}/dem/track_check/bed_lambda{{ratio}}_slip{{slip}}.json",
    params:
        outputs={"bed.yade.gz": "state", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_track_bed_lambda{{ratio}}_slip{{slip}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_track_bed_lambda{{ratio}}_slip{{slip}}.tsv"


use rule render_direct_shear as render_track_check with:
    input:
        **scene_sources("track_check.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/track_check/lambda{{ratio}}_slip{{slip}}.py",
    params:
        template="track_check.py.j2",
        # the scene loads its bed by absolute path (a script runnable by hand)
        parameters=lambda wildcards: track_check_parameters(
            config, TRACK_RATIOS[wildcards.ratio], TRACK_SLIPS[wildcards.slip],
            str(Path(TRACK_BED.format(ratio=wildcards.ratio, slip=wildcards.slip)).resolve())),
    log:
        f"{RESULTS}/logs/render_track_check_lambda{{ratio}}_slip{{slip}}.log",


use rule run_direct_shear as run_track_check with:
    input:
        scene=rules.render_track_check.output.scene,
        bed=TRACK_BED,
    output:
        series=f"{RESULTS}/dem/track_check/lambda{{ratio,{TRACK_WHOLE}}}_slip{{slip}}.csv",
        summary=f"{RESULTS}/dem/track_check/lambda{{ratio,{TRACK_WHOLE}}}_slip{{slip}}.json",
    params:
        outputs={"series.csv": "series", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_track_check_lambda{{ratio}}_slip{{slip}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_track_check_lambda{{ratio}}_slip{{slip}}.tsv"


use rule render_direct_shear as render_track_check_job with:
    input:
        **scene_sources("track_check.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/track_check/lambda{{ratio}}_slip{{slip}}_job{{job}}.py",
    params:
        template="track_check.py.j2",
        parameters=lambda wildcards: track_check_parameters(
            config, TRACK_RATIOS[wildcards.ratio], TRACK_SLIPS[wildcards.slip],
            str(Path(TRACK_BED.format(ratio=wildcards.ratio, slip=wildcards.slip)).resolve()),
            job=int(wildcards.job),
            # absolute, as the bed's: the next job's scene loads it
            resume_state=track_job_resume_state(wildcards)),
    log:
        f"{RESULTS}/logs/render_track_check_lambda{{ratio}}_slip{{slip}}_job{{job}}.log",


use rule run_direct_shear as run_track_check_job with:
    input:
        unpack(track_job_inputs),
        scene=rules.render_track_check_job.output.scene,
    output:
        series=f"{TRACK_JOB}.csv",
        summary=f"{TRACK_JOB}.json",
        state=temp(f"{TRACK_JOB}.yade.gz"),
    params:
        outputs={"series.csv": "series", "summary.json": "summary", "state.yade.gz": "state"},
    log:
        f"{RESULTS}/logs/run_track_check_lambda{{ratio}}_slip{{slip}}_job{{job}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_track_check_lambda{{ratio}}_slip{{slip}}_job{{job}}.tsv"


rule join_track_check:
    input:
        series=lambda wildcards: track_job_files(wildcards, ".csv"),
        summaries=lambda wildcards: track_job_files(wildcards, ".json"),
        package=script_package("join_track_check"),
    output:
        series=f"{RESULTS}/dem/track_check/lambda{{ratio,{TRACK_SPLIT}}}_slip{{slip}}.csv",
        summary=f"{RESULTS}/dem/track_check/lambda{{ratio,{TRACK_SPLIT}}}_slip{{slip}}.json",
    log:
        f"{RESULTS}/logs/join_track_check_lambda{{ratio}}_slip{{slip}}.log",
    script:
        "../scripts/join_track_check.py"


rule track_check:
    input:
        series=[f"{case}.csv" for case in TRACK_CASES],
        summaries=[f"{case}.json" for case in TRACK_CASES],
        fits=f"{RESULTS}/fits/grouser_shear_fits.csv",
        influence_fit=INFLUENCE_FIT,
        package=script_package("track_check"),
    output:
        table=f"{RESULTS}/track_check/track_check.csv",
        figure=report(f"{RESULTS}/figures/track_check_dem_and_model.png",
                      caption="../report/track_check_dem_and_model.rst", category="Traction"),
    params:
        soil=config["soil"],
        phases=config["traction"]["phases_per_period"],
        law=TRACTION_LAW,
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/track_check.log",
    script:
        "../scripts/track_check.py"


# A finished case's record, written at once to validation/track_check/runs as well (tracked: a
# slow preset's track check accumulates from one machine to the next; dpnc.track_check_records)
rule record_track_check:
    input:
        series=f"{RESULTS}/dem/track_check/lambda{{ratio}}_slip{{slip}}.csv",
        summary=f"{RESULTS}/dem/track_check/lambda{{ratio}}_slip{{slip}}.json",
        package=script_package("record_track_check"),
    output:
        record=f"{RESULTS}/track_check/records/lambda{{ratio}}_slip{{slip}}.json",
    params:
        logs=track_case_logs,
        records=TRACK_RECORDS_FOLDER,
    log:
        f"{RESULTS}/logs/record_track_check_lambda{{ratio}}_slip{{slip}}.log",
    script:
        "../scripts/record_track_check.py"


# snakemake -j2 track_check_records: every case of the config's fidelity still without a record
rule track_check_records:
    input:
        [f"{RESULTS}/track_check/records/{case}.json" for case in TRACK_NEW_RECORDS],
