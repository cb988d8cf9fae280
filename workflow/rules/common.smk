# Targets and helpers shared by the rules: result folders, wildcard values, package sources.
from pathlib import Path

from dpnc.config import format_wildcard
from dpnc.scenes import template_sources

FIDELITY = config["fidelity"]
RESULTS = f"results/{FIDELITY}"
NORMAL_STRESSES_KPA = {format_wildcard(s): float(s) for s in config["direct_shear"]["normal_stresses_kpa"]}
GROUSER_RATIOS = {format_wildcard(ratio): float(ratio) for ratio in config["grouser"]["lambdas"]}
GROUSER_BED_STATE = f"{RESULTS}/dem/grouser_bed.yade.gz"
# Edits to the package are not a rerun trigger by themselves: rules name the modules they use.
PACKAGE = Path(workflow.basedir) / "dpnc"


def package_sources(*modules):
    return [str(PACKAGE / f"{module}.py") for module in modules]


wildcard_constraints:
    sigma=r"\d+(\.\d+)?",
    ratio=r"\d+(\.\d+)?",


def direct_shear_curves(wildcards=None):
    return expand(f"{RESULTS}/dem/direct_shear_{{sigma}}kpa.csv", sigma=NORMAL_STRESSES_KPA)


def grouser_shear_curves(wildcards=None):
    return expand(f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}.csv", ratio=GROUSER_RATIOS)
