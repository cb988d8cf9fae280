"""The speed-accuracy trade of the DEM scenes: the fidelity study (issue 8).

The reference scenes (direct shear at one normal stress, the grouser scene at one lambda) run
over a ladder of each knob with the other knobs at the base preset's levels: particle size
(``radius_scale``), shear speed (hence the inertial number), local damping, time-step safety
factor and precision (Debian's yade-double against yade-longdouble).  Each ladder is ordered
coarse to fine and its last level is the ladder's reference.  The direct-shear scene also runs
every radius level on several packing seeds (the scatter of the peak over seeds at each particle
count).  The presets themselves run as whole points too, ordered coarse to fine; the last is the
reference of the others.

For every run the table carries its CPU time, particle count, tau_max, tau_res and K_omega (from
Wong's hump law fitted to the curve, as in the paper's Fig. 7) and their relative error against
the reference of its ladder; ``error`` is the largest of the three.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from dpnc.config import format_wildcard
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import SceneFidelity

KNOBS = ("radius_scale", "shear_speed_m_s", "local_damping", "timestep_safety", "precision")
SCENES = ("direct_shear", "grouser_shear")
QUANTITIES = ("tau_max_pa", "tau_res_pa", "k_omega_m")
ERROR_COLUMNS = {"tau_max_pa": "error_tau_max", "tau_res_pa": "error_tau_res", "k_omega_m": "error_k_omega"}


@dataclass(frozen=True)
class FidelityLevel:
    """Every knob of one DEM run (units in the names, as in the config)."""

    radius_scale: float
    shear_speed_m_s: float
    shear_distance_mm: float
    record_interval_mm: float
    local_damping: float
    timestep_safety: float
    precision: str
    packing_seed: int
    # a preset's own shear damping and ramp (dpnc.config.PRESET_SHEAR_KNOBS); None: the shear
    # damps as the consolidation (local_damping) and ramps as dem_soil says, and the name is as
    # it was before presets could set them
    shear_local_damping: float | None = None
    shear_ramp_mm: float | None = None
    # a preset's own residual speed and where it starts (None: dem_soil's, the name as before)
    residual_shear_speed_m_s: float | None = None
    residual_shear_from_mm: float | None = None
    # a preset's own servo interval and stiffness reading, cost levers (None: dem_soil's, the
    # name as before)
    monitor_interval_steps: int | None = None
    servo_stiffness_interval_steps: int | None = None

    @property
    def name(self) -> str:
        """The level as it appears in file names, e.g. ``r2_v0.2_j5_rec0.05_d0.2_dt0.5_double_s1``
        (``..._d0.2_sd0_ramp0.5_dt0.5_...`` for a preset with its own shear damping and ramp)."""
        shear_tag = (
            "" if self.shear_local_damping is None else f"_sd{format_wildcard(self.shear_local_damping)}"
        )
        shear_tag += "" if self.shear_ramp_mm is None else f"_ramp{format_wildcard(self.shear_ramp_mm)}"
        if self.residual_shear_speed_m_s is not None:
            shear_tag += (
                f"_res{format_wildcard(self.residual_shear_speed_m_s)}"
                f"from{format_wildcard(float(self.residual_shear_from_mm))}"
            )
        if self.monitor_interval_steps is not None:
            shear_tag += f"_mon{self.monitor_interval_steps}"
        if self.servo_stiffness_interval_steps is not None:
            shear_tag += f"_stiff{self.servo_stiffness_interval_steps}"
        return (
            f"r{format_wildcard(self.radius_scale)}_v{format_wildcard(self.shear_speed_m_s)}"
            f"_j{format_wildcard(self.shear_distance_mm)}_rec{format_wildcard(self.record_interval_mm)}"
            f"_d{format_wildcard(self.local_damping)}{shear_tag}_dt{format_wildcard(self.timestep_safety)}"
            f"_{self.precision}_s{self.packing_seed}"
        )

    def knob_value(self, knob: str) -> Any:
        return getattr(self, knob)

    def scene_fidelity(self, config: Mapping[str, Any]) -> SceneFidelity:
        """The level as the scene builders take it, named by the level: its preset knobs and its
        damping throughout, consolidation and shear (as the ladder has measured it), unless it has
        a shear damping of its own; the shear ramp its own, else the config's."""
        return SceneFidelity.from_knobs(
            config,
            self.name,
            {
                "radius_scale": self.radius_scale,
                "shear_speed_m_s": self.shear_speed_m_s,
                "shear_distance_mm": self.shear_distance_mm,
                "record_interval_mm": self.record_interval_mm,
                "local_damping": self.local_damping,
                "shear_local_damping": (
                    self.local_damping if self.shear_local_damping is None else self.shear_local_damping
                ),
                "timestep_safety": self.timestep_safety,
                "shear_ramp_mm": self.shear_ramp_mm,
                "residual_shear_speed_m_s": self.residual_shear_speed_m_s,
                "residual_shear_from_mm": self.residual_shear_from_mm,
                "monitor_interval_steps": self.monitor_interval_steps,
                "servo_stiffness_interval_steps": self.servo_stiffness_interval_steps,
            },
        )


