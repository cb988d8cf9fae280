"""The convergence study (issue 27): do the DEM curves still move with the shear speed and the
damping?

The cases are direct shear at a few normal stresses (the grouser scenes' own, from the vehicle's
ground pressure, among them) and the grouser scene at a few lambdas, all with the base preset's
discs, shear distance and record interval and a ramped start.  Each case runs

* a speed ladder at the study's shear damping, fastest first, down to the first speed whose
  inertial number is at or below ``target_inertial_number`` (a past-target case one speed
  further, to see whether a figure still moving at the target levels off);
* a damping ladder at one speed;

on every packing seed.  The packing of a seed is the same on every rung (the consolidation's
damping and time step do not change), so the ladders compare shears of the same soil.

Every finished run leaves one record (a small JSON file: its knobs, tau_max, tau_res and K_omega
of Wong's hump law fitted to its curve, the inertial number, CPU time, commit and config) in the
tracked folder ``validation/convergence/runs``; the table, the rate extrapolation and the figure
are built from the records, so the study grows from one machine to the next and a rerun only
runs what has no record yet.

The rate extrapolation fits ``q(I) = q0 + a I^n`` to the seed means of each quantity on a speed
ladder; ``q0`` is the quasi-static estimate, its uncertainty the scatter of ``q0`` over
bootstrap resamples of the seeds.  The check of the extrapolation: fitted to every rung but the
slowest, does it predict the slowest run's seed mean within that rung's seed scatter?
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dpnc.config import format_wildcard, study_shear_knobs
from dpnc.curves import read_summary
from dpnc.fidelity import inertial_number, mean_disc_diameter_m
from dpnc.provenance import json_digest
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.geometry import grouser_geometry, grouser_normal_stress
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import LABEL_PARAMETERS, UNSET_WHEN_NULL, SceneFidelity

SCENES = ("direct_shear", "grouser_shear")
QUANTITIES = ("tau_max_pa", "tau_res_pa", "k_omega_m")
# the figures read_records reads from a record (NaN where an older record has none)
RECORD_FIGURES = (*QUANTITIES, "curve_peak_displacement_m", "peak_moving_average_pa")
LADDERS = ("speed", "damping")
RECORDS_FOLDER = Path("validation/convergence")
MINIMUM_RUNGS = 3


@dataclass(frozen=True)
class ConvergenceRun:
    """Every knob of one run of the convergence study (units in the names, as in the config)."""

    scene: str  # "direct_shear" or "grouser_shear"
    case: float  # normal stress, kPa (direct shear) or lambda (grouser scene)
    radius_scale: float
    shear_distance_mm: float
    record_interval_mm: float
    shear_ramp_mm: float
    shear_speed_m_s: float
    shear_local_damping: float
    packing_seed: int
    # the grouser scene at another size, the discs kept (the scale transfer, dpnc.scale_transfer):
    # every length of the grousers and the bed times grouser_scale, the bed's depth times
    # bed_depth_factor on top; 1 and 1 are the config's scene, and leave the run's name as it was
    grouser_scale: float = 1.0
    bed_depth_factor: float = 1.0

    @property
    def case_name(self) -> str:
        """``direct_shear_3.56667kpa`` or ``grouser_shear_lambda0.62``."""
        if self.scene == "direct_shear":
            return f"direct_shear_{format_wildcard(self.case)}kpa"
        return f"grouser_shear_lambda{format_wildcard(self.case)}"

    @property
    def name(self) -> str:
        """The run in file names, e.g. ``direct_shear_25kpa_r2_j5_rec0.05_ramp0.5_v0.1_d0_s1``."""
        return (
            f"{self.case_name}_r{format_wildcard(self.radius_scale)}"
            f"_j{format_wildcard(self.shear_distance_mm)}"
            f"_rec{format_wildcard(self.record_interval_mm)}"
            f"_ramp{format_wildcard(self.shear_ramp_mm)}_v{format_wildcard(self.shear_speed_m_s)}"
            f"_d{format_wildcard(self.shear_local_damping)}{self._size_tag}_s{self.packing_seed}"
        )

    @property
    def _size_tag(self) -> str:
        """``_x2_deep2`` for a grouser scene twice the config's size on a bed twice as deep
        again; empty for the config's own."""
        tag = "" if self.grouser_scale == 1.0 else f"_x{format_wildcard(self.grouser_scale)}"
        return tag + (
            "" if self.bed_depth_factor == 1.0 else f"_deep{format_wildcard(self.bed_depth_factor)}"
        )

    @property
    def bed_name(self) -> str:
        """The periodic bed a grouser run loads: only the discs, the bed's size and the seed
        make it."""
        return f"grouser_bed_r{format_wildcard(self.radius_scale)}{self._size_tag}_s{self.packing_seed}"

    def scene_config(self, config: Mapping[str, Any]) -> Mapping[str, Any]:
        """The config whose grouser scene this run is: the config itself, or for a run of
        another size a copy whose grouser height, bed length and bed depth are scaled (the
        pitch count, lambda and the grouser thickness's share of the pitch stay)."""
        if self.grouser_scale == 1.0 and self.bed_depth_factor == 1.0:
            return config
        grouser = dict(config["grouser"])
        for key in ("model_height_mm", "bed_length_mm", "grouser_thickness_mm"):
            grouser[key] = float(grouser[key]) * self.grouser_scale
        grouser["bed_depth_mm"] = float(grouser["bed_depth_mm"]) * self.grouser_scale * self.bed_depth_factor
        return {**config, "grouser": grouser}

    def scene_fidelity(self, config: Mapping[str, Any]) -> SceneFidelity:
        """The run as the scene builders take it (named "convergence"): its discs, distances,
        speed, shear damping and ramp; the consolidation's damping and time step stay the
        config's. A run shears at its one speed (dem_soil's residual speed does not apply: the
        ladder is of the speed)."""
        return replace(
            SceneFidelity.from_knobs(
                config,
                "convergence",
                {
                    "radius_scale": self.radius_scale,
                    "shear_speed_m_s": self.shear_speed_m_s,
                    "shear_distance_mm": self.shear_distance_mm,
                    "record_interval_mm": self.record_interval_mm,
                    "shear_local_damping": self.shear_local_damping,
                    "shear_ramp_mm": self.shear_ramp_mm,
                },
            ),
            residual_shear_speed_m_s=None,
            residual_shear_from_m=None,
        )

    def parameters(self, config: Mapping[str, Any], bed_state: str | None = None) -> dict[str, Any]:
        """The scene template's parameters (SI), on the run's packing seed."""
        fidelity = self.scene_fidelity(config)
        if self.scene == "direct_shear":
            return direct_shear_parameters(config, self.case, fidelity, self.packing_seed)
        return grouser_shear_parameters(
            self.scene_config(config), self.case, str(bed_state), fidelity, self.packing_seed
        )

    def scene_digest(self, config: Mapping[str, Any]) -> str:
        """12 hex digits of the SHA-256 of everything that makes the scene (its template's
        parameters, the bed's too for a grouser run, output names and paths left out): a record
        whose digest differs from the plan's came from another soil, geometry or code of the
        scene's parameters, and does not count."""

        def scene_only(parameters: Mapping[str, Any]) -> dict[str, Any]:
            return {
                key: value
                for key, value in parameters.items()
                if key not in ("bed_state", "output_csv", "output_summary", "output_state", *LABEL_PARAMETERS)
                and not (key in UNSET_WHEN_NULL and value is None)
            }

        made = {"scene": self.scene, "parameters": scene_only(self.parameters(config, "bed"))}
        if self.scene == "grouser_shear":
            made["bed"] = scene_only(self.bed_parameters(config))
        return json_digest(made)

    def bed_parameters(self, config: Mapping[str, Any]) -> dict[str, Any]:
        return grouser_bed_parameters(
            self.scene_config(config), self.scene_fidelity(config), self.packing_seed
        )

    def normal_stress_pa(self, config: Mapping[str, Any]) -> float:
        return 1e3 * self.case if self.scene == "direct_shear" else grouser_normal_stress(config)

    def shear_zone_height_m(self, config: Mapping[str, Any]) -> float:
        """The height over which the inertial number's shear rate is taken: the box (direct
        shear) or the grouser height (the soil between the grousers moves with the plate)."""
        if self.scene == "direct_shear":
            return 1e-3 * float(config["direct_shear"]["box_height_mm"])
        return grouser_geometry(self.scene_config(config), self.case).height

    def inertial_number(self, config: Mapping[str, Any]) -> float:
        return inertial_number(
            self.shear_speed_m_s,
            mean_disc_diameter_m(config, self.radius_scale),
            float(config["direct_shear"]["particle_density_kg_m3"]),
            self.normal_stress_pa(config),
            self.shear_zone_height_m(config),
        )


