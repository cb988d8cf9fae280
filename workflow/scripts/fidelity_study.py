"""The fidelity study's tables, the preset within the error budget and the Pareto figure
(Snakemake script).  A run that ended in a named failure is a row with its reason."""

import logging
from pathlib import Path

from dpnc.curves import read_curve, read_summary, summary_curve_rows
from dpnc.fidelity import (
    FidelityStudy,
    failed_run,
    ladder_table,
    measure_run,
    preset_for_budget,
    preset_table,
    read_benchmark,
    seed_scatter_table,
)
from dpnc.fidelity_figures import plot_fidelity_pareto
from dpnc.io import atomic_output, configure_logging, write_json
from dpnc.runner import read_outcome


def main(snakemake):
    configure_logging(snakemake.log[0])
    config = snakemake.params.study_config
    study = FidelityStudy.from_config(config)
    beds = {
        Path(path).stem.removeprefix("run_grouser_bed_"): read_benchmark(path, log)
        for path, log in zip(snakemake.input.bed_benchmarks, snakemake.params.bed_logs, strict=True)
    }
    normal_stress = {
        "direct_shear": 1e3 * study.normal_stress_kpa,
        "grouser_shear": snakemake.params.grouser_normal_stress_pa,
    }
    inputs = {
        "direct_shear": (
            snakemake.input.direct_shear_runs,
            snakemake.input.direct_shear_benchmarks,
            snakemake.params.direct_shear_logs,
        ),
        "grouser_shear": (
            snakemake.input.grouser_runs,
            snakemake.input.grouser_benchmarks,
            snakemake.params.grouser_logs,
        ),
    }
    records = {}
    for scene, (runs, benchmarks, logs) in inputs.items():
        for level, run, benchmark, log in zip(
            study.levels(scene).values(), runs, benchmarks, logs, strict=True
        ):
            bed = beds[study.bed_level(level).name] if scene == "grouser_shear" else None
            outcome = read_outcome(run)
            if outcome["status"] == "ok":
                curve, summary = Path(run) / "curve.csv", Path(run) / "summary.json"
                data = read_curve(curve, expected_rows=summary_curve_rows(curve, summary))
                record = measure_run(
                    scene,
                    level,
                    data,
                    read_summary(summary, {}),
                    read_benchmark(benchmark, log),
                    config,
                    normal_stress[scene],
                    bed_benchmark=bed,
                )
                logging.info(
                    "%s %s: tau_max %.0f Pa, %.0f s CPU",
                    scene,
                    level.name,
                    record.tau_max_pa,
                    record.cpu_time_s,
                )
            else:
                record = failed_run(scene, level, outcome["reason"], read_benchmark(benchmark, log), bed)
                logging.warning(
                    "%s %s failed (%s): %s", scene, level.name, outcome["reason"], outcome["detail"]
                )
            records[(scene, level.name)] = record
    ladders = ladder_table(study, records)
    seeds = seed_scatter_table(study, records)
    presets = preset_table(study, records)
    budget = preset_for_budget(presets, study.error_budget)
    for table, path in (
        (ladders, snakemake.output.ladders),
        (seeds, snakemake.output.seeds),
        (presets, snakemake.output.presets),
    ):
        with atomic_output(path) as temporary:
            table.to_csv(temporary, index=False)
    write_json(snakemake.output.budget, budget)
    plot_fidelity_pareto(ladders, presets, study.error_budget, snakemake.output.figure)
    logging.info("preset within the %.0f %% budget: %s", 100 * study.error_budget, budget["preset"])


main(snakemake)  # noqa: F821 (Snakemake injects the snakemake object)
