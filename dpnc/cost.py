"""What the study's DEM runs cost: the estimate every run prints before its first job, and the
CPU time done and left after each DEM job (issue 31; docs/cost.md).

One DEM run costs, in CPU seconds of one core,

    OVERHEAD_CPU_S + r x CPU_PER_PARTICLE_STEP_S x P x N x (the precision's factor)

P discs (the packed area over the mean disc area, as :mod:`dpnc.config` estimates them), N time
steps (simulated time over the time step the disc size and stiffness give: the consolidation,
the grousers' insertion and settling or the track's settling, then the shear or the slide; the
models of each scene kind below were fitted to the steps the scenes' summaries report), and r
the measured correction of the scene kind: the ratio of measured to modelled CPU time of the
measured runs of that kind nearest in P x N (up to five, a weighted geometric mean), so that an
estimate is a measured cost scaled by particle count and steps. The measured runs are this
machine's earlier runs where there are any (the cost line of a DEM job's log, else its Snakemake
benchmark), else the tracked records: the convergence study's (validation/convergence/runs) and
``validation/costs.csv`` (the costs docs/ gives); a kind without runs of its own on this machine
takes the recorded ratio times this machine's speed against the records (where it has run other
kinds).
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import heapq
import math
import os
import re
import resource
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dpnc.config import ConfigError, format_wildcard
from dpnc.curves import read_summary
from dpnc.scenes.direct_shear import direct_shear_parameters, influence_range_parameters
from dpnc.scenes.estimates import estimated_particles, estimated_timestep_s, shear_duration_s
from dpnc.scenes.grouser_bed import grouser_bed_parameters, track_check_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import SceneFidelity
from dpnc.scenes.track_check import track_check_jobs, track_check_parameters

REPOSITORY = Path(__file__).resolve().parent.parent

# ---- the model --------------------------------------------------------------------------------

# CPU s of a DEM job besides its time steps: the rule script's Python (0.7 s), yade's import
# (1.6 s), the scene's set-up and output (measured on this machine, 2026-12-17).
OVERHEAD_CPU_S = 2.2
# CPU s of one disc for one time step on one core of this machine (draft and smoke direct shear,
# beds and grouser runs: 1.0e-6 to 1.4e-6; 2026-12-17). The scene kinds' own ratios (r) correct it.
CPU_PER_PARTICLE_STEP_S = 1.2e-6
# long double against double (docs/fidelity.md, the fidelity study's precision ladder, 4e4e860):
# 3.3 times the CPU for direct shear, 10.6 for the grouser scene (its bed included)
LONGDOUBLE_FACTOR = {"direct_shear": 3.3, "influence_range": 3.3}
LONGDOUBLE_FACTOR_GROUSER = 10.6

# Simulated time before the shear (fitted to the summaries of the draft runs of the convergence
# study and of the tiny study on this machine, 2026-12-17):
# consolidation of a cloud under a servoed plate to the normal stress sigma, in a box or bed of
# height H: (a + b / sigma) H / 20 mm (direct shear at 3.6, 25 and 100 kPa: 0.061, 0.019 and
# 0.015 s in the 20 mm box; 0.010 s in the tiny study's 10 mm box; grouser beds 0.061-0.073 s)
CONSOLIDATION_TIME_S = 0.0131
CONSOLIDATION_TIME_KPA_S = 0.171
CONSOLIDATION_HEIGHT_M = 0.020
# the track check's bed is consolidated with its blades in place: faster (tiny study: 0.6 times)
TRACK_BED_CONSOLIDATION_FACTOR = 0.6
# the grouser scene pushes the grousers in at this speed (templates/grouser_shear.py.j2), then
# settles at the normal stress for 0.016 s at lambda 0.4 and 0.045 s at lambda 1.4
GROUSER_INSERTION_SPEED_M_S = 0.2
GROUSER_SETTLE_TIME_S = 0.016
GROUSER_SETTLE_TIME_PER_LAMBDA_S = 0.029
# the track settles on its bed (tiny study: 5,200 steps of 2.1 us)
TRACK_SETTLE_TIME_S = 0.011

# Jobs that run no DEM: a rendering takes about a second and a half, an analysis some seconds
# (their cost is an allowance, not a measurement: common.smk's ANALYSIS_RESOURCES has at most
# 12 s each on the tiny draft study)
RENDER_CPU_S = 1.5
ANALYSIS_CPU_S = 6.0

SCENE_KINDS = (
    "direct_shear",
    "grouser_bed",
    "grouser_shear",
    "influence_range",
    "track_bed",
    "track_check",
)
KINDS = (*SCENE_KINDS, "calibration")
KIND_NAMES = {
    "direct_shear": "direct shear",
    "grouser_bed": "grouser bed",
    "grouser_shear": "grouser shear",
    "influence_range": "influence range",
    "track_bed": "track-check bed",
    "track_check": "track check",
    "calibration": "calibration trials",
}


def precision_factor(kind: str, precision: str = "double") -> float:
    if precision != "longdouble":
        return 1.0
    return LONGDOUBLE_FACTOR.get(kind, LONGDOUBLE_FACTOR_GROUSER)


@dataclass(frozen=True)
class SceneWork:
    """What one DEM scene computes: discs, time step and the simulated time of its phases."""

    kind: str
    particles: float
    timestep_s: float
    settle_time_s: float  # consolidation, insertion and settling
    shear_time_s: float  # the shear or the track's slide
    precision: str = "double"

    @property
    def steps(self) -> float:
        return (self.settle_time_s + self.shear_time_s) / self.timestep_s

    @property
    def work(self) -> float:
        """Particle-steps, times the precision's factor."""
        return self.particles * self.steps * precision_factor(self.kind, self.precision)


