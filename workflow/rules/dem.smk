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


rule run_grouser_bed:
    input:
        scene=rules.render_grouser_bed.output.scene,
    output:
        state=grouser_bed_state("{seed}"),
        summary=f"{RESULTS}/dem/grouser_bed_seed{{seed}}.json",
    params:
        timeout_s=DEM_TIMEOUT_S,
        precision="double",
        outputs={"bed.yade.gz": "state", "summary.json": "summary"},
    threads: DEM_THREADS
    resources:
        **DEM_RESOURCES,
    log:
        f"{RESULTS}/logs/run_grouser_bed_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_bed_seed{{seed}}.tsv"
    script:
        "../scripts/run_scene.py"


rule run_grouser_shear:
    input:
        scene=rules.render_grouser_shear.output.scene,
        bed=grouser_bed_state("{seed}"),
    output:
        curve=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.csv",
        summary=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.json",
    params:
        timeout_s=DEM_TIMEOUT_S,
        precision="double",
        outputs={"curve.csv": "curve", "summary.json": "summary"},
    threads: DEM_THREADS
    resources:
        **DEM_RESOURCES,
    log:
        f"{RESULTS}/logs/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.tsv"
    script:
        "../scripts/run_scene.py"


rule collect_direct_shear:
    input:
        curves=direct_shear_curves(),
        summaries=scene_summaries(direct_shear_curves()),
        package=package_sources("curves", "laws", "io"),
    output:
        table=f"{RESULTS}/dem/direct_shear_curves.csv",
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/collect_direct_shear.log",
    script:
        "../scripts/collect_curves.py"
