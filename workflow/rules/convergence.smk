# The convergence study (snakemake -j2 convergence, issue 27; dpnc/convergence.py): direct shear
# and the grouser scene over a speed ladder and a damping ladder, every rung on every packing
# seed. Each run ends in a record, written at once into the tracked folder
# validation/convergence/runs as well as results/; the tables there are built from all the
# records. A run whose record is in that folder is not part of the DAG at all, so it never
# reruns: not on a machine without results/, not after an edit of the package (the records name
# their commit). A record of another scene (its soil, geometry or scene parameters changed since:
# the record's scene_digest) does not count, and its run runs again. To rerun one, delete it.
# Its runs and the functions that name their files are in common.smk.


wildcard_constraints:
    convergence_run=r"(direct_shear|grouser_shear)_[a-z0-9._]+",
    convergence_bed=r"grouser_bed_r[0-9.]+(_x[0-9.]+)?(_deep[0-9.]+)?_s\d+",


localrules: render_convergence_scene, render_convergence_bed


use rule render_grouser_bed as render_convergence_bed with:
    input:
        **scene_sources("grouser_bed.py.j2", "convergence"),
    output:
        scene=f"{CONVERGENCE_RESULTS}/scenes/{{convergence_bed}}.py",
    params:
        parameters=lambda wildcards: CONVERGENCE_BEDS[wildcards.convergence_bed].bed_parameters(config),
    log:
        f"{CONVERGENCE_RESULTS}/logs/render_{{convergence_bed}}.log",


use rule render_direct_shear as render_convergence_scene with:
    input:
        templates=lambda wildcards: template_sources(
            CONVERGENCE_TEMPLATES[CONVERGENCE_RUNS[wildcards.convergence_run].scene]),
        package=script_package("render_scene", "convergence"),
    output:
        scene=f"{CONVERGENCE_RESULTS}/scenes/{{convergence_run}}.py",
    params:
        template=lambda wildcards: CONVERGENCE_TEMPLATES[CONVERGENCE_RUNS[wildcards.convergence_run].scene],
        parameters=convergence_scene_parameters,
    log:
        f"{CONVERGENCE_RESULTS}/logs/render_{{convergence_run}}.log",


use rule run_fidelity_direct_shear as run_convergence_bed with:
    input:
        scene=rules.render_convergence_bed.output.scene,
    output:
        # the scene's files and outcome.json, or outcome.json alone naming why the run failed
        run=directory(f"{CONVERGENCE_RESULTS}/runs/{{convergence_bed}}"),
    params:
        precision="double",
        files=["bed.yade.gz", "summary.json"],
    log:
        f"{CONVERGENCE_RESULTS}/logs/run_{{convergence_bed}}.log",
    benchmark:
        f"{CONVERGENCE_RESULTS}/benchmarks/run_{{convergence_bed}}.tsv"


use rule run_fidelity_direct_shear as run_convergence_scene with:
    input:
        scene=rules.render_convergence_scene.output.scene,
        bed=convergence_bed_run,
    output:
        # the scene's files and outcome.json, or outcome.json alone naming why the run failed
        run=directory(f"{CONVERGENCE_RESULTS}/runs/{{convergence_run}}"),
    params:
        precision="double",
        files=["curve.csv", "summary.json"],
    log:
        f"{CONVERGENCE_RESULTS}/logs/run_{{convergence_run}}.log",
    benchmark:
        f"{CONVERGENCE_RESULTS}/benchmarks/run_{{convergence_run}}.tsv"


rule record_convergence_run:
    input:
        run=rules.run_convergence_scene.output.run,
        benchmark=rules.run_convergence_scene.benchmark,
        bed_benchmark=lambda wildcards: [
            f"{CONVERGENCE_RESULTS}/benchmarks/run_{Path(bed).name}.tsv"
            for bed in convergence_bed_run(wildcards)],
        package=script_package("record_convergence_run"),
    output:
        record=f"{CONVERGENCE_RESULTS}/records/{{convergence_run}}.json",
    params:
        run=lambda wildcards: CONVERGENCE_RUNS[wildcards.convergence_run],
        # the jobs' logs end in their own CPU time, which the benchmarks sample only every 30 s
        run_log=lambda wildcards: f"{CONVERGENCE_RESULTS}/logs/run_{wildcards.convergence_run}.log",
        bed_logs=lambda wildcards: [
            f"{CONVERGENCE_RESULTS}/logs/run_{Path(bed).name}.log" for bed in convergence_bed_run(wildcards)],
    log:
        f"{CONVERGENCE_RESULTS}/logs/record_{{convergence_run}}.log",
    script:
        "../scripts/record_convergence_run.py"


rule convergence:
    input:
        new_records=[f"{CONVERGENCE_RESULTS}/records/{name}.json" for name in CONVERGENCE_NEW_RUNS],
        package=script_package("convergence_study"),
    output:
        ladders=f"{RECORDS_FOLDER}/ladders.csv",
        extrapolation=f"{RECORDS_FOLDER}/extrapolation.csv",
        preset_check=f"{RECORDS_FOLDER}/preset_check.csv",
        figure=report(f"{CONVERGENCE_RESULTS}/figures/convergence.png",
                      caption="../report/convergence.rst", category="Fidelity"),
    params:
        records=CONVERGENCE_RECORDS,
    log:
        f"{CONVERGENCE_RESULTS}/logs/convergence.log",
    script:
        "../scripts/convergence_study.py"