def modelled_cpu_s(work: float, ratio: float = 1.0) -> float:
    """CPU s of a run of ``work`` particle-steps at the kind's measured ``ratio``."""
    return OVERHEAD_CPU_S + ratio * CPU_PER_PARTICLE_STEP_S * work


def _timestep(parameters: Mapping[str, Any]) -> float:
    """The time step the scene will take (dpnc.scenes.estimates.estimated_timestep_s)."""
    return estimated_timestep_s(
        float(parameters["radius_min_m"]),
        float(parameters["radius_max_m"]),
        float(parameters["particle_density_kg_m3"]),
        float(parameters["young_modulus_pa"]),
        float(parameters["timestep_safety"]),
    )


def _particles(parameters: Mapping[str, Any], area_m2: float) -> float:
    return estimated_particles(float(parameters["radius_min_m"]), float(parameters["radius_max_m"]), area_m2)


def consolidation_time_s(normal_stress_pa: float, height_m: float) -> float:
    """Simulated s to consolidate a packing of ``height_m`` to ``normal_stress_pa``."""
    return (
        (CONSOLIDATION_TIME_S + CONSOLIDATION_TIME_KPA_S / (1e-3 * float(normal_stress_pa)))
        * float(height_m)
        / CONSOLIDATION_HEIGHT_M
    )


def grouser_settle_time_s(ratio: float, height_m: float) -> float:
    """Simulated s of the grouser scene before it shears: insertion, then settling."""
    settle = max(
        0.5 * GROUSER_SETTLE_TIME_S,
        GROUSER_SETTLE_TIME_S + GROUSER_SETTLE_TIME_PER_LAMBDA_S * (float(ratio) - 0.4),
    )
    return float(height_m) / GROUSER_INSERTION_SPEED_M_S + settle


def track_bed_length_m(parameters: Mapping[str, Any]) -> float:
    """The track check's bed from its run's parameters (dpnc.scenes.shared.track_check_bed_length)."""
    pitches = int(parameters["pitches_in_contact"])
    periods = pitches + int(parameters["steady_periods"])
    return float(parameters["grouser_spacing_m"]) * (
        2 * int(parameters["margin_pitches"]) + pitches + (periods - 1) * (1.0 - float(parameters["slip"]))
    )


def _shear_duration_s(parameters: Mapping[str, Any]) -> float:
    """A direct-shear or grouser scene's simulated shear time, from its template parameters."""
    residual_speed = parameters.get("residual_shear_speed_m_s")
    return shear_duration_s(
        float(parameters["shear_distance_m"]),
        float(parameters["shear_speed_m_s"]),
        float(parameters.get("shear_ramp_m", 0.0)),
        None if residual_speed is None else float(residual_speed),
        None if residual_speed is None else float(parameters["residual_shear_from_m"]),
    )


def work_from_parameters(
    template: str, parameters: Mapping[str, Any], bed_depth_m: float, precision: str = "double"
) -> SceneWork:
    """The work of a scene from its template's name and parameters (SI, as the render rules pass
    them); ``bed_depth_m``: the grouser beds' depth (grouser.bed_depth_mm), which the grouser and
    track-check scenes read from their saved bed."""
    name = Path(str(template)).name
    if not name.startswith(("direct_shear", "grouser_bed", "grouser_shear", "track_check")):
        raise ValueError(f"no cost model for template {template!r}")
    timestep = _timestep(parameters)
    stress = float(parameters["normal_stress_pa"])
    if name.startswith("direct_shear"):
        kind = "influence_range" if parameters.get("snapshot_displacements_m") else "direct_shear"
        height = float(parameters["box_height_m"])
        area = float(parameters["box_length_m"]) * height
        shear = _shear_duration_s(parameters)
        return SceneWork(
            kind,
            _particles(parameters, area),
            timestep,
            consolidation_time_s(stress, height),
            shear,
            precision,
        )
    if name.startswith("grouser_bed"):
        depth = float(parameters["bed_depth_m"])
        area = float(parameters["bed_length_m"]) * depth
        settle = consolidation_time_s(stress, depth)
        kind = "grouser_bed"
        if parameters.get("blade_positions_m"):
            kind, settle = "track_bed", TRACK_BED_CONSOLIDATION_FACTOR * settle
        return SceneWork(kind, _particles(parameters, area), timestep, settle, 0.0, precision)
    if name.startswith("grouser_shear"):
        area = float(parameters["grouser_spacing_m"]) * int(parameters["grouser_count"]) * bed_depth_m
        shear = _shear_duration_s(parameters)
        return SceneWork(
            "grouser_shear",
            _particles(parameters, area),
            timestep,
            grouser_settle_time_s(parameters["grouser_ratio"], parameters["grouser_height_m"]),
            shear,
            precision,
        )
    if name.startswith("track_check"):
        # a job's own periods where track_check.periods_per_job splits the run; its first job
        # settles the track, the others go on from a saved state
        first = int(parameters.get("first_period", 0))
        stop = int(
            parameters.get(
                "stop_period", int(parameters["pitches_in_contact"]) + int(parameters["steady_periods"])
            )
        )
        slide = (
            (stop - first)
            * float(parameters["grouser_spacing_m"])
            * float(parameters["slip"])
            / float(parameters["slip_speed_m_s"])
        )
        area = track_bed_length_m(parameters) * bed_depth_m
        settle = TRACK_SETTLE_TIME_S if first == 0 else 0.0
        return SceneWork("track_check", _particles(parameters, area), timestep, settle, slide, precision)
    raise ValueError(f"no cost model for template {template!r}")