@dataclass(frozen=True)
class ConvergenceStudy:
    """The runs of the convergence study, from the config's ``convergence`` section."""

    cases: tuple[tuple[str, float], ...]  # (scene, normal stress kPa or lambda)
    speeds_m_s: tuple[float, ...]  # fastest first
    target_inertial_number: float
    target_cases: frozenset[tuple[str, float]]  # the cases whose ladder descends to the target
    past_target_cases: frozenset[tuple[str, float]]  # target cases that take one rung more
    shear_local_damping: float
    damping_ladder: tuple[float, ...]  # most damped first
    damping_ladder_speed_m_s: float
    seeds: tuple[int, ...]
    extra_seeds: tuple[int, ...]  # more seeds on the speed ladder's slow rungs, those at or
    extra_seeds_from_speed_m_s: float  # below this speed (0: none): the preset check's scatter
    base: ConvergenceRun  # the discs, distances and ramp of every run
    record_intervals_mm: Mapping[str, float]  # by scene: the grouser curve's brittle early peak
    # wants finer records than the direct shear's (docs/convergence.md, 2026-12-18)

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> ConvergenceStudy:
        study = config["convergence"]
        preset = config["fidelity_presets"][study["base_preset"]]
        grouser_stress_kpa = 1e-3 * grouser_normal_stress(config)
        stresses = [
            grouser_stress_kpa if stress is None else float(stress)
            for stress in study["direct_shear_normal_stresses_kpa"]
        ]
        cases = [("direct_shear", stress) for stress in stresses] + [
            ("grouser_shear", float(ratio)) for ratio in study["grouser_lambdas"]
        ]

        def named_cases(prefix: str) -> frozenset[tuple[str, float]]:
            return frozenset(
                [
                    ("direct_shear", grouser_stress_kpa if stress is None else float(stress))
                    for stress in study[f"{prefix}_direct_shear_normal_stresses_kpa"]
                ]
                + [("grouser_shear", float(ratio)) for ratio in study[f"{prefix}_grouser_lambdas"]]
            )

        record_intervals_mm = {
            scene: float(
                preset["record_interval_mm"]
                if study[f"{prefix}_record_interval_mm"] is None
                else study[f"{prefix}_record_interval_mm"]
            )
            for scene, prefix in zip(SCENES, ("direct_shear", "grouser"))
        }
        base = ConvergenceRun(
            scene="direct_shear",
            case=stresses[0] if stresses else 0.0,
            radius_scale=float(preset["radius_scale"]),
            shear_distance_mm=float(preset["shear_distance_mm"]),
            record_interval_mm=record_intervals_mm[SCENES[0]],
            shear_ramp_mm=float(study["shear_ramp_mm"]),
            shear_speed_m_s=float(study["shear_speeds_m_s"][0]),
            shear_local_damping=float(study["shear_local_damping"]),
            packing_seed=int(study["packing_seeds"][0]),
        )
        return cls(
            cases=tuple(cases),
            speeds_m_s=tuple(float(v) for v in study["shear_speeds_m_s"]),
            target_inertial_number=float(study["target_inertial_number"]),
            target_cases=named_cases("target"),
            past_target_cases=named_cases("past_target"),
            shear_local_damping=float(study["shear_local_damping"]),
            damping_ladder=tuple(float(d) for d in study["damping_ladder"]),
            damping_ladder_speed_m_s=float(study["damping_ladder_speed_m_s"]),
            seeds=tuple(int(s) for s in study["packing_seeds"]),
            extra_seeds=tuple(int(s) for s in study["extra_packing_seeds"]),
            extra_seeds_from_speed_m_s=float(study["extra_seeds_from_speed_m_s"] or 0.0),
            base=base,
            record_intervals_mm=record_intervals_mm,
        )

    def _run(self, scene: str, case: float, speed: float, damping: float, seed: int) -> ConvergenceRun:
        return replace(
            self.base,
            scene=scene,
            case=case,
            record_interval_mm=self.record_intervals_mm[scene],
            shear_speed_m_s=speed,
            shear_local_damping=damping,
            packing_seed=seed,
        )

    def speed_ladder(self, config: Mapping[str, Any], scene: str, case: float) -> list[float]:
        """The speeds a case runs at: fastest first; for a target case down to the first whose
        inertial number is at or below the target (all of them if none is), and at least
        MINIMUM_RUNGS of them (two to fit the rate law, one more to check it), a past-target case
        one speed further; for the others the first MINIMUM_RUNGS (the rate extrapolation covers
        them, as issue 27 allows)."""
        if (scene, case) not in self.target_cases:
            return list(self.speeds_m_s[:MINIMUM_RUNGS])
        speeds = []
        for speed in self.speeds_m_s:
            speeds.append(speed)
            reached = (
                self._run(scene, case, speed, self.shear_local_damping, self.seeds[0]).inertial_number(config)
                <= self.target_inertial_number
            )
            if reached and len(speeds) >= MINIMUM_RUNGS:
                break
        past = int((scene, case) in self.past_target_cases)
        return list(self.speeds_m_s[: len(speeds) + past])

    def speed_rung_seeds(self, speed: float) -> tuple[int, ...]:
        """The packing seeds of a speed-ladder rung: every rung's, and on the slow rungs (at or
        below ``extra_seeds_from_speed_m_s``) the extra seeds too."""
        if speed <= self.extra_seeds_from_speed_m_s:
            return self.seeds + self.extra_seeds
        return self.seeds

    def ladders(self, config: Mapping[str, Any]) -> dict[tuple[str, float, str], list[list[ConvergenceRun]]]:
        """(scene, case, ladder) -> the ladder's rungs, each a list of one run per seed."""
        ladders = {}
        for scene, case in self.cases:
            ladders[(scene, case, "speed")] = [
                [
                    self._run(scene, case, speed, self.shear_local_damping, seed)
                    for seed in self.speed_rung_seeds(speed)
                ]
                for speed in self.speed_ladder(config, scene, case)
            ]
            ladders[(scene, case, "damping")] = [
                [self._run(scene, case, self.damping_ladder_speed_m_s, damping, seed) for seed in self.seeds]
                for damping in self.damping_ladder
            ]
        return ladders

    def runs(self, config: Mapping[str, Any]) -> dict[str, ConvergenceRun]:
        """Every run by name (a run two ladders share runs once), cheapest first: by speed,
        fastest first, then by seed, so that an interrupted study has its fast rungs on
        every seed before its slow ones."""
        runs = {run.name: run for ladder in self.ladders(config).values() for rung in ladder for run in rung}
        ordered = sorted(
            runs.values(),
            key=lambda run: (
                -run.shear_speed_m_s,
                run.packing_seed,
                SCENES.index(run.scene),
                run.case,
                -run.shear_local_damping,
            ),
        )
        return {run.name: run for run in ordered}

    def beds(self, config: Mapping[str, Any]) -> dict[str, ConvergenceRun]:
        """One periodic bed per seed for the grouser runs (named by ``bed_name``)."""
        return {run.bed_name: run for run in self.runs(config).values() if run.scene == "grouser_shear"}


