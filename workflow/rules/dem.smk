# Run the rendered DEM scenes: one scene per job (a job's failure is Snakemake's failure), no
# network port, explicit threads, a timeout, a log with progress and a benchmark per run.


rule run_direct_shear:
    input:
        scene=rules.render_direct_shear.output.scene,
    output:
        curve=f"{RESULTS}/dem/direct_shear_{{sigma}}kpa_seed{{seed}}.csv",
        summary=f"{RESULTS}/dem/direct_shear_{{sigma}}kpa_seed{{seed}}.json",
    params:
        timeout_s=DEM_TIMEOUT_S,
        precision="double",
        outputs={"curve.csv": "curve", "summary.json": "summary"},
    threads: DEM_THREADS
    resources:
        **DEM_RESOURCES,
    log:
        f"{RESULTS}/logs/run_direct_shear_{{sigma}}kpa_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_direct_shear_{{sigma}}kpa_seed{{seed}}.tsv"
    script:
        "../scripts/run_scene.py"


# Every other run of a scene (the influence range's and the track check's too) is this rule with
# its own scene (use rule ... with:): its inputs, outputs and the scene's files they come from,
# log and benchmark.
use rule run_direct_shear as run_grouser_bed with:
    input:
        scene=rules.render_grouser_bed.output.scene,
    output:
        state=grouser_bed_state("{seed}"),
        summary=f"{RESULTS}/dem/grouser_bed_seed{{seed}}.json",
    params:
        outputs={"bed.yade.gz": "state", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_grouser_bed_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_bed_seed{{seed}}.tsv"


use rule run_direct_shear as run_grouser_shear with:
    input:
        scene=rules.render_grouser_shear.output.scene,
        bed=grouser_bed_state("{seed}"),
    output:
        curve=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.csv",
        summary=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.json",
    params:
        outputs={"curve.csv": "curve", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.tsv"


rule collect_direct_shear:
    input:
        curves=direct_shear_curves(),
        summaries=scene_summaries(direct_shear_curves()),
        package=script_package("collect_curves"),
    output:
        table=f"{RESULTS}/dem/direct_shear_curves.csv",
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/collect_direct_shear.log",
    script:
        "../scripts/collect_curves.py"