# ---- measured runs ----------------------------------------------------------------------------


@dataclass(frozen=True)
class MeasuredRun:
    """A DEM run whose CPU time was measured, with its modelled work."""

    kind: str
    work: float  # particle-steps (times the precision's factor)
    cpu_s: float
    source: str  # "this machine", "records"
    label: str = ""

    @property
    def ratio(self) -> float:
        """Measured over modelled CPU time, of the part beyond the job's overhead."""
        beyond = max(self.cpu_s - OVERHEAD_CPU_S, 0.2 * self.cpu_s)
        return min(20.0, max(0.05, beyond / (CPU_PER_PARTICLE_STEP_S * max(self.work, 1.0))))


# The costs docs/ gives (one core a run, CPU time from the runs' benchmarks; particles as the runs
# reported them, steps from the model above with the committed config.yaml, its presets and the
# scenes' cases, checked by tests/test_cost.py): kind, preset and case, particles, steps, CPU s,
# where it was measured.
# The recorded costs of runs this machine may not have (the docs' figures, the tiny study's), one
# per row: scene kind, run, particles, steps, CPU seconds, where the figure comes from.
RECORDED_COSTS = Path(__file__).resolve().parent.parent / "validation" / "costs.csv"


def _recorded_costs(path: Path = RECORDED_COSTS) -> tuple[tuple[str, str, int, int, float, str], ...]:
    with open(path, newline="") as stream:
        return tuple(
            (
                row["scene_kind"],
                row["run"],
                int(row["particles"]),
                int(row["steps"]),
                float(row["cpu_time_s"]),
                row["source"],
            )
            for row in csv.DictReader(stream)
        )


RECORDED_RUNS = _recorded_costs()


def recorded_runs() -> list[MeasuredRun]:
    return [
        MeasuredRun(kind, particles * steps, cpu, "records", f"{label} ({source})")
        for kind, label, particles, steps, cpu, source in RECORDED_RUNS
    ]


# Snakemake's benchmark samples a job's CPU time every 0.5 s for its first 15 s, then every 30 s:
# of a longer job it misses what the last interval used, up to 30 s; half of that is added.
BENCHMARK_SHORT_S = 15.0
BENCHMARK_INTERVAL_S = 30.0


def benchmark_cpu_s(wall_s: float, cpu_s: float | None) -> float:
    """The CPU s of a job from its benchmark's wall and (last sampled) CPU time."""
    if cpu_s is None or not math.isfinite(cpu_s) or cpu_s <= 0:
        return float(wall_s)
    if wall_s <= BENCHMARK_SHORT_S:
        return float(cpu_s)
    return float(cpu_s) + 0.5 * min(BENCHMARK_INTERVAL_S, max(0.0, wall_s - cpu_s))


def read_benchmark_cpu_s(path: Path | str) -> float | None:
    """CPU s of a Snakemake benchmark TSV (see benchmark_cpu_s); None if unreadable."""
    try:
        lines = Path(path).read_text().splitlines()
        row = dict(zip(lines[0].split("\t"), lines[1].split("\t")))
        wall = float(row["s"])
        try:
            cpu = float(row.get("cpu_time", "nan"))
        except ValueError:
            cpu = math.nan
        return benchmark_cpu_s(wall, cpu)
    except (OSError, IndexError, KeyError, ValueError):
        return None


COST_MARKER = "DPNC-COST"
_COST_LINE = re.compile(rf"^{COST_MARKER} cpu_time_s=([0-9.eE+-]+) wall_time_s=([0-9.eE+-]+)")


def job_cpu_s() -> float:
    """CPU s of this process and the children it waited for (a DEM job's script and its scene)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _process_wall_s() -> float:
    try:
        import psutil

        return time.time() - psutil.Process().create_time()
    except Exception:  # noqa: BLE001  (no psutil: the wall time is not known)
        return math.nan


def write_job_cost(log_path: Path | str) -> float:
    """Append this job's cost line (CPU of the job and its scene, wall since it started) to its
    log, where the study's progress line reads it; returns the CPU s."""
    cpu = job_cpu_s()
    with open(log_path, "a") as log:
        print(f"{COST_MARKER} cpu_time_s={cpu:.3f} wall_time_s={_process_wall_s():.3f}", file=log)
    return cpu