def study_base_run(config: Mapping[str, Any], section: str, scene: str, case: float) -> ConvergenceRun:
    """The run of a study section that names its own fidelity and shear knobs (the scale
    transfer, the operating strength: :func:`dpnc.config.study_shear_knobs`), on its first seed."""
    knobs = study_shear_knobs(config, section)
    return ConvergenceRun(
        scene=scene,
        case=float(case),
        radius_scale=float(knobs["radius_scale"]),
        shear_distance_mm=float(knobs["shear_distance_mm"]),
        record_interval_mm=float(knobs["record_interval_mm"]),
        shear_ramp_mm=float(knobs["shear_ramp_mm"]),
        shear_speed_m_s=float(knobs["shear_speed_m_s"]),
        shear_local_damping=float(knobs["shear_local_damping"]),
        packing_seed=int(config[section]["packing_seeds"][0]),
    )


# ---- records -------------------------------------------------------------------------------


def record_matches(path: Path | str, run: ConvergenceRun, config: Mapping[str, Any]) -> bool:
    """Whether the record at ``path`` exists and is of ``run`` as the config makes it now (the
    same :meth:`ConvergenceRun.scene_digest`)."""
    path = Path(path)
    if not path.exists():
        return False
    return json.loads(path.read_text()).get("scene_digest") == run.scene_digest(config)


