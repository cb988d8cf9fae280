# The soil study (docs/model.md section 5.1): the direct-shear scene at every normal stress on
# every packing seed, rendered and run, its curves collected, and the calibration check (the
# Mohr-Coulomb line through the peaks against the soil target). Its rendering and its run are
# every other study's too (use rule ... with:).
from dpnc.scenes.direct_shear import direct_shear_parameters


# A rendering fills a template in about a second: it runs where Snakemake runs, never as a
# cluster job that would wait in the queue for it (likewise every rendering, in every study file).
localrules: render_direct_shear


# The rendering of a scene: its template filled with its parameters (dpnc.scenes computes them
# from the config, on the Snakefile side). Every rendering, here and in the other study files,
# is this rule with its own scene (use rule ... with:): the template and package modules where
# they differ (scene_sources), output, parameters, log.
rule render_direct_shear:
    input:
        **scene_sources("direct_shear.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/direct_shear_{{sigma}}kpa_seed{{seed}}.py",
    params:
        template="direct_shear.py.j2",
        parameters=lambda wildcards: direct_shear_parameters(
            config, NORMAL_STRESSES_KPA[wildcards.sigma], packing_seed=int(wildcards.seed)),
    log:
        f"{RESULTS}/logs/render_direct_shear_{{sigma}}kpa_seed{{seed}}.log",
    script:
        "../scripts/render_scene.py"


# A run: one scene per job (a job's failure is Snakemake's failure), no network port, explicit
# threads, a timeout, a log with progress and a benchmark per run. Every other run of a scene
# (the grouser sweep's, the influence range's, the track check's) is this rule with its own
# scene (use rule ... with:): its inputs, outputs and the scene's files they come from, log and
# benchmark; the fidelity and convergence studies' runs are run_fidelity_direct_shear.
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


# The calibration check: Mohr-Coulomb line through the direct-shear peaks against the soil target.
rule calibration_check:
    input:
        curves=direct_shear_curves(),
        summaries=scene_summaries(direct_shear_curves()),
        package=script_package("calibration_check"),
    output:
        peaks=f"{RESULTS}/calibration/peaks.csv",
        check=f"{RESULTS}/calibration/mohr_coulomb.json",
        figure=report(f"{RESULTS}/figures/fig05_direct_shear_envelope.png",
                      caption="../report/fig05_direct_shear_envelope.rst", category="Calibration"),
    params:
        cohesion_kpa=config["soil"]["cohesion_kpa"],
        friction_angle_deg=config["soil"]["friction_angle_deg"],
        peak_window_mm=config["calibration"]["peak_window_mm"],
        cohesion_tolerance=config["calibration"]["cohesion_tolerance"],
        friction_angle_tolerance_deg=config["calibration"]["friction_angle_tolerance_deg"],
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/calibration_check.log",
    script:
        "../scripts/calibration_check.py"
