# The speed-accuracy study (snakemake -j2 fidelity): the reference scenes over a ladder of each
# knob and at each preset, their cost and error side by side, and the Pareto front.
# Every run is named by all its knobs, so a level that two ladders share runs once. Its runs and
# the functions that name their files are in common.smk.


wildcard_constraints:
    level=r"[a-z0-9._]+",


# renderings, like every rendering (direct_shear.smk): no cluster job
localrules: render_fidelity_direct_shear, render_fidelity_grouser_bed, render_fidelity_grouser_shear


use rule render_direct_shear as render_fidelity_direct_shear with:
    input:
        **scene_sources("direct_shear.py.j2", "fidelity"),
    output:
        scene=f"{FIDELITY_RESULTS}/scenes/direct_shear_{{level}}.py",
    params:
        parameters=lambda wildcards: fidelity_direct_shear_parameters(
            config, FIDELITY_STUDY, FIDELITY_LEVELS["direct_shear"][wildcards.level]),
    log:
        f"{FIDELITY_RESULTS}/logs/render_direct_shear_{{level}}.log",


use rule render_direct_shear as render_fidelity_grouser_bed with:
    input:
        **scene_sources("grouser_bed.py.j2", "fidelity"),
    output:
        scene=f"{FIDELITY_RESULTS}/scenes/grouser_bed_{{level}}.py",
    params:
        template="grouser_bed.py.j2",
        parameters=lambda wildcards: fidelity_grouser_bed_parameters(config, FIDELITY_BEDS[wildcards.level]),
    log:
        f"{FIDELITY_RESULTS}/logs/render_grouser_bed_{{level}}.log",


use rule render_direct_shear as render_fidelity_grouser_shear with:
    input:
        **scene_sources("grouser_shear.py.j2", "fidelity"),
    output:
        scene=f"{FIDELITY_RESULTS}/scenes/grouser_shear_{{level}}.py",
    params:
        template="grouser_shear.py.j2",
        parameters=lambda wildcards: fidelity_grouser_shear_parameters(
            config, FIDELITY_STUDY, FIDELITY_LEVELS["grouser_shear"][wildcards.level],
            str((Path(fidelity_bed_run(wildcards)) / "bed.yade.gz").resolve())),
    log:
        f"{FIDELITY_RESULTS}/logs/render_grouser_shear_{{level}}.log",


rule run_fidelity_direct_shear:
    input:
        scene=rules.render_fidelity_direct_shear.output.scene,
    output:
        # the scene's files and outcome.json, or outcome.json alone naming why the run failed
        run=directory(f"{FIDELITY_RESULTS}/runs/direct_shear_{{level}}"),
    params:
        timeout_s=DEM_TIMEOUT_S,
        precision=fidelity_precision("direct_shear"),
        files=["curve.csv", "summary.json"],
    threads: DEM_THREADS
    resources:
        **DEM_RESOURCES,
    log:
        f"{FIDELITY_RESULTS}/logs/run_direct_shear_{{level}}.log",
    benchmark:
        f"{FIDELITY_RESULTS}/benchmarks/run_direct_shear_{{level}}.tsv"
    script:
        "../scripts/run_fidelity_scene.py"


# Every other run of the fidelity and convergence studies is this rule (use rule ... with:) with
# its own scene, run folder, precision, the scene's files it keeps, log and benchmark.
use rule run_fidelity_direct_shear as run_fidelity_grouser_bed with:
    input:
        scene=rules.render_fidelity_grouser_bed.output.scene,
    output:
        # the scene's files and outcome.json, or outcome.json alone naming why the run failed
        run=directory(f"{FIDELITY_RESULTS}/runs/grouser_bed_{{level}}"),
    params:
        precision=fidelity_precision("grouser_bed"),
        files=["bed.yade.gz", "summary.json"],
    log:
        f"{FIDELITY_RESULTS}/logs/run_grouser_bed_{{level}}.log",
    benchmark:
        f"{FIDELITY_RESULTS}/benchmarks/run_grouser_bed_{{level}}.tsv"


use rule run_fidelity_direct_shear as run_fidelity_grouser_shear with:
    input:
        scene=rules.render_fidelity_grouser_shear.output.scene,
        bed=fidelity_bed_run,
    output:
        # the scene's files and outcome.json, or outcome.json alone naming why the run failed
        run=directory(f"{FIDELITY_RESULTS}/runs/grouser_shear_{{level}}"),
    params:
        precision=fidelity_precision("grouser_shear"),
        files=["curve.csv", "summary.json"],
    log:
        f"{FIDELITY_RESULTS}/logs/run_grouser_shear_{{level}}.log",
    benchmark:
        f"{FIDELITY_RESULTS}/benchmarks/run_grouser_shear_{{level}}.tsv"


rule fidelity:
    input:
        direct_shear_runs=fidelity_runs("direct_shear"),
        direct_shear_benchmarks=fidelity_runs("direct_shear", "benchmarks", ".tsv"),
        grouser_runs=fidelity_runs("grouser_shear"),
        grouser_benchmarks=fidelity_runs("grouser_shear", "benchmarks", ".tsv"),
        bed_benchmarks=fidelity_runs("grouser_bed", "benchmarks", ".tsv"),
        package=script_package("fidelity_study", "scenes.geometry"),
    output:
        ladders=f"{FIDELITY_RESULTS}/fidelity_ladders.csv",
        seeds=f"{FIDELITY_RESULTS}/fidelity_seed_scatter.csv",
        presets=f"{FIDELITY_RESULTS}/fidelity_presets.csv",
        budget=f"{FIDELITY_RESULTS}/fidelity_budget.json",
        figure=report(f"{FIDELITY_RESULTS}/figures/fidelity_pareto.png",
                      caption="../report/fidelity_pareto.rst", category="Fidelity"),
    params:
        # what the analysis reads (not the whole config: adding a lambda must not rerun it)
        study_config={key: config[key] for key in ("fidelity_study", "fidelity_presets", "dem_soil",
                                                   "direct_shear")},
        grouser_normal_stress_pa=grouser_normal_stress(config),
        # the runs' logs end in their own CPU time, which the benchmarks sample only every 30 s
        direct_shear_logs=fidelity_runs("direct_shear", "logs", ".log"),
        grouser_logs=fidelity_runs("grouser_shear", "logs", ".log"),
        bed_logs=fidelity_runs("grouser_bed", "logs", ".log"),
    log:
        f"{FIDELITY_RESULTS}/logs/fidelity.log",
    script:
        "../scripts/fidelity_study.py"
