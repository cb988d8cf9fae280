# The study report: one self-contained HTML page (figures copied next to it) with the key
# tables, our numbers beside the paper's, the config and the software versions.
from dpnc.report import CAPTIONS_DIR, CONCLUSIONS_FILE, FIGURES

REPORT_FIGURES = [
    rules.calibration_check.output.figure,
    rules.grouser_trend.output.figure,
    *expand(rules.fit_laws.output.fig_classical, kind=CURVES_OF_KIND),
    *expand(rules.fit_laws.output.fig_magic, kind=CURVES_OF_KIND),
    rules.traction_study.output.fig_static_dynamic,
    rules.traction_study.output.fig_periodicity,
    rules.traction_study.output.fig_fluctuation,
    rules.traction_study.output.fig_traction_slip,
    rules.influence_range.output.fig_fields,
    rules.influence_range.output.fig_length,
    rules.influence_traction.output.figure,
    rules.fidelity.output.figure,
    rules.track_check.output.figure,
]
# Once a calibration has run (and the study uses its set), its history joins the report. It is
# read as params, not inputs, so that the report never asks for the calibration to rerun.
CALIBRATION_HISTORY = ({"trials": str(rules.calibrate.output.trials),
                        "figure": str(rules.calibrate.output.figure)} if CALIBRATED_SET else {})


rule study_report:
    input:
        calibration=rules.calibration_check.output.check,
        direct_shear_fits=f"{RESULTS}/fits/direct_shear_fits.csv",
        grouser_shear_fits=f"{RESULTS}/fits/grouser_shear_fits.csv",
        trend=rules.grouser_trend.output.table,
        traction=rules.traction_study.output.table,
        traction_intervals=rules.traction_study.output.intervals,
        series=rules.traction_study.output.series,
        recommendation=rules.traction_study.output.recommendation,
        fidelity_presets=rules.fidelity.output.presets,
        fidelity_ladders=rules.fidelity.output.ladders,
        fidelity_seeds=rules.fidelity.output.seeds,
        fidelity_budget=rules.fidelity.output.budget,
        track_check=rules.track_check.output.table,
        influence_fit=rules.influence_range.output.fit,
        influence_traction=rules.influence_traction.output.table,
        figures=REPORT_FIGURES,
        templates=[str(Path(workflow.basedir) / "templates/report/report.html.j2")],
        # the figures' titles and captions: the files snakemake --report shows
        captions=sorted({str(CAPTIONS_DIR / caption) for _, caption, _ in FIGURES.values()}),
        package=script_package("study_report"),
    output:
        html=f"{RESULTS}/report/index.html",
        conclusions=f"{RESULTS}/report/{CONCLUSIONS_FILE}",
        figures=[f"{RESULTS}/report/{Path(figure).name}" for figure in
                 REPORT_FIGURES + ([CALIBRATION_HISTORY["figure"]] if CALIBRATION_HISTORY else [])],
    params:
        fidelity=FIDELITY,
        calibrated_set=CALIBRATED_SET,
        calibration_history=CALIBRATION_HISTORY,
        # the committed tables of the convergence study, if any: read, not inputs, so that the
        # report neither waits for that study nor reruns when a record is added
        convergence_tables=[f"{RECORDS_FOLDER}/ladders.csv", f"{RECORDS_FOLDER}/extrapolation.csv"],
        # the committed strength where the vehicle works, if any (read, not inputs, likewise)
        operating_strength=[str(rules.operating_strength.output.table), str(rules.operating_strength.output.line)],
        config=config,
        vehicle=config["vehicle"],
        # a function: the repository is where the workflow is, not a file of it
        repository=lambda wildcards: workflow.basedir,
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/study_report.log",
    script:
        "../scripts/study_report.py"
