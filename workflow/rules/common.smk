# Targets and helpers that the study files (workflow/rules/*.smk, one per study) use. Result
# folders, wildcard values, package sources, job resources, and each study's runs with the
# functions that name their files (Snakemake's linter wants a rule file's functions here).
import ast
import functools
from pathlib import Path

from snakemake.logging import logger

from dpnc.autocalibration import TRIALS_FOLDER, apply_calibrated_set
from dpnc.config import format_wildcard, load_schema
from dpnc.scenes import template_sources

FIDELITY = config["fidelity"]
# A calibrated set (snakemake -j2 calibrate) replaces the config's micro-parameters in the study.
CALIBRATE_RESULTS = "results/calibrate"
CALIBRATED_DEM_SOIL = f"{CALIBRATE_RESULTS}/calibrated_dem_soil.yaml"
CALIBRATION_TRIALS = f"{TRIALS_FOLDER}/trials.csv"  # tracked: the trials outlive a machine
CONFIG_DEM_SOIL = dict(config["dem_soil"])
CALIBRATED_SET = apply_calibrated_set(config, CALIBRATED_DEM_SOIL)
if CALIBRATED_SET:
    logger.info(f"dem_soil from {CALIBRATED_DEM_SOIL}: {CALIBRATED_SET['dem_soil']}")
RESULTS = f"results/{FIDELITY}"
NORMAL_STRESSES_KPA = {format_wildcard(s): float(s) for s in config["direct_shear"]["normal_stresses_kpa"]}
GROUSER_RATIOS = {format_wildcard(ratio): float(ratio) for ratio in config["grouser"]["lambdas"]}
GROUSER_SEEDS = [int(seed) for seed in config["grouser"]["packing_seeds"]]
# The fitted law the traction, the influence-range traction and the track check use: the
# config's traction.law, else the schema's default.
TRACTION_LAW = config["traction"].get(
    "law", load_schema()["properties"]["traction"]["properties"]["law"]["default"])
# Edits to the package are not a rerun trigger by themselves: a rule's package= input is the
# modules it uses, computed from its script's imports (script_package).
PACKAGE = Path(workflow.basedir) / "dpnc"
SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"