def preset_level(config: Mapping[str, Any], preset_name: str) -> FidelityLevel:
    """The level of a fidelity preset, with the config's soil knobs (save the shear damping,
    ramp, residual speed, time step and servo levers the preset sets itself), double precision
    and the first packing seed."""
    preset = config["fidelity_presets"][preset_name]

    def own(knob: str, kind=float, default=None):
        """The preset's own value of ``knob`` as ``kind``, else ``default``."""
        return default if preset.get(knob) is None else kind(preset[knob])

    return FidelityLevel(
        radius_scale=float(preset["radius_scale"]),
        shear_speed_m_s=float(preset["shear_speed_m_s"]),
        shear_distance_mm=float(preset["shear_distance_mm"]),
        record_interval_mm=float(preset["record_interval_mm"]),
        local_damping=float(config["dem_soil"]["local_damping"]),
        timestep_safety=own("timestep_safety", default=float(config["dem_soil"]["timestep_safety"])),
        precision="double",
        packing_seed=int(config["direct_shear"]["packing_seeds"][0]),
        shear_local_damping=own("shear_local_damping"),
        shear_ramp_mm=own("shear_ramp_mm"),
        residual_shear_speed_m_s=own("residual_shear_speed_m_s"),
        residual_shear_from_mm=own("residual_shear_from_mm"),
        monitor_interval_steps=own("monitor_interval_steps", int),
        servo_stiffness_interval_steps=own("servo_stiffness_interval_steps", int),
    )


@dataclass(frozen=True)
class FidelityStudy:
    """The runs of the fidelity study, built from the config's ``fidelity_study`` section."""

    base: FidelityLevel
    ladders: dict[str, list[FidelityLevel]]  # knob -> levels, coarse to fine
    seed_replicates: dict[float, list[FidelityLevel]]  # radius scale -> one level per seed
    presets: dict[str, FidelityLevel]  # preset name -> level, coarse to fine
    normal_stress_kpa: float
    grouser_ratio: float
    error_budget: float

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> FidelityStudy:
        """From a validated config (:func:`dpnc.config.validate_config` checks the preset names)."""
        study = config["fidelity_study"]
        base = preset_level(config, study["base_preset"])
        ladders = {
            knob: [replace(base, **{knob: value}) for value in values]
            for knob, values in study["ladders"].items()
        }
        seeds = [int(seed) for seed in study["packing_seeds"]]
        replicates = {
            level.radius_scale: [replace(level, packing_seed=seed) for seed in seeds]
            for level in ladders.get("radius_scale", [base])
        }
        presets = {name: preset_level(config, name) for name in study["presets"]}
        return cls(
            base=base,
            ladders=ladders,
            seed_replicates=replicates,
            presets=presets,
            normal_stress_kpa=float(study["direct_shear_normal_stress_kpa"]),
            grouser_ratio=float(study["grouser_lambda"]),
            error_budget=float(study["error_budget_relative"]),
        )

    def levels(self, scene: str) -> dict[str, FidelityLevel]:
        """Every level that ``scene`` runs at, keyed by name (a level shared by two ladders runs
        once).  Seed replicates are direct-shear runs only."""
        if scene not in SCENES:
            raise ValueError(f"scene {scene!r} is not one of {', '.join(SCENES)}")
        levels = [
            self.base,
            *(level for ladder in self.ladders.values() for level in ladder),
            *self.presets.values(),
        ]
        if scene == "direct_shear":
            levels += [level for replicates in self.seed_replicates.values() for level in replicates]
        return {level.name: level for level in levels}

    def bed_level(self, level: FidelityLevel) -> FidelityLevel:
        """The level of the periodic bed a grouser run loads: the bed knows only the particles
        (radius scale, seed) and the precision (saved states do not load across precisions);
        it is consolidated at the base's damping and time step, and the shear knobs are the
        base's, so runs that differ only in how they shear share one bed."""
        return replace(
            self.base,
            radius_scale=level.radius_scale,
            precision=level.precision,
            packing_seed=level.packing_seed,
        )

    def beds(self) -> dict[str, FidelityLevel]:
        return {
            self.bed_level(level).name: self.bed_level(level)
            for level in self.levels("grouser_shear").values()
        }


