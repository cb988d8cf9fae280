# dpnc: dynamic traction of a deep-sea polymetallic nodule collector (Song et al. 2023).
#   snakemake -j2 all                          the study at the configured fidelity
#   snakemake -j2 all --config fidelity=draft  the same at draft fidelity
#   snakemake -j2 without_fidelity_study --config fidelity=draft   a first result, cheapest
from dpnc.config import read_config_file, validate_config

configfile: "config.yaml"
report: "workflow/report/workflow.rst"


# Stops the run before any job starts: a config file with a key written twice (YAML keeps the
# last silently) names the key and its lines; then every bad key and what it accepts.
for config_path in workflow.configfiles:
    read_config_file(config_path)
validate_config(config)


# One rule file per study (each with its scenes' renderings and runs), after the shared helpers;
# a study that reuses another's rules (use rule ... with:) or results comes after it.
include: "workflow/rules/common.smk"
include: "workflow/rules/direct_shear.smk"
include: "workflow/rules/grouser_sweep.smk"
include: "workflow/rules/traction.smk"
include: "workflow/rules/influence.smk"
include: "workflow/rules/track_check.smk"
include: "workflow/rules/fidelity.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/scale_transfer.smk"
include: "workflow/rules/operating_strength.smk"
include: "workflow/rules/calibrate.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/cost.smk"


rule all:
    input:
        rules.calibration_check.output,
        rules.collect_direct_shear.output,
        expand(rules.fit_laws.output, kind=CURVES_OF_KIND),
        rules.grouser_trend.output,
        rules.traction_study.output,
        rules.influence_range.output,
        rules.influence_traction.output,
        rules.fidelity.output,
        rules.track_check.output,
        rules.study_report.output.html,


# The study without the fidelity study and the report that shows it: every other result at the
# configured fidelity; at draft the cheapest way to a first result (docs/cost.md):
#   snakemake -j2 without_fidelity_study --config fidelity=draft
rule without_fidelity_study:
    input:
        rules.calibration_check.output,
        rules.collect_direct_shear.output,
        expand(rules.fit_laws.output, kind=CURVES_OF_KIND),
        rules.grouser_trend.output,
        rules.traction_study.output,
        rules.influence_range.output,
        rules.influence_traction.output,
        rules.track_check.output,