def read_job_cost(log_path: Path | str) -> float | None:
    """The CPU s of a DEM job from the last cost line of its log; None without one."""
    try:
        with open(log_path, errors="replace") as stream:
            found = [match for line in stream if (match := _COST_LINE.match(line))]
    except OSError:
        return None
    return float(found[-1].group(1)) if found else None


def measured_job_cpu_s(log_path: Path | str | None, benchmark_path: Path | str | None) -> float | None:
    """A finished DEM job's CPU s: its log's cost line, else its benchmark; None if neither."""
    if log_path:
        cost = read_job_cost(log_path)
        if cost is not None:
            return cost
    if benchmark_path:
        return read_benchmark_cpu_s(benchmark_path)
    return None


def kind_of_run_name(name: str) -> str | None:
    """The scene kind of a DEM job from its benchmark's name (``run_grouser_bed_r2_s1``)."""
    name = name.removeprefix("run_")
    for kind in SCENE_KINDS:
        if name.startswith(kind):
            return kind
    return None


def _summary_of_benchmark(benchmark: Path) -> Path | None:
    base, name = benchmark.parent.parent, benchmark.stem.removeprefix("run_")
    candidates = [base / "dem" / f"{name}.json", base / "runs" / name / "summary.json"]
    if name.startswith("track_bed_"):
        candidates.insert(0, base / "dem" / "track_check" / f"bed_{name.removeprefix('track_bed_')}.json")
    if name.startswith("track_check_"):
        candidates.insert(0, base / "dem" / "track_check" / f"{name.removeprefix('track_check_')}.json")
    return next((path for path in candidates if path.is_file()), None)


STEP_KEYS = ("consolidation_steps", "insertion_steps", "settle_steps", "shear_steps", "slide_steps")


def work_from_summary(kind: str, summary: Mapping[str, Any], precision: str = "double") -> float:
    """Particle-steps a finished scene reports (its summary), times the precision's factor."""
    if "steps" in summary:
        steps = float(summary["steps"])
    else:
        steps = sum(float(summary.get(key, 0)) for key in STEP_KEYS)
    return float(summary["particles"]) * steps * precision_factor(kind, precision)


def local_runs(
    results: Path | str = "results", specs: Mapping[str, SceneWork] | None = None
) -> list[MeasuredRun]:
    """The DEM runs finished under ``results`` (this machine): every benchmark of a run with a
    measured cost and a summary; its work from ``specs`` (benchmark path -> the work the model
    gives the job, for the jobs of the current run's DAG) or else from the summary's steps."""
    specs = {str(Path(key)): value for key, value in (specs or {}).items()}
    found = []
    pattern = os.path.join(str(results), "**", "benchmarks", "run_*.tsv")
    for path in sorted(glob.glob(pattern, recursive=True)):
        benchmark = Path(path)
        kind = kind_of_run_name(benchmark.stem)
        if kind is None:
            continue
        log = benchmark.parent.parent / "logs" / f"{benchmark.stem}.log"
        cpu = measured_job_cpu_s(log, benchmark)
        if cpu is None:
            continue
        spec = specs.get(str(benchmark))
        if spec is not None:
            work = spec.work
        else:
            summary_path = _summary_of_benchmark(benchmark)
            if summary_path is None:
                continue
            try:
                summary = read_summary(summary_path, {})  # strict JSON
                precision = "longdouble" if "_longdouble_" in benchmark.stem else "double"
                work = work_from_summary(kind, summary, precision)
            except (OSError, ValueError, KeyError, TypeError):
                continue
        if work > 0:
            found.append(MeasuredRun(kind, work, cpu, "this machine", str(benchmark)))
    return found