def missing_runs(
    runs: Mapping[str, ConvergenceRun], records_folder: Path | str, config: Mapping[str, Any]
) -> list[str]:
    """The names of the runs that have no record in ``records_folder`` yet, or one of another
    scene (soil, geometry, ...: :func:`record_matches`), in the plan's order."""
    folder = Path(records_folder)
    return [name for name, run in runs.items() if not record_matches(folder / f"{name}.json", run, config)]


def measure(
    run: ConvergenceRun,
    config: Mapping[str, Any],
    curve,
    summary: Mapping[str, Any],
    cpu_time_s: float,
    wall_time_s: float,
    bed_cpu_time_s: float = 0.0,
) -> dict[str, Any]:
    """A finished run's record figures: tau_max, tau_res = Kr tau_max and K_omega = Kw of Wong's
    hump law fitted to the curve, the moving-average peak the calibration reads, the shear
    displacement at the curve's peak (K_omega as the paper reads it off the curve, Fig. 7:
    :func:`dpnc.curves.displacement_at_curve_peak`), the moving
    side's reading above the stationary side's, the normal stress's largest drift, the cost."""
    from dpnc.curves import displacement_at_curve_peak, peak_shear_stress

    window = 1e-3 * float(config["calibration"]["peak_window_mm"])
    peak, _ = peak_shear_stress(curve.shear_displacement, curve.shear_stress, window)
    stress = run.normal_stress_pa(config)
    return {
        **hump_law_figures(curve),
        "peak_moving_average_pa": float(peak),
        # records before 2026-12-21 hold "peak_displacement_m", the displacement at the moving
        # average's maximum: at the curve's start for an early peak (dpnc.curves), not read
        "curve_peak_displacement_m": displacement_at_curve_peak(curve.shear_displacement, curve.shear_stress),
        "moving_minus_stationary_mean_pa": float(summary["moving_minus_stationary_mean_pa"]),
        "normal_stress_largest_drift": float(np.max(np.abs(curve.normal_stress - stress)) / stress),
        "particles": int(summary["particles"]),
        "cpu_time_s": float(cpu_time_s),
        "wall_time_s": float(wall_time_s),
        "bed_cpu_time_s": float(bed_cpu_time_s),
    }