def _module_path(name):
    """The file of the package's module ``name``, dotted below dpnc: ``config`` is dpnc/config.py,
    ``scenes.geometry`` dpnc/scenes/geometry.py, ``scenes`` (a package) dpnc/scenes/__init__.py and
    ``__init__`` dpnc/__init__.py."""
    path = PACKAGE.joinpath(*name.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


@functools.cache
def _package_imports(path):
    """The package's modules (dotted below dpnc, see _module_path) that the Python file ``path``
    imports, anywhere in it (a function's own imports too): ``import dpnc.x``, ``from dpnc.x
    import ...``, ``from dpnc.x import y`` with y a module (x and x.y), ``from dpnc import x``
    (``__init__`` for a name of the package's own, such as ``__version__``) and, inside the
    package, ``from .x import ...`` (from the importing module's own package)."""
    path = Path(path).resolve()
    tree = ast.parse(path.read_text(), filename=str(path))
    inside = path.is_relative_to(PACKAGE.resolve())
    here = path.parent.relative_to(PACKAGE.resolve()).parts if inside else ()
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "dpnc":
                    names.add(".".join(parts[1:]) or "__init__")
        elif isinstance(node, ast.ImportFrom):
            parts = node.module.split(".") if node.module else []
            if node.level == 0 and parts[:1] != ["dpnc"]:
                continue
            if node.level and (not inside or node.level - 1 > len(here)):
                raise ValueError(f"{path}: a relative import from outside the package, level {node.level}")
            package = parts[1:] if node.level == 0 else [*here[: len(here) - node.level + 1], *parts]
            if package:
                names.add(".".join(package))
            for alias in node.names:  # a module imported by name; from dpnc import a name of its own
                inner = ".".join([*package, alias.name])
                if _module_path(inner).exists():
                    names.add(inner)
                elif not package:
                    names.add("__init__")
    return frozenset(names)


def script_package(script, *modules):
    """A rule's package= input: the package's modules that workflow/scripts/<script>.py imports,
    directly or through other modules of the package (a package's __init__.py with each of its
    modules), and ``modules`` (those whose functions the rule calls on the Snakefile side, such
    as dpnc.scenes' builder of a rendering) with what they import in turn; sorted paths."""
    found, todo = set(), [*_package_imports(SCRIPTS / f"{script}.py"), *modules]
    while todo:
        name = todo.pop()
        if name in found:
            continue
        path = _module_path(name)
        if not path.exists():
            raise ValueError(f"{script}: imports dpnc.{name}, which is not {path}")
        found.add(name)
        todo.extend(_package_imports(path))
        if "." in name:  # importing dpnc.x.y runs dpnc/x/__init__.py first
            todo.append(name.rpartition(".")[0])
    return [str(_module_path(name)) for name in sorted(found)]


def scene_sources(template, *modules):
    """A rendering's inputs: the template with the partials it includes, and the package modules
    that build its parameters (the template's builder in dpnc.scenes, and ``modules`` that call
    it, on the Snakefile side) and render it."""
    builder = f"scenes.{Path(template).name.removesuffix('.py.j2')}"
    return {"templates": template_sources(template),
            "package": script_package("render_scene", builder, *modules)}


# What a job that runs no DEM asks of a cluster (profiles/slurm; a local run ignores runtime and
# mem_mb): it reads curves and tables and draws figures, in at most 12 s and 190 MB each on the
# tiny draft study (measured), so the study's larger tables fit with room. runtime in minutes,
# mem_mb in MB.
ANALYSIS_RESOURCES = {"runtime": 15, "mem_mb": 1000}
# What every DEM run asks for: the config's threads, and the timeout after which dpnc.runner
# kills the scene (reason timeout); a cluster gets that time with 5 minutes to spare, and 2 GB.
DEM_THREADS = config["dem_run"]["threads"]
DEM_TIMEOUT_S = 60.0 * config["dem_run"]["timeout_min"]
DEM_RESOURCES = {"runtime": int(config["dem_run"]["timeout_min"]) + 5, "mem_mb": 2000}


wildcard_constraints:
    sigma=r"\d+(\.\d+)?",
    ratio=r"\d+(\.\d+)?",
    seed=r"\d+",


# ---- the soil study and the grouser sweep (direct_shear.smk, grouser_sweep.smk) ------------------
# Direct-shear runs: every normal stress once per packing seed (replicates), in one fixed order
# that the curve list and the per-curve parameters share.
DIRECT_SHEAR_RUNS = [(sigma, int(seed)) for sigma in NORMAL_STRESSES_KPA
                     for seed in config["direct_shear"]["packing_seeds"]]


def direct_shear_curves(wildcards=None):
    return [f"{RESULTS}/dem/direct_shear_{sigma}kpa_seed{seed}.csv" for sigma, seed in DIRECT_SHEAR_RUNS]


def scene_summaries(curves):
    """The scene summary written beside each curve (``<name>.json``): what the scene was."""
    return [curve.removesuffix(".csv") + ".json" for curve in curves]


def grouser_bed_state(seed):
    """The consolidated grouser bed of one packing seed (``seed``: a number or a wildcard)."""
    return f"{RESULTS}/dem/grouser_bed_seed{seed}.yade.gz"


def grouser_shear_curves(wildcards=None):
    """Every lambda on every seed's bed (the grouser sweep), lambda by lambda."""
    return expand(
        f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.csv", ratio=GROUSER_RATIOS, seed=GROUSER_SEEDS
    )


# ---- the fidelity study (fidelity.smk) -----------------------------------------------------------
from dpnc.fidelity import (SCENES, FidelityStudy, fidelity_direct_shear_parameters,
                           fidelity_grouser_bed_parameters, fidelity_grouser_shear_parameters)
from dpnc.scenes.geometry import grouser_normal_stress

FIDELITY_STUDY = FidelityStudy.from_config(config)
FIDELITY_RESULTS = "results/fidelity_study"
FIDELITY_LEVELS = {scene: FIDELITY_STUDY.levels(scene) for scene in SCENES}
FIDELITY_BEDS = FIDELITY_STUDY.beds()


def fidelity_bed_run(wildcards):
    level = FIDELITY_LEVELS["grouser_shear"][wildcards.level]
    return f"{FIDELITY_RESULTS}/runs/grouser_bed_{FIDELITY_STUDY.bed_level(level).name}"


def fidelity_precision(scene):
    def precision(wildcards):
        levels = FIDELITY_BEDS if scene == "grouser_bed" else FIDELITY_LEVELS[scene]
        return levels[wildcards.level].precision
    return precision


def fidelity_runs(kind, folder="runs", suffix=""):
    names = FIDELITY_BEDS if kind == "grouser_bed" else FIDELITY_LEVELS[kind]
    prefix = "run_" if folder in ("benchmarks", "logs") else ""
    return [f"{FIDELITY_RESULTS}/{folder}/{prefix}{kind}_{name}{suffix}" for name in names]


# ---- the convergence study (convergence.smk) -----------------------------------------------------
from dpnc.convergence import RECORDS_FOLDER, ConvergenceStudy, missing_runs

CONVERGENCE_STUDY = ConvergenceStudy.from_config(config)
CONVERGENCE_RUNS = CONVERGENCE_STUDY.runs(config)
CONVERGENCE_BEDS = CONVERGENCE_STUDY.beds(config)
CONVERGENCE_RESULTS = "results/convergence"
CONVERGENCE_RECORDS = f"{RECORDS_FOLDER}/runs"
CONVERGENCE_NEW_RUNS = missing_runs(CONVERGENCE_RUNS, CONVERGENCE_RECORDS, config)
CONVERGENCE_TEMPLATES = {"direct_shear": "direct_shear.py.j2", "grouser_shear": "grouser_shear.py.j2"}

# ---- the scale transfer (scale_transfer.smk): grouser scenes of other sizes, run and recorded by
# the convergence study's rules (its scene at the model height is the convergence study's own run)
from dpnc.scale_transfer import TABLES as SCALE_TRANSFER_TABLES, ScaleTransferStudy

SCALE_TRANSFER_STUDY = ScaleTransferStudy.from_config(config)
SCALE_TRANSFER_RUNS = SCALE_TRANSFER_STUDY.runs(config)
SCALE_TRANSFER_NEW_RUNS = missing_runs(SCALE_TRANSFER_RUNS, CONVERGENCE_RECORDS, config)

# ---- the operating strength (operating_strength.smk): direct shears at the grouser stress and a
# little above, run and recorded by the convergence study's rules as well
from dpnc.operating_strength import LINE as OPERATING_STRENGTH_LINE, TABLE as OPERATING_STRENGTH_TABLE
from dpnc.operating_strength import OperatingStrengthStudy

OPERATING_STRENGTH_STUDY = OperatingStrengthStudy.from_config(config)
OPERATING_STRENGTH_RUNS = OPERATING_STRENGTH_STUDY.runs(config)
OPERATING_STRENGTH_NEW_RUNS = missing_runs(OPERATING_STRENGTH_RUNS, CONVERGENCE_RECORDS, config)
CONVERGENCE_RUNS = {**CONVERGENCE_RUNS, **SCALE_TRANSFER_RUNS, **OPERATING_STRENGTH_RUNS}
CONVERGENCE_BEDS = {**CONVERGENCE_BEDS, **SCALE_TRANSFER_STUDY.beds(config)}


def convergence_bed_run(wildcards):
    """The bed run folder of a grouser run; none for direct shear."""
    run = CONVERGENCE_RUNS[wildcards.convergence_run]
    return [f"{CONVERGENCE_RESULTS}/runs/{run.bed_name}"] if run.scene == "grouser_shear" else []


def convergence_scene_parameters(wildcards):
    run = CONVERGENCE_RUNS[wildcards.convergence_run]
    bed = Path(f"{CONVERGENCE_RESULTS}/runs/{run.bed_name}/bed.yade.gz").resolve()
    return run.parameters(config, str(bed) if run.scene == "grouser_shear" else None)


# ---- the track check (track_check.smk): a case's run in one DEM job, or a chain of jobs of
# track_check.periods_per_job periods joined into the series one job writes
import re

from dpnc.scenes.track_check import track_check_jobs

TRACK_RATIOS = {format_wildcard(ratio): float(ratio) for ratio in config["track_check"]["lambdas"]}
TRACK_SLIPS = {format_wildcard(slip): float(slip) for slip in config["track_check"]["slips"]}
TRACK_BED = f"{RESULTS}/dem/track_check/bed_lambda{{ratio}}_slip{{slip}}.yade.gz"
TRACK_CASES = expand(f"{RESULTS}/dem/track_check/lambda{{ratio}}_slip{{slip}}", ratio=TRACK_RATIOS,
                     slip=TRACK_SLIPS)
TRACK_JOBS = {name: track_check_jobs(config, ratio) for name, ratio in TRACK_RATIOS.items()}
TRACK_JOB = f"{RESULTS}/dem/track_check/lambda{{ratio}}_slip{{slip}}_job{{job}}"


def _track_ratio_pattern(split):
    """A wildcard pattern of the lambdas whose runs are split into jobs (split) or not."""
    names = [re.escape(name) for name, jobs in TRACK_JOBS.items() if (len(jobs) > 1) == split]
    return f"(?:{'|'.join(names)})" if names else "(?!)"


TRACK_WHOLE = _track_ratio_pattern(False)
TRACK_SPLIT = _track_ratio_pattern(True)


def track_job_files(wildcards, suffix, job=None):
    """The files of one job (default: every job) of a split case that end in suffix."""
    jobs = range(len(TRACK_JOBS[wildcards.ratio])) if job is None else [job]
    return [TRACK_JOB.format(ratio=wildcards.ratio, slip=wildcards.slip, job=k) + suffix for k in jobs]


def track_job_inputs(wildcards):
    """A job's bed (the first job) or the state the job before saved."""
    job = int(wildcards.job)
    return {"bed": TRACK_BED} if job == 0 else {"state": track_job_files(wildcards, ".yade.gz", job - 1)[0]}


def track_job_resume_state(wildcards):
    """The absolute path of the state a job goes on from (as the bed's: its scene loads it)."""
    job = int(wildcards.job)
    return str(Path(track_job_files(wildcards, ".yade.gz", job - 1)[0]).resolve()) if job else None


def track_case_logs(wildcards):
    """The DEM logs of a case, its bed's and its run's (each job's), which end in their CPU time."""
    case = f"lambda{wildcards.ratio}_slip{wildcards.slip}"
    jobs = TRACK_JOBS[wildcards.ratio]
    runs = [f"run_track_check_{case}.log"] if len(jobs) == 1 else [
        f"run_track_check_{case}_job{job}.log" for job in range(len(jobs))]
    return [f"{RESULTS}/logs/{name}" for name in [f"run_track_bed_{case}.log", *runs]]


# The track-check records (track_check.smk): the config's cases at its fidelity with no record of
# the scenes it makes now in validation/track_check/runs
from dpnc.track_check_records import TRACK_RECORDS_FOLDER, missing_track_cases

TRACK_NEW_RECORDS = missing_track_cases(config)