def fidelity_direct_shear_parameters(
    config: Mapping[str, Any], study: FidelityStudy, level: FidelityLevel
) -> dict[str, Any]:
    """The direct-shear scene of a level, at the study's normal stress on the level's seed."""
    return direct_shear_parameters(
        config, study.normal_stress_kpa, level.scene_fidelity(config), level.packing_seed
    )


def fidelity_grouser_bed_parameters(config: Mapping[str, Any], level: FidelityLevel) -> dict[str, Any]:
    """The periodic bed of a level (a :meth:`FidelityStudy.bed_level`) on the level's seed."""
    return grouser_bed_parameters(config, level.scene_fidelity(config), level.packing_seed)


def fidelity_grouser_shear_parameters(
    config: Mapping[str, Any], study: FidelityStudy, level: FidelityLevel, bed_state: str
) -> dict[str, Any]:
    """The grouser scene of a level, at the study's lambda on the bed ``bed_state``."""
    return grouser_shear_parameters(
        config, study.grouser_ratio, bed_state, level.scene_fidelity(config), level.packing_seed
    )


def mean_disc_diameter_m(config: Mapping[str, Any], radius_scale: float) -> float:
    """The mean disc diameter of the config's direct_shear radii at ``radius_scale``, m."""
    shear = config["direct_shear"]
    return 1e-3 * (shear["radius_min_mm"] + shear["radius_max_mm"]) * radius_scale


def inertial_number(
    shear_speed: float,
    mean_diameter: float,
    particle_density: float,
    normal_stress: float,
    shear_zone_height: float,
) -> float:
    """I = gamma_dot d sqrt(rho / sigma) with gamma_dot = v / shear_zone_height (SI); below
    about 1e-3 a granular flow is quasi-static."""
    return shear_speed / shear_zone_height * mean_diameter * math.sqrt(particle_density / normal_stress)


@dataclass(frozen=True)
class RunRecord:
    """What one run of the fidelity study measured."""

    scene: str
    level: FidelityLevel
    particles: int
    cpu_time_s: float  # the scene's CPU time (a grouser run: shear plus its bed's)
    wall_time_s: float
    bed_cpu_time_s: float  # 0 for direct shear
    tau_max_pa: float
    tau_res_pa: float
    k_omega_m: float
    inertial_number: float
    failure: str = ""  # the named reason a failed run gave (its figures are NaN)


def _relative_error(value: float, reference: float) -> float:
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return math.nan
    return abs(value - reference) / abs(reference)


def _errors(record: RunRecord, reference: RunRecord) -> dict[str, float]:
    """Relative errors of the three figures and the largest of them (NaN if any is unknown:
    a failed run or a failed reference)."""
    errors = {
        column: _relative_error(getattr(record, quantity), getattr(reference, quantity))
        for quantity, column in ERROR_COLUMNS.items()
    }
    values = list(errors.values())
    errors["error"] = math.nan if any(math.isnan(value) for value in values) else max(values)
    return errors


def _record_row(record: RunRecord) -> dict[str, Any]:
    return {
        "scene": record.scene,
        "level": record.level.name,
        "particles": record.particles,
        "cpu_time_s": record.cpu_time_s,
        "wall_time_s": record.wall_time_s,
        "bed_cpu_time_s": record.bed_cpu_time_s,
        "inertial_number": record.inertial_number,
        "tau_max_pa": record.tau_max_pa,
        "tau_res_pa": record.tau_res_pa,
        "k_omega_m": record.k_omega_m,
        "failure": record.failure,
    }