def _merged(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict:
    merged = dict(base)
    for key, value in override.items():
        both = isinstance(value, Mapping) and isinstance(base.get(key), Mapping)
        merged[key] = _merged(base[key], value) if both else value
    return merged


def record_cpu_factors(record: Mapping[str, Any]) -> tuple[float, float]:
    """What a convergence record's CPU seconds and its bed's are divided by to bring them to the
    records' machines: a record made on a markedly slower machine carries how much slower
    (``machine_cpu_factor``), and ``bed_machine_cpu_factor`` where its bed ran at another time
    (else the bed takes the run's); 1 without either."""
    run = float(record.get("machine_cpu_factor") or 1.0)
    return run, float(record.get("bed_machine_cpu_factor") or run)


def convergence_records(config: Mapping[str, Any], folder: Path | str | None = None) -> list[MeasuredRun]:
    """The tracked records of the convergence study (validation/convergence/runs): each run's
    and its bed's CPU time, the work the model gives it under the config stored with it."""
    from dpnc.convergence import ConvergenceRun

    folder = Path(folder) if folder is not None else REPOSITORY / "validation" / "convergence"
    found, beds = [], {}
    configs: dict[str, dict] = {}
    for path in sorted((folder / "runs").glob("*.json")):
        try:
            record = read_summary(path, {})  # strict JSON
            name = record["config"]
            if name not in configs:
                import yaml

                stored = yaml.safe_load((folder / "configs" / f"{name}.yaml").read_text())
                configs[name] = _merged(config, stored)  # keys added since: today's
            run_config = configs[name]
            run = ConvergenceRun(**record["knobs"])
            figures = record["figures"]
            if not figures:
                continue  # a failed run: stopped short, its cost is not a whole run's
            template = f"{run.scene}.py.j2"
            work = work_from_parameters(
                template,
                run.parameters(run_config, "bed"),
                1e-3 * float(run_config["grouser"]["bed_depth_mm"]),
            )
            slowness, bed_slowness = record_cpu_factors(record)
            cpu = (
                benchmark_cpu_s(float(figures.get("wall_time_s") or 0.0), float(figures["cpu_time_s"]))
                / slowness
            )
            found.append(MeasuredRun(work.kind, work.work, cpu, "records", str(path)))
            bed_cpu = float(figures.get("bed_cpu_time_s") or 0.0) / bed_slowness
            if run.scene == "grouser_shear" and bed_cpu > 0:
                bed = work_from_parameters("grouser_bed.py.j2", run.bed_parameters(run_config), 0.0)
                beds[(name, run.bed_name)] = MeasuredRun(
                    "grouser_bed", bed.work, bed_cpu, "records", f"{path.parent}/{run.bed_name}"
                )
        except Exception:  # noqa: BLE001  (a record this reader does not understand is skipped)
            continue
    return found + list(beds.values())


# ---- the estimate -----------------------------------------------------------------------------

NEAREST_RUNS = 5
# a run's weight falls to half at this factor of work away (4 times the particle-steps)
NEAREST_WEIGHT_LOG = math.log(4.0)


def _nearest_ratio(runs: Sequence[MeasuredRun], work: float) -> float:
    """The ratio at ``work``: geometric mean of the ratios of the NEAREST_RUNS runs nearest in
    particle-steps (in log), each weighted 1 / (1 + (distance / log 4)^2)."""
    scale = math.log(max(work, 1.0))
    distances = sorted((abs(math.log(max(run.work, 1.0)) - scale), run.ratio) for run in runs)
    distances = distances[:NEAREST_RUNS]
    weights = [1.0 / (1.0 + (distance / NEAREST_WEIGHT_LOG) ** 2) for distance, _ in distances]
    return math.exp(
        sum(weight * math.log(ratio) for weight, (_, ratio) in zip(weights, distances)) / sum(weights)
    )


@dataclass
class CostModel:
    """Estimates from measured runs: this machine's where it has run the kind, else the records'
    (times this machine's speed against them, from the kinds it has run)."""

    local: list[MeasuredRun] = field(default_factory=list)
    records: list[MeasuredRun] = field(default_factory=list)

    def _of(self, runs: Sequence[MeasuredRun], kind: str) -> list[MeasuredRun]:
        return [run for run in runs if run.kind == kind]

    def machine_factor(self) -> float:
        """This machine's runs against the records' at the same work (1 without either)."""
        logs = []
        for run in self.local:
            recorded = self._of(self.records, run.kind)
            if recorded:
                logs.append(math.log(run.ratio / _nearest_ratio(recorded, run.work)))
        if not logs:
            return 1.0
        return min(4.0, max(0.25, math.exp(sum(logs) / len(logs))))

    def ratio(self, kind: str, work: float) -> tuple[float, str]:
        """The kind's ratio at ``work`` and where it comes from: "this machine", "records"
        (scaled by the machine factor where this machine has run other kinds) or "model"."""
        local = self._of(self.local, kind)
        if local:
            return _nearest_ratio(local, work), "this machine"
        recorded = self._of(self.records, kind)
        factor = self.machine_factor()
        if recorded:
            return _nearest_ratio(recorded, work) * factor, "records"
        return factor, "model"

    def cpu_s(self, work: SceneWork) -> float:
        return modelled_cpu_s(work.work, self.ratio(work.kind, work.work)[0])

    def source(self, work: SceneWork) -> str:
        return self.ratio(work.kind, work.work)[1]

    def add(self, run: MeasuredRun) -> None:
        """A run measured on this machine (finished since the estimate)."""
        self.local.append(run)


def load_cost_model(
    config: Mapping[str, Any], results: Path | str = "results", specs: Mapping[str, SceneWork] | None = None
) -> CostModel:
    """The model of this machine's runs in ``results`` and the tracked records."""
    return CostModel(local=local_runs(results, specs), records=recorded_runs() + convergence_records(config))


# ---- plans ----------------------------------------------------------------------------------


@dataclass
class PlannedRun:
    """One DEM job of a plan: its works (one scene; a calibration: all its trials' scenes)."""

    key: Any
    label: str
    group: str  # "" (the study), "fidelity study", "convergence study", ...
    kind: str
    works: list[SceneWork]
    threads: int = 1
    deps: set = field(default_factory=set)
    cpu_s: float = 0.0  # the estimate
    source: str = ""

    @property
    def row(self) -> str:
        name = KIND_NAMES.get(self.kind, self.kind)
        return f"{self.group}: {name}" if self.group else name


def estimate(runs: Iterable[PlannedRun], model: CostModel) -> list[PlannedRun]:
    """Each run's estimated CPU s and the source of its kind's ratio."""
    runs = list(runs)
    for run in runs:
        run.cpu_s = sum(model.cpu_s(work) for work in run.works)
        sources = {model.source(work) for work in run.works}
        run.source = "this machine" if sources == {"this machine"} else sorted(sources)[0]
    return runs


def schedule_wall_s(
    runs: Sequence[PlannedRun], slots: int, running: Mapping[Any, float] | None = None
) -> float:
    """Wall s for ``runs`` (their estimates; dependencies among them kept) on ``slots`` cores or
    cluster jobs, the longest ready run started first; a run of t threads holds min(t, slots)
    slots for cpu / min(t, slots) s. ``running``: keys of runs already running -> CPU s they have
    left (they go first)."""
    slots = max(1, int(slots))
    running = dict(running or {})
    keys = {run.key for run in runs}
    left = {run.key: run for run in runs}
    deps = {run.key: {dep for dep in run.deps if dep in keys} for run in runs}
    done: set = set()
    clock, free, events = 0.0, slots, []

    def start(run, cpu):
        nonlocal free
        width = min(max(1, run.threads), slots)
        free -= width
        heapq.heappush(events, (clock + cpu / width, id(run), run.key, width))
        del left[run.key]

    for key, cpu in sorted(running.items(), key=lambda item: -item[1]):
        if key in left and free >= min(max(1, left[key].threads), slots):
            start(left[key], max(0.0, cpu))
    while left or events:
        ready = sorted((run for run in left.values() if deps[run.key] <= done), key=lambda run: -run.cpu_s)
        for run in ready:
            if free >= min(max(1, run.threads), slots):
                start(run, run.cpu_s)
        if not events:
            break  # a cycle or a dependency on nothing: never happens in a DAG
        clock, _, key, width = heapq.heappop(events)
        free += width
        done.add(key)
    return clock


def study_runs(config: Mapping[str, Any], fidelity: str, results: Path | str = "results") -> list[PlannedRun]:
    """The DEM runs of the study without the fidelity study (the target
    without_fidelity_study) at ``fidelity``, those whose summaries are under ``results`` left
    out: direct shear, the grouser bed and shear, the influence scene, the track check."""
    preset = SceneFidelity.from_preset(config, fidelity)
    folder = Path(results) / fidelity / "dem"
    depth = 1e-3 * float(config["grouser"]["bed_depth_mm"])
    runs = []

    def add(key, template, parameters, deps=()):
        if not (folder / f"{key}.json").is_file():
            work = work_from_parameters(template, parameters, depth)
            runs.append(PlannedRun(key, key, "", work.kind, [work], deps=set(deps)))

    for sigma in config["direct_shear"]["normal_stresses_kpa"]:
        for seed in config["direct_shear"]["packing_seeds"]:
            add(
                f"direct_shear_{format_wildcard(sigma)}kpa_seed{seed}",
                "direct_shear.py.j2",
                direct_shear_parameters(config, sigma, preset, int(seed)),
            )
    for seed in config["grouser"]["packing_seeds"]:
        add(
            f"grouser_bed_seed{seed}",
            "grouser_bed.py.j2",
            grouser_bed_parameters(config, preset, int(seed)),
        )
        for ratio in config["grouser"]["lambdas"]:
            add(
                f"grouser_shear_lambda{format_wildcard(ratio)}_seed{seed}",
                "grouser_shear.py.j2",
                grouser_shear_parameters(config, ratio, "bed", preset, int(seed)),
                deps=[f"grouser_bed_seed{seed}"],
            )
    try:
        add("influence_range", "direct_shear.py.j2", influence_range_parameters(config, preset))
    except ConfigError:
        pass  # no snapshot within this fidelity's shear: the study refuses it anyway
    for ratio in config["track_check"]["lambdas"]:
        for slip in config["track_check"]["slips"]:
            case = f"lambda{format_wildcard(ratio)}_slip{format_wildcard(slip)}"
            add(
                f"track_check/bed_{case}",
                "grouser_bed.py.j2",
                track_check_bed_parameters(config, ratio, slip, preset),
            )
            jobs = track_check_jobs(config, ratio)
            if len(jobs) == 1:
                add(
                    f"track_check/{case}",
                    "track_check.py.j2",
                    track_check_parameters(config, ratio, slip, "bed", preset),
                    deps=[f"track_check/bed_{case}"],
                )
                continue
            for job in range(len(jobs)):  # a chain: each goes on from the one before
                add(
                    f"track_check/{case}_job{job}",
                    "track_check.py.j2",
                    track_check_parameters(config, ratio, slip, "bed", preset, job, "state" if job else None),
                    deps=[f"track_check/{case}_job{job - 1}" if job else f"track_check/bed_{case}"],
                )
    return runs


def calibration_works(config: Mapping[str, Any], trial_table: Path | str | None = None) -> list[SceneWork]:
    """The direct-shear runs the automatic calibration (snakemake calibrate) runs at most: its
    trial budgets (explore at calibrate.explore_fidelity, confirm at its confirm fidelity) times a
    trial's runs (every calibration stress on every packing seed: autocalibration.trial_runs), and
    calibrate.resolve_runs; the trials of ``trial_table`` (a resumed search replays them) left
    out."""
    from dpnc.autocalibration import open_trial_table, trial_runs

    settings = config["calibrate"]
    done: dict[str, int] = {}
    if trial_table is not None and Path(trial_table).is_file():
        try:  # this config's trials only (the table keeps other configs' too)
            trials = open_trial_table(config, trial_table).own_table()
            done = {str(stage): int(count) for stage, count in trials["stage"].value_counts().items()}
            done["resolve_runs"] = int(trials.loc[trials["stage"] == "resolve", "dem_runs"].sum())
        except (ValueError, KeyError):
            done = {}
    confirm = settings["confirm_fidelity"] or config["fidelity"]
    depth = 1e-3 * float(config["grouser"]["bed_depth_mm"])

    def trial(fidelity):
        preset = SceneFidelity.from_preset(config, fidelity)
        return [
            work_from_parameters(
                "direct_shear.py.j2", direct_shear_parameters(config, sigma, preset, int(seed)), depth
            )
            for sigma, seed in trial_runs(config)
        ]

    explore = max(0, int(settings["explore_trials"]) - done.get("explore", 0))
    works = trial(settings["explore_fidelity"]) * explore
    confirm_trial = trial(confirm)
    works += confirm_trial * max(0, int(settings["confirm_trials"]) - done.get("confirm", 0))
    resolve = max(0, int(settings["resolve_runs"]) - done.get("resolve_runs", 0))
    works += (confirm_trial * (resolve // len(confirm_trial) + 1))[:resolve]
    return [dataclasses.replace(work, kind="direct_shear") for work in works]


# ---- what is printed --------------------------------------------------------------------------


def format_cpu(seconds: float) -> str:
    """CPU time: "45 s", "3.8 min", "12 min", "3.4 h"."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 10 * 60:
        return f"{seconds / 60:.1f} min"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def format_wall(seconds: float) -> str:
    """Wall time: "50 s", "12 min", "6 h 40 min"."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    minutes = int(round(seconds / 60))
    if minutes < 90:
        return f"{minutes} min"
    return f"{minutes // 60} h {minutes % 60:02d} min"


_CPU = re.compile(r"^([0-9.]+) (s|min|h)$")


def parse_cpu(text: str) -> float:
    """Seconds from format_cpu's text (for the tests and tools reading the block)."""
    match = _CPU.match(text.strip())
    if not match:
        raise ValueError(f"not a duration of format_cpu: {text!r}")
    return float(match.group(1)) * {"s": 1, "min": 60, "h": 3600}[match.group(2)]


def slots_phrase(slots: int) -> str:
    return f"{slots} run{'s' if slots != 1 else ''} at a time"


SOURCE_NOTES = {
    "this machine": "this machine's earlier runs",
    "records": "the recorded costs (validation/convergence/runs, validation/costs.csv)",
    "model": "the model alone (no measured run of the kind)",
}


@dataclass
class FirstResult:
    """The cheapest way to a first result: a command, what it gives, its DEM runs."""

    command: str
    what: str
    runs: list[PlannedRun]


def cheapest_first_result(
    config: Mapping[str, Any],
    model: CostModel,
    slots: int,
    results: Path | str = "results",
    prefix: str | None = None,
) -> FirstResult | None:
    """The study without the fidelity study at the preset whose missing runs cost least;
    ``prefix``: the command's start (default ``snakemake -j<slots>``)."""
    best = None
    for preset in config["fidelity_presets"]:
        try:
            runs = estimate(study_runs(config, preset, results), model)
        except (ConfigError, KeyError, ValueError, ZeroDivisionError):
            continue
        cost = sum(run.cpu_s for run in runs)
        if best is None or cost < best[0]:
            best = (cost, preset, runs)
    if best is None:
        return None
    _, preset, runs = best
    command = f"{prefix or f'snakemake -j{slots}'} without_fidelity_study --config fidelity={preset}"
    return FirstResult(command, "every figure but the fidelity study's, no report", runs)


def plan_block(
    runs: Sequence[PlannedRun],
    slots: int,
    other_jobs: Mapping[str, int] | None = None,
    first: FirstResult | None = None,
    done_before: int = 0,
    cluster: bool = False,
) -> str:
    """The block a run prints before its first job: the DEM runs by scene kind, their CPU time
    and the wall time on ``slots`` cores or cluster jobs, where the costs come from, and the
    cheapest way to a first result."""
    where = "cluster jobs" if cluster else "cores"
    lines = [
        f"DEM runs of this run, estimated before they start (dpnc.cost; docs/cost.md): "
        f"{len(runs)} to run{f', {done_before} done before' if done_before else ''}"
    ]
    if runs:
        rows: dict[str, list[PlannedRun]] = {}
        for run in runs:
            rows.setdefault(run.row, []).append(run)
        width = max(len(row) for row in rows)
        lines.append(f"  {'scene kind':{width}}  {'runs':>4}  {'CPU':>8}  {'longest':>8}  costs from")
        for row, members in rows.items():
            longest = max(members, key=lambda run: run.cpu_s)
            sources = sorted({run.source for run in members})
            cpu = format_cpu(sum(run.cpu_s for run in members))
            lines.append(
                f"  {row:{width}}  {len(members):4d}  {cpu:>8}  "
                f"{format_cpu(longest.cpu_s):>8}  {', '.join(sources)}"
            )
        cpu = sum(run.cpu_s for run in runs)
        wall = schedule_wall_s(runs, slots)
        lines.append(
            f"  {'total':{width}}  {len(runs):4d}  {format_cpu(cpu):>8}  CPU time; about "
            f"{format_wall(wall)} of wall time with {slots_phrase(slots)} ({slots} {where})"
        )
        if other_jobs and sum(other_jobs.values()):
            count = sum(other_jobs.values())
            allowance = RENDER_CPU_S * other_jobs.get("render", 0) + ANALYSIS_CPU_S * other_jobs.get(
                "analysis", 0
            )
            jobs = f"{count} other job{'s' if count != 1 else ''}"
            lines.append(
                f"  and {jobs} (renderings, fits, figures, the report): some "
                f"{format_cpu(allowance)} of CPU (an allowance, not a measurement)"
            )
        used = sorted({run.source for run in runs})
        notes = "; ".join(f"{source}: {SOURCE_NOTES.get(source, source)}" for source in used)
        lines.append(f"  costs from: {notes}; scaled by discs x steps")
    if first is not None and first.runs is not None:
        cpu = sum(run.cpu_s for run in first.runs)
        wall = format_wall(schedule_wall_s(first.runs, slots))
        count = len(first.runs)
        if not count:
            lines.append(f"  cheapest first result: {first.command} ({first.what}): no DEM run left")
            return "\n".join(lines)
        lines.append(
            f"  cheapest first result: {first.command} ({first.what}): {count} DEM "
            f"run{'s' if count != 1 else ''}, {format_cpu(cpu)} CPU, about {wall} with "
            f"{slots_phrase(slots)}"
        )
    return "\n".join(lines)


@dataclass
class StudyProgress:
    """The study's DEM runs while they run: a line per finished run with the CPU time done and
    left and the finish time, the estimates of the runs left corrected by those finished."""

    runs: list[PlannedRun]
    model: CostModel
    slots: int
    started: dict = field(default_factory=dict)  # key -> time the job started
    finished: dict = field(default_factory=dict)  # key -> measured CPU s (None: failed)
    first_estimates: dict = field(default_factory=dict)

    def __post_init__(self):
        self.by_key = {run.key: run for run in self.runs}
        self.first_estimates = {run.key: run.cpu_s for run in self.runs}

    def start(self, key, when: float | None = None) -> None:
        if key in self.by_key:
            self.started.setdefault(key, time.time() if when is None else when)

    def finish(self, key, cpu_s: float | None, failed: bool = False, now: float | None = None) -> str | None:
        """Record a finished (or failed) run and return its progress line; None if the job is
        not one of the plan's DEM runs."""
        run = self.by_key.get(key)
        if run is None or key in self.finished:
            return None
        now = time.time() if now is None else now
        measured = run.cpu_s if cpu_s is None else float(cpu_s)
        self.finished[key] = measured
        if not failed and cpu_s is not None and len(run.works) == 1:
            work = run.works[0]
            self.model.add(MeasuredRun(work.kind, work.work, measured, "this machine", run.label))
        left_runs = estimate([r for r in self.runs if r.key not in self.finished], self.model)
        done_cpu = sum(self.finished.values())
        left_cpu = sum(r.cpu_s for r in left_runs)
        running = {
            r.key: max(0.05 * r.cpu_s, r.cpu_s - max(0.0, now - self.started[r.key]))
            for r in left_runs
            if r.key in self.started
        }
        wall = schedule_wall_s(left_runs, self.slots, running)
        first = sum(self.first_estimates[k] for k in self.finished)
        factor = f"; the finished runs took {done_cpu / first:.2f} x their estimates" if first > 0 else ""
        finish = time.strftime("%a %H:%M", time.localtime(now + wall))
        verdict = (
            "failed"
            if failed
            else f"{format_cpu(measured)} CPU, estimated {format_cpu(self.first_estimates[key])}"
        )
        return (
            f"DEM progress: {len(self.finished)} of {len(self.runs)} runs done ({run.label}: {verdict}); "
            f"CPU time {format_cpu(done_cpu)} done, about {format_cpu(left_cpu)} left{factor}; "
            f"finish about {finish} ({format_wall(wall)} from now with {slots_phrase(self.slots)})"
        )