def hump_law_figures(curve) -> dict[str, float]:
    """tau_max, tau_res = Kr tau_max and K_omega = Kw of Wong's hump law fitted to a curve (a
    :class:`dpnc.curves.ShearCurve`), and the fit's RMSE: the records' figure names."""
    from dpnc.fitting import fit_law

    fit = fit_law("wong_hump", curve.shear_displacement, curve.shear_stress)
    return {
        "tau_max_pa": float(fit.params["tau_max"]),
        "tau_res_pa": float(fit.params["Kr"] * fit.params["tau_max"]),
        "k_omega_m": float(fit.params["Kw"]),
        "fit_rmse_pa": float(fit.rmse),
    }


def record(
    run: ConvergenceRun,
    config: Mapping[str, Any],
    figures: Mapping[str, Any] | None,
    failure: Mapping[str, str] | None,
    commit: str,
    config_digest: str,
    date: str,
) -> dict[str, Any]:
    """The JSON record of one run: its knobs, its figures (or the named failure), provenance."""
    return {
        "run": run.name,
        "knobs": asdict(run),
        "scene_digest": run.scene_digest(config),
        "normal_stress_pa": run.normal_stress_pa(config),
        "inertial_number": run.inertial_number(config),
        "figures": None if figures is None else dict(figures),
        "failure": None if failure is None else dict(failure),
        "commit": commit,
        "config": config_digest,
        "date": date,
    }


def read_records(paths: Iterable[Path | str]) -> pd.DataFrame:
    """One row per record: the knobs, the inertial number, the RECORD_FIGURES (NaN for a
    failed run; the displacement at the curve's peak NaN in records before 2026-12-21) and the
    failure's reason ("" if it ran)."""
    rows = []
    for path in paths:
        document = read_summary(path, {})  # strict JSON: a NaN figure is refused naming its key
        figures = document["figures"] or {}
        rows.append(
            {
                "run": document["run"],
                **document["knobs"],
                "inertial_number": document["inertial_number"],
                **{quantity: figures.get(quantity, math.nan) for quantity in RECORD_FIGURES},
                "cpu_time_s": figures.get("cpu_time_s", math.nan),
                "failure": (document["failure"] or {}).get("reason", ""),
                "commit": document["commit"],
            }
        )
    return pd.DataFrame(rows)


# ---- tables --------------------------------------------------------------------------------


def ran_records(records: pd.DataFrame, names: Iterable[str]) -> pd.DataFrame:
    """The rows of :func:`read_records` that are of the runs ``names`` and did not fail."""
    return records[records["run"].isin(list(names)) & (records["failure"] == "")]