def _seed_mean(records: Sequence[RunRecord]) -> RunRecord:
    """One record whose figures are the means over the packing seeds that ran (cost: the mean
    run's); failed if every seed failed."""
    ran = [record for record in records if not record.failure]
    if not ran:
        return replace(records[0], failure="; ".join(sorted({record.failure for record in records})))
    mean = {
        name: float(np.mean([getattr(record, name) for record in ran]))
        for name in (*QUANTITIES, "cpu_time_s", "wall_time_s")
    }
    return replace(ran[0], particles=int(round(np.mean([r.particles for r in ran]))), **mean)


def ladder_table(study: FidelityStudy, records: Mapping[tuple[str, str], RunRecord]) -> pd.DataFrame:
    """One row per scene, knob and level: cost, figures and errors against the ladder's last
    level.  On the direct-shear radius ladder the figures are means over the packing seeds that
    ran; "seeds" counts them (a failed seed is not in the mean)."""
    rows = []
    for scene in SCENES:
        for knob, ladder in study.ladders.items():
            scene_records, seeds_ran = [], []
            for level in ladder:
                if scene == "direct_shear" and knob == "radius_scale":
                    replicates = [records[(scene, r.name)] for r in study.seed_replicates[level.radius_scale]]
                    scene_records.append(_seed_mean(replicates))
                    seeds_ran.append(sum(not record.failure for record in replicates))
                else:
                    record = records[(scene, level.name)]
                    scene_records.append(record)
                    seeds_ran.append(0 if record.failure else 1)
            reference = scene_records[-1]
            for index, (record, seeds) in enumerate(zip(scene_records, seeds_ran)):
                rows.append(
                    {
                        "scene": scene,
                        "knob": knob,
                        "value": str(record.level.knob_value(knob)),
                        **_record_row(record),
                        **_errors(record, reference),
                        "seeds": seeds,
                        "reference": index == len(scene_records) - 1,
                    }
                )
    return pd.DataFrame(rows)


def seed_scatter_table(study: FidelityStudy, records: Mapping[tuple[str, str], RunRecord]) -> pd.DataFrame:
    """Direct shear: the scatter of tau_max (and tau_res, K_omega) over packing seeds at each
    particle count."""
    rows = []
    for radius_scale, replicates in study.seed_replicates.items():
        runs = [records[("direct_shear", level.name)] for level in replicates]
        runs = [run for run in runs if not run.failure] or runs[:1]
        row = {
            "radius_scale": radius_scale,
            "particles": int(np.mean([r.particles for r in runs])),
            "seeds": sum(not run.failure for run in runs),
        }
        for quantity in QUANTITIES:
            values = np.array([getattr(run, quantity) for run in runs])
            std = float(values.std(ddof=1)) if values.size > 1 else math.nan
            row.update(
                {
                    f"{quantity}_mean": float(values.mean()),
                    f"{quantity}_std": std,
                    f"{quantity}_scatter_relative": std / abs(values.mean()),
                }
            )
        rows.append(row)
    return pd.DataFrame(rows)


def preset_table(study: FidelityStudy, records: Mapping[tuple[str, str], RunRecord]) -> pd.DataFrame:
    """One row per scene and preset: cost, figures, errors against the last (finest) preset."""
    rows = []
    for scene in SCENES:
        runs = {name: records[(scene, level.name)] for name, level in study.presets.items()}
        reference = list(runs.values())[-1]
        for name, record in runs.items():
            rows.append(
                {
                    "preset": name,
                    **_record_row(record),
                    **_errors(record, reference),
                    "reference": record is reference,
                }
            )
    return pd.DataFrame(rows)


def preset_for_budget(presets: pd.DataFrame, budget: float) -> dict[str, Any]:
    """The cheapest preset whose error (the largest over both scenes) is within ``budget``.

    Returns a dict with the chosen preset (``None`` if only the reference meets it, since the
    reference has no error measured against anything finer), the budget and each preset's
    error and cost.
    """

    def largest(errors: pd.Series) -> float:  # NaN (a failed run) is not within any budget
        return math.nan if errors.isna().any() else float(errors.max())

    by_preset = presets.groupby("preset", sort=False).agg(
        error=("error", largest), cpu_time_s=("cpu_time_s", "sum"), reference=("reference", "any")
    )
    candidates = by_preset[(~by_preset["reference"]) & (by_preset["error"] <= budget)]
    chosen = None if candidates.empty else str(candidates["cpu_time_s"].idxmin())
    return {
        "error_budget_relative": budget,
        "preset": chosen,
        "reference_preset": str(by_preset.index[by_preset["reference"]][0]),
        # JSON has no NaN: a preset with a failed run has no error (null)
        "presets": {
            name: {
                "error": None if math.isnan(row.error) else float(row.error),
                "cpu_time_s": float(row.cpu_time_s),
            }
            for name, row in by_preset.iterrows()
        },
    }


