# Render the DEM scenes from templates/ into standalone YADE scripts.
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters

# A rendering fills a template in about a second: it runs where Snakemake runs, never as a
# cluster job that would wait in the queue for it.
localrules: render_direct_shear, render_grouser_bed, render_grouser_shear


# The rendering of a scene: its template filled with its parameters (dpnc.scenes computes them
# from the config, on the Snakefile side). Every rendering, here and in the influence, track
# check, fidelity and convergence rules, is this rule with its own scene (use rule ... with:):
# the template and package modules where they differ (scene_sources), output, parameters, log.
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


use rule render_direct_shear as render_grouser_bed with:
    input:
        **scene_sources("grouser_bed.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/grouser_bed_seed{{seed}}.py",
    params:
        template="grouser_bed.py.j2",
        parameters=lambda wildcards: grouser_bed_parameters(config, packing_seed=int(wildcards.seed)),
    log:
        f"{RESULTS}/logs/render_grouser_bed_seed{{seed}}.log",


use rule render_direct_shear as render_grouser_shear with:
    input:
        **scene_sources("grouser_shear.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/grouser_shear_lambda{{ratio}}_seed{{seed}}.py",
    params:
        template="grouser_shear.py.j2",
        # the scene loads its seed's bed by its absolute path (a script runnable by hand)
        parameters=lambda wildcards: grouser_shear_parameters(
            config,
            GROUSER_RATIOS[wildcards.ratio],
            str(Path(grouser_bed_state(wildcards.seed)).resolve()),
            packing_seed=int(wildcards.seed),
        ),
    log:
        f"{RESULTS}/logs/render_grouser_shear_lambda{{ratio}}_seed{{seed}}.log",