def _indexed(records: pd.DataFrame) -> pd.DataFrame:
    return records.set_index("run") if not records.empty else pd.DataFrame()


def _ran(rung: Sequence[ConvergenceRun], by_name: pd.DataFrame) -> list[ConvergenceRun]:
    """The runs of a rung with a record that is not a failure."""
    return [run for run in rung if run.name in by_name.index and not by_name.loc[run.name, "failure"]]


def ladder_table(study: ConvergenceStudy, config: Mapping[str, Any], records: pd.DataFrame) -> pd.DataFrame:
    """One row per case, ladder and rung: the seed mean, standard deviation and count of each
    quantity over the seeds that ran, the inertial number, the mean CPU time per run, and the
    seeds still missing (no record yet) or failed."""
    by_name = _indexed(records)
    rows = []
    for (scene, _case, ladder), rungs in study.ladders(config).items():
        for rung in rungs:
            first = rung[0]
            present = [run for run in rung if run.name in by_name.index]
            ran = _ran(rung, by_name)
            row = {
                "scene": scene,
                "case": first.case_name,
                "ladder": ladder,
                "shear_speed_m_s": first.shear_speed_m_s,
                "shear_local_damping": first.shear_local_damping,
                "inertial_number": first.inertial_number(config),
                "seeds_ran": len(ran),
                "seeds_failed": len(present) - len(ran),
                "seeds_missing": len(rung) - len(present),
                "failures": "; ".join(
                    sorted(
                        {
                            by_name.loc[run.name, "failure"]
                            for run in present
                            if by_name.loc[run.name, "failure"]
                        }
                    )
                ),
            }
            for quantity in QUANTITIES:
                values = np.array([by_name.loc[run.name, quantity] for run in ran], dtype=float)
                row[f"{quantity}_mean"] = float(values.mean()) if values.size else math.nan
                row[f"{quantity}_std"] = float(values.std(ddof=1)) if values.size > 1 else math.nan
            cpu = [by_name.loc[run.name, "cpu_time_s"] for run in ran]
            row["cpu_time_s_mean"] = float(np.mean(cpu)) if cpu else math.nan
            rows.append(row)
    return pd.DataFrame(rows)


def rate_law(inertial: np.ndarray, q0: float, a: float, n: float) -> np.ndarray:
    """q(I) = q0 + a I^n."""
    return q0 + a * np.power(inertial, n)


EXPONENT_BOUNDS = (0.25, 2.0)  # n of the rate law; with three rungs n is fixed at 1


def fit_rate_law(inertial: Sequence[float], values: Sequence[float]) -> tuple[float, float, float]:
    """(q0, a, n) of q(I) = q0 + a I^n by least squares; n is searched in EXPONENT_BOUNDS with
    four or more points and fixed at 1 with two or three (a straight line in I)."""
    x = np.asarray(inertial, dtype=float)
    y = np.asarray(values, dtype=float)
    if x.size < 2:
        raise ValueError(f"a rate law needs at least two rungs, got {x.size}")

    exponents = np.linspace(*EXPONENT_BOUNDS, 176) if x.size >= 4 else np.array([1.0])
    # least squares of y = q0 + a x^n for every n at once (closed form of a straight line in x^n)
    powers = np.power(x[np.newaxis, :], exponents[:, np.newaxis])
    centred = powers - powers.mean(axis=1, keepdims=True)
    spread = np.sum(centred**2, axis=1)
    slopes = np.where(spread > 0, centred @ (y - y.mean()) / np.where(spread > 0, spread, 1.0), 0.0)
    intercepts = y.mean() - slopes * powers.mean(axis=1)
    residuals = np.sum((intercepts[:, np.newaxis] + slopes[:, np.newaxis] * powers - y) ** 2, axis=1)
    best = int(np.argmin(residuals))
    return float(intercepts[best]), float(slopes[best]), float(exponents[best])


def extrapolate(
    inertial: Sequence[float], per_seed: Sequence[Sequence[float]], resamples: int = 400, seed: int = 0
) -> dict[str, float]:
    """The quasi-static estimate q0 of one quantity on one speed ladder: the rate law fitted to
    the seed means of the rungs; its uncertainty the standard deviation of q0 over bootstrap
    resamples of each rung's seeds."""
    means = [float(np.mean(values)) for values in per_seed]
    q0, a, n = fit_rate_law(inertial, means)
    generator = np.random.default_rng(seed)
    boot = []
    for _ in range(resamples):
        resampled = [float(np.mean(generator.choice(values, size=len(values)))) for values in per_seed]
        boot.append(fit_rate_law(inertial, resampled)[0])
    return {"q0": q0, "a": a, "n": n, "q0_std": float(np.std(boot, ddof=1)) if resamples > 1 else math.nan}