def pareto_front(cpu_time_s: Sequence[float], error: Sequence[float]) -> np.ndarray:
    """Indices of the runs that no other run beats in both CPU time and error, by CPU time."""
    cost = np.asarray(cpu_time_s, dtype=float)
    err = np.asarray(error, dtype=float)
    order = np.lexsort((err, cost))
    front, best = [], math.inf
    for index in order:
        if math.isfinite(err[index]) and err[index] < best:
            front.append(index)
            best = err[index]
    return np.array(front, dtype=int)


def read_benchmark(path, log_path=None) -> tuple[float, float]:
    """(CPU time, wall time) in s of a DEM job from its Snakemake ``benchmark:`` TSV and, where
    ``log_path`` is given and ends in the job's cost line (:func:`dpnc.cost.write_job_cost`, the
    job's own and its scene's CPU), the CPU time from that line: Snakemake samples a job's CPU
    every 30 s and misses what the last interval used (a 43 s grouser bed read 13 of its 38
    CPU-s).  Without either, CPU time falls back to the wall time."""
    from dpnc.cost import read_job_cost

    table = pd.read_csv(path, sep="\t")
    wall = float(table["s"].iloc[0])
    logged = read_job_cost(log_path) if log_path else None
    if logged is not None and logged > 0:
        return logged, wall
    cpu = float(table["cpu_time"].iloc[0]) if "cpu_time" in table else math.nan
    return (cpu if math.isfinite(cpu) and cpu > 0 else wall), wall


def failed_run(
    scene: str,
    level: FidelityLevel,
    reason: str,
    benchmark: tuple[float, float],
    bed_benchmark: tuple[float, float] | None = None,
) -> RunRecord:
    """The record of a run that ended in a named failure: its cost, NaN figures."""
    bed_cpu = bed_benchmark[0] if bed_benchmark else 0.0
    return RunRecord(
        scene=scene,
        level=level,
        particles=0,
        cpu_time_s=benchmark[0] + bed_cpu,
        wall_time_s=benchmark[1],
        bed_cpu_time_s=bed_cpu,
        tau_max_pa=math.nan,
        tau_res_pa=math.nan,
        k_omega_m=math.nan,
        inertial_number=math.nan,
        failure=reason,
    )


def measure_run(
    scene: str,
    level: FidelityLevel,
    curve,
    summary: Mapping[str, Any],
    benchmark: tuple[float, float],
    config: Mapping[str, Any],
    normal_stress: float,
    bed_benchmark: tuple[float, float] | None = None,
    seed: int = 0,
) -> RunRecord:
    """A run's record: tau_max, tau_res = Kr tau_max and K_omega = Kw of Wong's hump law fitted
    to its ``curve`` (a :class:`dpnc.curves.ShearCurve`), its cost and inertial number.
    ``normal_stress`` in Pa."""
    from dpnc.fitting import fit_law

    fit = fit_law("wong_hump", curve.shear_displacement, curve.shear_stress, seed=seed)
    shear = config["direct_shear"]
    mean_diameter = mean_disc_diameter_m(config, level.radius_scale)
    if scene == "direct_shear":
        zone_height = 1e-3 * shear["box_height_mm"]
    else:
        zone_height = float(summary["grouser_height_m"])
    bed_cpu = bed_benchmark[0] if bed_benchmark else 0.0
    return RunRecord(
        scene=scene,
        level=level,
        particles=int(summary["particles"]),
        cpu_time_s=benchmark[0] + bed_cpu,
        wall_time_s=benchmark[1],
        bed_cpu_time_s=bed_cpu,
        tau_max_pa=fit.params["tau_max"],
        tau_res_pa=fit.params["Kr"] * fit.params["tau_max"],
        k_omega_m=fit.params["Kw"],
        inertial_number=inertial_number(
            level.shear_speed_m_s,
            mean_diameter,
            float(shear["particle_density_kg_m3"]),
            normal_stress,
            zone_height,
        ),
    )