def extrapolation_table(
    study: ConvergenceStudy, config: Mapping[str, Any], records: pd.DataFrame
) -> pd.DataFrame:
    """One row per case and quantity of the speed ladders: q0 and its uncertainty from every
    rung that ran on at least two seeds, and the check -- the rate law fitted without the
    slowest such rung predicts it within that rung's seed scatter (one standard deviation,
    plus the prediction's own bootstrap uncertainty)."""
    by_name = _indexed(records)
    rows = []
    for (scene, _case, ladder), rungs in study.ladders(config).items():
        if ladder != "speed":
            continue
        inertial, per_seed = [], []
        for rung in rungs:
            ran = _ran(rung, by_name)
            values = {
                quantity: [float(by_name.loc[run.name, quantity]) for run in ran] for quantity in QUANTITIES
            }
            if len(values[QUANTITIES[0]]) >= 2:
                inertial.append(rung[0].inertial_number(config))
                per_seed.append(values)
        for quantity in QUANTITIES:
            row = {
                "scene": scene,
                "case": rungs[0][0].case_name,
                "quantity": quantity,
                "rungs": len(inertial),
                "least_inertial_number": min(inertial) if inertial else math.nan,
            }
            series = [values[quantity] for values in per_seed]
            if len(inertial) >= 2:
                fit = extrapolate(inertial, series)
                row.update(q0=fit["q0"], q0_std=fit["q0_std"], a=fit["a"], n=fit["n"])
            if len(inertial) >= 3:
                held_out = int(np.argmin(inertial))
                kept = [index for index in range(len(inertial)) if index != held_out]
                fit = extrapolate([inertial[i] for i in kept], [series[i] for i in kept])
                predicted = float(rate_law(np.array(inertial[held_out]), fit["q0"], fit["a"], fit["n"]))
                measured = float(np.mean(series[held_out]))
                scatter = float(np.std(series[held_out], ddof=1))
                row.update(
                    slowest_predicted=predicted,
                    slowest_measured=measured,
                    slowest_scatter=scatter,
                    prediction_within_scatter=bool(abs(predicted - measured) <= scatter + fit["q0_std"]),
                )
            rows.append(row)
    return pd.DataFrame(rows)


def paired_change_table(
    study: ConvergenceStudy, config: Mapping[str, Any], records: pd.DataFrame
) -> pd.DataFrame:
    """How much each quantity moves between a speed-ladder rung and its case's slowest rung
    (the one that ran on two seeds or more, as the preset check takes), seed by seed: the rungs
    of a seed shear the same packing, so the paired change is free of the packing's own scatter
    that a difference of two seed means carries.  One row per rung other than the slowest and
    quantity: the seeds both ran on, the mean of rung - slowest over them and its standard
    error (NaN on fewer than two seeds)."""
    by_name = _indexed(records)
    rows = []
    for (_scene, _case, ladder), rungs in study.ladders(config).items():
        if ladder != "speed":
            continue
        ran = [{run.packing_seed: run.name for run in _ran(rung, by_name)} for rung in rungs]
        candidates = [index for index, seeds in enumerate(ran) if len(seeds) >= 2]
        if not candidates:
            continue
        slowest = min(candidates, key=lambda index: rungs[index][0].inertial_number(config))
        for index, rung in enumerate(rungs):
            if index == slowest:
                continue
            shared = sorted(set(ran[index]) & set(ran[slowest]))
            for quantity in QUANTITIES:
                changes = np.array(
                    [
                        float(by_name.loc[ran[index][seed], quantity])
                        - float(by_name.loc[ran[slowest][seed], quantity])
                        for seed in shared
                    ]
                )
                enough = len(changes) >= 2
                rows.append(
                    {
                        "shear_speed_m_s": rung[0].shear_speed_m_s,
                        "case": rung[0].case_name,
                        "quantity": quantity,
                        "paired_seeds": len(changes),
                        "paired_change": float(changes.mean()) if enough else math.nan,
                        "paired_change_se": (
                            float(changes.std(ddof=1) / math.sqrt(len(changes))) if enough else math.nan
                        ),
                    }
                )
    return pd.DataFrame(
        rows,
        columns=["shear_speed_m_s", "case", "quantity", "paired_seeds", "paired_change", "paired_change_se"],
    )


def preset_check_table(
    ladders: pd.DataFrame, extrapolation: pd.DataFrame, paired: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Is a preset at each speed of the speed ladders on the converged side (issue 27, point 4)?
    One row per speed, case and quantity: the rung's seed mean against its reference, and whether
    it is within the reference's scatter.  The reference is the case's slowest rung that ran on
    two seeds or more (allowed: that rung's seed standard deviation) or, at that slowest rung
    itself, the extrapolated q0 (allowed: the rung's own seed standard deviation plus q0's
    uncertainty, as the held-out check allows); a speed the case did not run has no row.  A
    speed is converged when every one of its rows is within.  With ``paired``
    (:func:`paired_change_table`) each row also carries the seed-by-seed change from the slowest
    rung and its standard error, which say whether a row outside is a change or the seeds'
    chance; they do not enter ``within``."""
    rows = []
    speed_rungs = ladders[(ladders["ladder"] == "speed") & (ladders["seeds_ran"] >= 2)]
    for (scene, case), rungs in speed_rungs.groupby(["scene", "case"], sort=False):
        slowest = rungs.loc[rungs["inertial_number"].idxmin()]
        for _, rung in rungs.iterrows():
            for quantity in QUANTITIES:
                value, spread = rung[f"{quantity}_mean"], rung[f"{quantity}_std"]
                if rung.name != slowest.name:
                    reference, allowed, kind = (
                        slowest[f"{quantity}_mean"],
                        slowest[f"{quantity}_std"],
                        "slowest",
                    )
                else:
                    fit = extrapolation[
                        (extrapolation["case"] == case) & (extrapolation["quantity"] == quantity)
                    ]
                    if fit.empty or not np.isfinite(fit["q0"].iloc[0]):
                        continue
                    reference, kind = float(fit["q0"].iloc[0]), "extrapolated"
                    allowed = spread + float(fit["q0_std"].iloc[0])
                rows.append(
                    {
                        "shear_speed_m_s": rung["shear_speed_m_s"],
                        "scene": scene,
                        "case": case,
                        "quantity": quantity,
                        "inertial_number": rung["inertial_number"],
                        "value": value,
                        "value_std": spread,
                        "reference": reference,
                        "reference_kind": kind,
                        "allowed": allowed,
                        "within": bool(abs(value - reference) <= allowed),
                    }
                )
    check = pd.DataFrame(
        rows,
        columns=[
            "shear_speed_m_s",
            "scene",
            "case",
            "quantity",
            "inertial_number",
            "value",
            "value_std",
            "reference",
            "reference_kind",
            "allowed",
            "within",
        ],
    )
    if paired is None:
        return check
    return check.merge(paired, on=["shear_speed_m_s", "case", "quantity"], how="left")


def write_convergence_tables(
    config: Mapping[str, Any],
    record_paths: Iterable[Path | str],
    ladders_path: Path | str,
    extrapolation_path: Path | str,
    figure_path: Path | str | None = None,
    preset_check_path: Path | str | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The ladder, extrapolation and preset-check tables (CSV) and the figure, from the records
    that exist."""
    import logging

    from dpnc.io import atomic_output

    study = ConvergenceStudy.from_config(config)
    planned = study.runs(config)
    records = read_records(
        path
        for path in record_paths
        if Path(path).stem in planned and record_matches(path, planned[Path(path).stem], config)
    )
    ladders = ladder_table(study, config, records)
    extrapolation = extrapolation_table(study, config, records)
    tables = [(ladders, ladders_path), (extrapolation, extrapolation_path)]
    if preset_check_path is not None:
        paired = paired_change_table(study, config, records)
        tables.append((preset_check_table(ladders, extrapolation, paired), preset_check_path))
    for table, path in tables:
        with atomic_output(path) as temporary:
            table.to_csv(temporary, index=False, float_format="%.6g")
    if figure_path is not None:
        from dpnc.convergence_figures import plot_convergence

        plot_convergence(ladders, extrapolation, figure_path)
    missing = int(ladders["seeds_missing"].sum()) if not ladders.empty else 0
    logging.info("convergence: %d records, %d runs of the plan still missing", len(records), missing)
    return ladders, extrapolation
