"""Automatic calibration of the DEM micro-parameters against the Mohr-Coulomb target (issue 7).

One set of micro-parameters (bond strength, contact friction, rolling resistance: the names and
bounds come from the config) must reproduce the soil's c and phi at every normal stress.  The
search is scipy's trust-region least squares (:func:`scipy.optimize.least_squares`, method
``trf``, bounds) on the residuals ``(c - c_target) / (tol_c c_target)`` and
``(phi - phi_target) / tol_phi``, in the unit cube of the bounds, with finite-difference steps
wide enough to see through the packing scatter.  It runs in two stages with a budget of trials
each (a trial is one parameter set: every normal stress on every packing seed):

1. explore on a cheap fidelity (draft), the Jacobian by finite differences;
2. confirm: the best explored sets run at the study's fidelity, and the search goes on from the
   best of them at that fidelity for the rest of its budget, with the sensitivities (an affine
   fit to the explored trials) learnt while exploring, so each step costs one trial;
3. resolve (with ``calibrate.resolve_runs``): the best confirmed set runs on further packings,
   its peaks pooled with those it has, until its verdict stands at two standard errors
   (within the goal or outside it: :meth:`Goal.resolves`) or the runs are spent (each step at
   most doubles the runs, so a set outside the goal shows it early).  One trial at two
   packings cannot tell a set 5 % off from one on target (its c scatters by some 13 % at
   standard); the resolved set's verdict stands at two standard errors.  With the Gaussian
   process, the stage goes one step at a time, each on the set best for the ensemble given
   the steps before it: every trial shares its packings, so their residuals are shifted by
   the offset the steps measured between those packings and new ones (:func:`packing_shift`),
   which may re-rank them.  A set that its steps put outside the goal, or whose verdict would
   not stand within the budget, is left, and the search goes back to the confirm stage
   (within its budget) from the offset.

With ``calibrate.search: gaussian_process`` the explore and confirm stages choose their trials
with :mod:`dpnc.gp_search` instead: a Gaussian-process model of the residuals over the unit cube,
fitted to every clean trial at the stage's fidelity, puts each trial where the goal is most
likely, and the stage stops once a trial is GP_STOP_PROBABILITY likely within it (or its budget
is spent); the confirm stage's model is the explore stage's plus a model of how the confirm
fidelity departs from it (multi-fidelity), so it needs few dear trials.

Every trial is recorded in a table (parameters, c, phi, errors, DEM runs, CPU time, or the
named reason it failed).  The search is deterministic, so an interrupted calibration replays its
path from the table and runs only the trials it has not run; a failed trial counts as a large
residual and the search carries on.
"""

from __future__ import annotations

import copy
import json
import math
import resource
import threading
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml
from scipy.optimize import least_squares

from dpnc.calibration import fit_mohr_coulomb
from dpnc.config import validate_config
from dpnc.gp_search import (
    Observations,
    ResidualModel,
    initial_design,
    most_promising,
    propose,
    within_tolerance_probability,
)
from dpnc.io import atomic_output
from dpnc.provenance import json_digest
from dpnc.scenes.direct_shear import direct_shear_packing_parameters, direct_shear_parameters
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.shared import LABEL_PARAMETERS, SceneFidelity, consolidation_friction

# a packing's parameters that only name it or its files (not what it is made of)
PACKING_LABELS = ("description", "output_state", "output_summary")
SEARCHES = ("trust_region", "gaussian_process")  # calibrate.search
# the Gaussian-process search stops once a trial is this likely within the goal (its model's
# estimate of the trials' mean there; the resolve stage then shows the ensemble's)
GP_STOP_PROBABILITY = 0.95
# residual of a trial that failed: far outside any tolerance, so the search turns away from it
FAILED_RESIDUAL = 50.0
TRIAL_COLUMNS = (
    "trial",
    "stage",
    "fidelity",
    "status",
    "failure",
    "cohesion_kpa",
    "friction_angle_deg",
    "cohesion_error_relative",
    "friction_angle_error_deg",
    "cohesion_standard_error_kpa",
    "friction_angle_standard_error_deg",
    "objective",
    "within_goal",
    "resolved",
    "dem_runs",
    "cpu_time_s",
    "peak_stresses_kpa",
    "normal_stresses_kpa",
    "packing_seeds",
)


def _rounded(value: float) -> float:
    """A parameter value to 10 significant digits: what the trial table keeps and matches."""
    return float(f"{float(value):.10g}")


@dataclass(frozen=True)
class SearchSpace:
    """The searched ``dem_soil`` keys and their bounds (config units, e.g. kPa)."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> SearchSpace:
        bounds = config["calibrate"]["parameters"]
        names = tuple(bounds)
        return cls(
            names=names,
            lower=np.array([float(bounds[n][0]) for n in names]),
            upper=np.array([float(bounds[n][1]) for n in names]),
        )

    def values(self, unit: Sequence[float]) -> dict[str, float]:
        """Parameters at a point of the unit cube, rounded as :func:`_rounded` (so that a
        replayed search finds its recorded trials)."""
        point = self.lower + np.clip(np.asarray(unit, dtype=float), 0.0, 1.0) * (self.upper - self.lower)
        return {name: _rounded(value) for name, value in zip(self.names, point)}

    def unit(self, values: Mapping[str, float]) -> np.ndarray:
        return np.array(
            [(float(values[n]) - lo) / (hi - lo) for n, lo, hi in zip(self.names, self.lower, self.upper)]
        )


@dataclass(frozen=True)
class TrialResult:
    """What one parameter set gave: c and phi of the Mohr-Coulomb line through its peaks, or the
    named reason it failed."""

    cohesion: float = math.nan  # Pa
    friction_angle_deg: float = math.nan
    peak_stresses: tuple = ()  # Pa, the peaks the fit rests on, in the order of the runs
    dem_runs: int = 0  # DEM runs this trial ran (a resolve trial also pools
    # the peaks of runs an earlier trial of its set ran)
    cpu_time_s: float = 0.0
    failure: str = ""
    cohesion_standard_error: float = math.nan  # Pa, of the fit (its peaks' scatter)
    friction_angle_standard_error_deg: float = math.nan
    # Pa and seed of each peak (a table written before 2026-12-24 lacks them: run_layout)
    normal_stresses: tuple = ()
    packing_seeds: tuple = ()

    @classmethod
    def of_runs(
        cls, runs: Sequence[tuple[float, int]], peaks: Sequence[float], dem_runs: int, cpu_time_s: float
    ) -> TrialResult:
        """The Mohr-Coulomb line through ``peaks`` (Pa) of ``runs`` ((normal stress Pa, packing
        seed) each), with its standard errors and the runs' layout.  Where the stresses do not all
        have as many runs (a resolve step's design), the standard errors are the ones that do not
        assume every stress scatters alike (``fit_mohr_coulomb(robust=True)``): most of those
        runs sit at the grouser's stress, whose peaks scatter less than the others'."""
        _, counts = _design_of(runs)
        fit = fit_mohr_coulomb([sigma for sigma, _ in runs], peaks, robust=bool(np.ptp(counts) > 0))
        return cls(
            cohesion=fit.cohesion,
            friction_angle_deg=fit.friction_angle_deg,
            cohesion_standard_error=fit.cohesion_standard_error,
            friction_angle_standard_error_deg=fit.friction_angle_standard_error_deg,
            peak_stresses=tuple(peaks),
            dem_runs=dem_runs,
            cpu_time_s=cpu_time_s,
            normal_stresses=tuple(sigma for sigma, _ in runs),
            packing_seeds=tuple(seed for _, seed in runs),
        )


@dataclass(frozen=True)
class Goal:
    """The Mohr-Coulomb target and the tolerances that scale the residuals (SI, degrees)."""

    cohesion: float
    friction_angle_deg: float
    cohesion_tolerance: float  # relative
    friction_angle_tolerance_deg: float

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> Goal:
        return cls(
            cohesion=1e3 * float(config["soil"]["cohesion_kpa"]),
            friction_angle_deg=float(config["soil"]["friction_angle_deg"]),
            cohesion_tolerance=float(config["calibrate"]["cohesion_tolerance"]),
            friction_angle_tolerance_deg=float(config["calibrate"]["friction_angle_tolerance_deg"]),
        )

    def runs_to_resolve(self, result: TrialResult) -> float:
        """DEM runs a trial would need for its verdict to stand at two standard errors, were its
        estimates to stay where they are: within the goal, every residual's two standard errors
        inside the tolerance (``|r| + 2 e <= 1``); outside it, one residual's beyond it
        (``|r| - 2 e > 1``).  From the runs its fit rests on and its standard errors, which fall
        as one over the square root of the runs; on target that is the runs at which the errors
        are half the tolerances, and the nearer an estimate is to the goal's edge the more runs
        it takes (inf on the edge).  nan for a failed trial or one without standard errors."""
        runs = fitted_runs(result)
        if result.failure or not runs:
            return math.nan
        residuals, errors = np.abs(self.residuals(result)), self.residual_errors(result)
        if not np.all(np.isfinite(errors)):
            return math.nan
        with np.errstate(divide="ignore"):
            outside = residuals > 1.0
            if outside.any():  # one residual beyond the goal suffices for the verdict
                needed = errors[outside] / (0.5 * (residuals[outside] - 1.0))
                return float(runs * np.min(needed) ** 2)
            needed = errors / (0.5 * (1.0 - residuals))
            return float(runs * np.max(needed) ** 2)

    def may_meet(self, result: TrialResult, shift: np.ndarray | None = None) -> bool:
        """Whether the goal is within two standard errors of the trial's c and phi (a trial
        without standard errors: whether its estimates are within the goal); ``shift`` is added
        to its residuals first (:func:`packing_shift`)."""
        if result.failure:
            return False
        errors = np.nan_to_num(self.residual_errors(result), nan=0.0)
        residuals = self.residuals(result) + (0.0 if shift is None else shift)
        return bool(np.all(np.abs(residuals) - 2.0 * errors <= 1.0))

    def resolves(self, result: TrialResult) -> bool:
        """Whether the trial's verdict stands at two standard errors: within the goal (every
        residual's two standard errors inside the tolerance) or outside it (one's beyond)."""
        if result.failure:
            return False
        residuals, errors = np.abs(self.residuals(result)), self.residual_errors(result)
        if not np.all(np.isfinite(errors)):
            return False
        return bool(np.all(residuals + 2.0 * errors <= 1.0) or np.any(residuals - 2.0 * errors > 1.0))

    def residual_errors(self, result: TrialResult) -> np.ndarray:
        """The residuals' standard errors (of the trial's fit over its packings), in the
        residuals' units; nan where the fit has none."""
        return np.array(
            [
                result.cohesion_standard_error / (self.cohesion_tolerance * self.cohesion),
                result.friction_angle_standard_error_deg / self.friction_angle_tolerance_deg,
            ]
        )

    def residuals(self, result: TrialResult) -> np.ndarray:
        if result.failure:
            return np.array([FAILED_RESIDUAL, FAILED_RESIDUAL])
        return np.array(
            [
                (result.cohesion - self.cohesion) / (self.cohesion_tolerance * self.cohesion),
                (result.friction_angle_deg - self.friction_angle_deg) / self.friction_angle_tolerance_deg,
            ]
        )


def fitted_runs(result: TrialResult) -> int:
    """The DEM runs whose peaks a trial's fit rests on (its peaks; without them, its runs)."""
    return len(result.peak_stresses) or int(result.dem_runs)


class BudgetExhausted(Exception):
    """The stage has run as many trials as its budget allows."""


TRIALS_FOLDER = "validation/calibration"
"""The tracked folder of the trial table (``trials.csv``) and the configs its rows name by hash
(``configs/``): the calibration's trials accumulate from one machine to the next."""
PROVENANCE_COLUMNS = ("scene_digest", "commit", "config")


def calibration_normal_stresses_kpa(config: Mapping[str, Any]) -> list[float]:
    """The normal stresses a trial shears at, kPa: ``calibrate.normal_stresses_kpa`` (a null in
    it: the grouser scenes' normal stress), or, absent or null, ``direct_shear``'s."""
    stresses = config["calibrate"].get("normal_stresses_kpa")
    if stresses is None:
        return [float(sigma) for sigma in config["direct_shear"]["normal_stresses_kpa"]]
    grouser_kpa = 1e-3 * grouser_normal_stress(config)
    return [grouser_kpa if sigma is None else float(sigma) for sigma in stresses]


def trial_runs(config: Mapping[str, Any], extra_packings: int | Sequence[int] = 0) -> list[tuple[float, int]]:
    """(normal stress kPa, packing seed) of every run of a trial: each of
    :func:`calibration_normal_stresses_kpa` on each of the calibration's packing seeds
    (``calibrate.packing_seeds``, else ``direct_shear``'s) and ``extra_packings`` seeds after the
    largest (the resolve stage): as many at every stress, or (a sequence, one count per stress
    in that order) a count of its own at each (:func:`resolve_step_runs`)."""
    seeds = [
        int(seed)
        for seed in config["calibrate"].get("packing_seeds") or config["direct_shear"]["packing_seeds"]
    ]
    stresses = calibration_normal_stresses_kpa(config)
    if isinstance(extra_packings, int | np.integer):
        extra_packings = [int(extra_packings)] * len(stresses)
    if len(extra_packings) != len(stresses):
        raise ValueError(
            f"extra_packings: {len(extra_packings)} counts for the calibration's "
            f"{len(stresses)} normal stresses"
        )
    return [
        (sigma, seed)
        for sigma, extra in zip(stresses, extra_packings, strict=True)
        for seed in seeds + [max(seeds) + added for added in range(1, int(extra) + 1)]
    ]


def trial_scene_digest(config: Mapping[str, Any], space: SearchSpace, fidelity: str) -> str:
    """12 hex digits naming what a trial at ``fidelity`` measures, the searched parameters left
    out: the direct-shear box, stresses and seeds, the preset, the other micro-parameters, the
    run tolerances, the calibration check and the soil target. A recorded trial whose digest
    differs came from another scene or target and is not reused."""
    made = {
        "fidelity": fidelity,
        "preset": config["fidelity_presets"][fidelity],
        "direct_shear": config["direct_shear"],
        "dem_soil": {key: value for key, value in config["dem_soil"].items() if key not in space.names},
        # the trials' packings consolidate with it (trial_config), searched or not
        "consolidation_friction": consolidation_friction(config),
        "normal_stress_tolerance": config["dem_run"]["normal_stress_tolerance"],
        "calibrate_packing_seeds": config["calibrate"].get("packing_seeds"),
        **(
            {}
            if config["calibrate"].get("normal_stresses_kpa") is None
            else {"calibrate_normal_stresses_kpa": calibration_normal_stresses_kpa(config)}
        ),
        "calibration": config["calibration"],
        "soil": config["soil"],
    }
    return json_digest(made)


@dataclass
class TrialLog:
    """The table of every trial, kept on disk after each one (atomically).

    With ``digest`` (fidelity -> :func:`trial_scene_digest`) each row records its scene digest,
    the source commit and the config (by hash, ``provenance``: commit and config digest), and
    only rows of the current digest take part in the search (``rows``); the others stay in the
    file (``foreign``), so a table shared by several machines and configs keeps every trial."""

    path: Path
    space: SearchSpace
    rows: list[dict] = field(default_factory=list)
    foreign: list[dict] = field(default_factory=list)
    digest: Callable[[str], str] | None = None
    provenance: Mapping[str, str] = field(default_factory=dict)

    @classmethod
    def open(
        cls,
        path: Path | str,
        space: SearchSpace,
        digest: Callable[[str], str] | None = None,
        provenance: Mapping[str, str] | None = None,
    ) -> TrialLog:
        path = Path(path)
        log = cls(path=path, space=space, digest=digest, provenance=dict(provenance or {}))
        if path.is_file() and path.stat().st_size > 0:
            table = pd.read_csv(path, keep_default_na=False, na_values=[""])
            missing = [name for name in space.names if name not in table.columns]
            if missing:
                raise ValueError(
                    f"{path}: the recorded trials lack the searched parameter(s) "
                    f"{', '.join(missing)}; move the file away to start a new calibration"
                )
            for row in table.to_dict(orient="records"):
                ours = digest is None or row.get("scene_digest") == digest(str(row["fidelity"]))
                (log.rows if ours else log.foreign).append(row)
        return log

    def _key(self, fidelity: str, values: Mapping[str, float]) -> tuple:
        return (fidelity, *(_rounded(values[name]) for name in self.space.names))

    def rows_of(self, fidelity: str, values: Mapping[str, float], stage: str | None = None) -> list[dict]:
        """The recorded trials of this set at this fidelity, in order (of one stage, or of any)."""
        key = self._key(fidelity, values)
        return [
            row
            for row in self.rows
            if (stage is None or row["stage"] == stage) and self._key(row["fidelity"], row) == key
        ]

    def find(self, fidelity: str, values: Mapping[str, float]) -> dict | None:
        """The first recorded trial of this set at this fidelity (whatever stage ran it), if any."""
        return next(iter(self.rows_of(fidelity, values)), None)

    def record(
        self, stage: str, fidelity: str, values: Mapping[str, float], result: TrialResult, goal: Goal
    ) -> dict:
        residuals = goal.residuals(result)
        row = {
            "trial": len(self.rows) + len(self.foreign) + 1,
            "stage": stage,
            "fidelity": fidelity,
            **values,
            "status": "failed" if result.failure else "ok",
            "failure": result.failure,
            "cohesion_kpa": result.cohesion / 1e3,
            "friction_angle_deg": result.friction_angle_deg,
            "cohesion_error_relative": (result.cohesion - goal.cohesion) / goal.cohesion,
            "friction_angle_error_deg": result.friction_angle_deg - goal.friction_angle_deg,
            "cohesion_standard_error_kpa": result.cohesion_standard_error / 1e3,
            "friction_angle_standard_error_deg": result.friction_angle_standard_error_deg,
            "objective": float(np.sum(residuals**2)),
            "within_goal": bool(not result.failure and np.all(np.abs(residuals) <= 1.0)),
            "resolved": goal.resolves(result),
            "dem_runs": result.dem_runs,
            "cpu_time_s": result.cpu_time_s,
            "peak_stresses_kpa": ";".join(f"{tau / 1e3:.4f}" for tau in result.peak_stresses),
            "normal_stresses_kpa": ";".join(f"{sigma / 1e3:.6g}" for sigma in result.normal_stresses),
            "packing_seeds": ";".join(str(int(seed)) for seed in result.packing_seeds),
        }
        if self.digest is not None:
            row.update(scene_digest=self.digest(fidelity), **self.provenance)
        self.rows.append(row)
        self.write(self.path)
        return row

    def table(self) -> pd.DataFrame:
        """Every trial of the file, this configuration's and the others', in trial order."""
        columns = ["trial", "stage", "fidelity", *self.space.names, *TRIAL_COLUMNS[3:]]
        rows = sorted([*self.foreign, *self.rows], key=lambda row: int(row["trial"]))
        if self.digest is not None or any("scene_digest" in row for row in rows):
            columns += list(PROVENANCE_COLUMNS)
        return pd.DataFrame(rows, columns=columns)

    def own_table(self) -> pd.DataFrame:
        """The trials of this configuration only (what the search used)."""
        table = self.table()
        return table[table["trial"].isin([row["trial"] for row in self.rows])]

    def write(self, path: Path | str) -> None:
        with atomic_output(path) as temporary:
            self.table().to_csv(temporary, index=False)


@dataclass
class RunTable:
    """Every direct-shear run a trial has finished, by the digest of its scene (its template's
    parameters with its packing's, paths and labels left out; ``run_digest``) with the peak the
    trial read from it: kept on disk after each run (atomically), beside the trial table, so a
    trial or a resolve step cut short by the end of a machine's life resumes on the next one run
    by run, not from its start (issue 29, point 4). A run whose digest is in the table is not run
    again; its peak is read from the table."""

    path: Path
    provenance: Mapping[str, str] = field(default_factory=dict)
    rows: dict[str, dict] = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @classmethod
    def open(cls, path: Path | str, provenance: Mapping[str, str] | None = None) -> RunTable:
        table = cls(path=Path(path), provenance=dict(provenance or {}))
        if table.path.is_file() and table.path.stat().st_size > 0:
            for row in pd.read_csv(table.path, keep_default_na=False, na_values=[""]).to_dict("records"):
                table.rows[str(row["run_digest"])] = row
        return table

    def peak(self, digest: str) -> float | None:
        """The recorded peak of the run of this digest, Pa, if any."""
        with self.lock:
            row = self.rows.get(digest)
        return None if row is None else 1e3 * float(row["peak_stress_kpa"])

    def record(self, digest: str, row: Mapping[str, Any]) -> None:
        with self.lock:
            self.rows[digest] = {"run_digest": digest, **row, **self.provenance}
            table = pd.DataFrame(list(self.rows.values()))
            with atomic_output(self.path) as temporary:
                table.to_csv(temporary, index=False)


def open_trial_table(config: Mapping[str, Any], path: Path | str, provenance=None) -> TrialLog:
    """The trial table at ``path`` as this config's search sees it: only the rows of its
    :func:`trial_scene_digest` take part (``rows``), the others are kept (``foreign``)."""
    space = SearchSpace.from_config(config)
    return TrialLog.open(
        path, space, lambda fidelity: trial_scene_digest(config, space, fidelity), provenance
    )


def trial_result(row: Mapping[str, Any]) -> TrialResult:
    """The result of a recorded trial (a row of the trial table)."""
    failure = row["failure"] if isinstance(row["failure"], str) else ""
    peaks = tuple(1e3 * float(p) for p in str(row["peak_stresses_kpa"]).split(";") if p not in ("", "nan"))
    stresses = tuple(1e3 * float(p) for p in _listed(row.get("normal_stresses_kpa")))
    seeds = tuple(int(float(p)) for p in _listed(row.get("packing_seeds")))
    # (a table written before the standard errors were recorded lacks them)
    return TrialResult(
        cohesion=1e3 * float(row["cohesion_kpa"]),
        friction_angle_deg=float(row["friction_angle_deg"]),
        cohesion_standard_error=1e3 * float(row.get("cohesion_standard_error_kpa", math.nan)),
        friction_angle_standard_error_deg=float(row.get("friction_angle_standard_error_deg", math.nan)),
        peak_stresses=peaks,
        dem_runs=int(row["dem_runs"]),
        cpu_time_s=float(row["cpu_time_s"]),
        failure=failure,
        normal_stresses=stresses,
        packing_seeds=seeds,
    )


def _listed(cell) -> list[str]:
    """The items of a ';'-joined cell of the trial table (none for an empty or missing one)."""
    if cell is None or (isinstance(cell, float) and math.isnan(cell)):
        return []
    return [item for item in str(cell).split(";") if item not in ("", "nan")]


def run_layout(result: TrialResult) -> list[tuple[float, int]] | None:
    """(normal stress Pa, packing seed) of every peak a trial's fit rests on, in its order;
    ``None`` where the trial does not record them (a table written before 2026-12-24, or an
    evaluation that does not say)."""
    runs = len(result.peak_stresses)
    if runs and len(result.normal_stresses) == runs and len(result.packing_seeds) == runs:
        return list(zip(result.normal_stresses, result.packing_seeds, strict=True))
    return None


# evaluate(fidelity, values) -> the trial's result; the resolve stage also passes
# extra_packings=k (the set on k packings beyond its own, their peaks pooled)
Evaluate = Callable[..., TrialResult]


@dataclass(frozen=True)
class CalibrationPlan:
    explore_fidelity: str
    confirm_fidelity: str
    explore_trials: int
    confirm_candidates: int
    confirm_trials: int  # trials at the confirm fidelity, candidates included
    finite_difference_step: float  # in the unit cube of the bounds
    resolve_runs: int = 0  # DEM runs the resolve stage may add to the best confirmed set
    search: str = "trust_region"  # or "gaussian_process" (SEARCHES)

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> CalibrationPlan:
        settings = config["calibrate"]
        return cls(
            search=settings.get("search", "trust_region"),
            explore_fidelity=settings["explore_fidelity"],
            confirm_fidelity=settings["confirm_fidelity"] or config["fidelity"],
            explore_trials=int(settings["explore_trials"]),
            confirm_candidates=int(settings["confirm_candidates"]),
            confirm_trials=int(settings["confirm_trials"]),
            finite_difference_step=float(settings["finite_difference_step"]),
            resolve_runs=int(settings.get("resolve_runs") or 0),
        )


def _search(
    space: SearchSpace,
    goal: Goal,
    log: TrialLog,
    evaluate: Evaluate,
    stage: str,
    fidelity: str,
    start: np.ndarray,
    budget: int,
    step: float,
    progress,
    jacobian: np.ndarray | None = None,
) -> None:
    """Least squares from ``start`` until it converges or ``budget`` new trials of ``stage`` ran
    (recorded trials are read back, not rerun, and count against the budget).  Without
    ``jacobian`` it is estimated by finite differences (n trials per iteration); with one (the
    explore stage's, in the unit cube) each iteration costs one trial."""
    counted = {"trials": sum(row["stage"] == stage for row in log.rows if row["fidelity"] == fidelity)}

    def residuals(unit: np.ndarray) -> np.ndarray:
        values = space.values(unit)
        row = log.find(fidelity, values)
        if row is None:
            if counted["trials"] >= budget:
                raise BudgetExhausted
            result = evaluate(fidelity, values)
            row = log.record(stage, fidelity, values, result, goal)
            counted["trials"] += 1
            progress(row)
        else:
            result = trial_result(row)
        return goal.residuals(result)

    if budget <= 0:
        return
    try:
        least_squares(
            residuals,
            np.clip(start, 0.0, 1.0),
            jac=(lambda unit: jacobian)
            if jacobian is not None
            else (lambda unit: forward_differences(residuals, unit, step)),
            bounds=(0.0, 1.0),
            method="trf",
            x_scale=1.0,
            max_nfev=10 * budget,
        )
    except BudgetExhausted:
        pass


def _set_of(space: SearchSpace, row: Mapping[str, Any]) -> tuple[float, ...]:
    """A trial's searched values, as a key."""
    return tuple(float(row[name]) for name in space.names)


def _resolved_sets(log: TrialLog, space: SearchSpace, fidelity: str) -> list[tuple[dict, dict]]:
    """(its own trial, its latest clean resolve step) of every set at ``fidelity`` that has one."""
    pairs, seen = [], set()
    for row in log.rows:
        if row["fidelity"] != fidelity or row["stage"] == "resolve" or row["status"] != "ok":
            continue
        key = _set_of(space, row)
        if key in seen:
            continue
        seen.add(key)
        values = dict(zip(space.names, key, strict=True))
        steps = [step for step in log.rows_of(fidelity, values, stage="resolve") if step["status"] == "ok"]
        if steps:
            pairs.append((row, steps[-1]))
    return pairs


def packing_shift(log: TrialLog, space: SearchSpace, goal: Goal, fidelity: str) -> np.ndarray:
    """The residuals' shift from the packings every trial shares to the ensemble over packings,
    as the resolve steps measured it: per resolved set, the fit on its new packings alone less
    its own trial's (the fits are linear in the peaks and every packing runs the same stresses,
    so the new packings' fit is the pooled one with the own one taken out:
    ``(N r_pooled - n r_own) / (N - n)``), averaged over the sets; zeros where no set has been
    resolved.  Some 70 % of a run's scatter is its packing's own offset, which every trial
    shares (docs/calibration.md): the trials' differences are precise, their level is not.

    Where the set's trial and step record their runs' stresses and seeds (:func:`run_layout`;
    a step then adds runs at some stresses more than at others), the new packings' line is
    fitted to their runs alone; a step whose new runs do not span two stresses measures no
    shift yet."""
    shifts = []
    for own, step in _resolved_sets(log, space, fidelity):
        if run_layout(trial_result(own)) is not None and run_layout(trial_result(step)) is not None:
            new_packings = _new_packings_residuals(goal, trial_result(own), trial_result(step))
            if new_packings is not None:
                shifts.append(new_packings - goal.residuals(trial_result(own)))
            continue
        own_runs, all_runs = fitted_runs(trial_result(own)), fitted_runs(trial_result(step))
        if all_runs <= own_runs:
            continue
        own_residuals, pooled = goal.residuals(trial_result(own)), goal.residuals(trial_result(step))
        new_packings = (all_runs * pooled - own_runs * own_residuals) / (all_runs - own_runs)
        shifts.append(new_packings - own_residuals)
    return np.mean(shifts, axis=0) if shifts else np.zeros(2)


def _new_packings_residuals(goal: Goal, own: TrialResult, step: TrialResult) -> np.ndarray | None:
    """The residuals of the line through a resolve step's runs on packings its set's own trial
    did not shear (``None`` if those runs span fewer than two stresses)."""
    shared = {(round(sigma), seed) for sigma, seed in run_layout(own)}
    new = [
        (sigma, peak)
        for (sigma, seed), peak in zip(run_layout(step), step.peak_stresses, strict=True)
        if (round(sigma), seed) not in shared
    ]
    if len({round(sigma) for sigma, _ in new}) < 2:
        return None
    fit = fit_mohr_coulomb([sigma for sigma, _ in new], [peak for _, peak in new])
    return goal.residuals(TrialResult(cohesion=fit.cohesion, friction_angle_deg=fit.friction_angle_deg))


def _observations(
    log: TrialLog, space: SearchSpace, goal: Goal, fidelity: str
) -> tuple[Observations | None, np.ndarray, np.ndarray]:
    """The clean trials at ``fidelity`` as a Gaussian process's observations (``None`` if there
    are none), the unit points of all its trials and of those that failed.  A resolve step's row
    is left out: it pools packings beyond the ones every trial shares, so it lacks their shared
    offsets (some 70 % of a run's scatter, docs/calibration.md) and would sit at its trial's
    point with another residual; what it measured enters as :func:`packing_shift`, added to
    every trial's residuals, so that the model is of the ensemble's residuals."""
    rows = [row for row in log.rows if row["fidelity"] == fidelity and row["stage"] != "resolve"]
    dimension = len(space.names)
    tried = np.array([space.unit(row) for row in rows]).reshape(-1, dimension)
    clean = np.array([row["status"] == "ok" for row in rows], dtype=bool)
    failed = tried[~clean]
    if not clean.any():
        return None, tried, failed
    results = [trial_result(row) for row, ok in zip(rows, clean, strict=True) if ok]
    shift = packing_shift(log, space, goal, fidelity)
    observations = Observations.of(
        tried[clean],
        [goal.residuals(result) + shift for result in results],
        [goal.residual_errors(result) for result in results],
    )
    return observations, tried, failed


def residual_model(log: TrialLog, space: SearchSpace, goal: Goal, fidelity: str, prior=None):
    """The Gaussian-process model of the residuals over the unit cube from the clean trials at
    ``fidelity`` (``prior``: the mean of a cheaper fidelity's model), or ``None`` without any."""
    observations, _, _ = _observations(log, space, goal, fidelity)
    return None if observations is None else ResidualModel(observations, prior)


def _gaussian_process_search(
    space: SearchSpace,
    goal: Goal,
    log: TrialLog,
    evaluate: Evaluate,
    stage: str,
    fidelity: str,
    start: np.ndarray,
    budget: int,
    progress,
    prior=None,
    resolve_budget: int = 0,
) -> None:
    """Trials chosen by a Gaussian-process model of the residuals (:mod:`dpnc.gp_search`) until
    ``budget`` trials of ``stage`` ran at ``fidelity`` or the model gives one of its trials a
    probability of GP_STOP_PROBABILITY or more of being within the goal (the stopping rule;
    whether the ensemble over packings is, is the resolve stage's to show).  Without ``prior``
    the first 2 d + 1 trials are ``start`` and a Sobol design; with one (a cheaper fidelity's
    model) the first is ``start`` and every later one is chosen by the model of how this
    fidelity departs from the cheaper.  Every clean trial at ``fidelity`` in the table informs
    the model, whichever stage or machine ran it, so the search resumes from the table.  A set
    that has had its resolution (:func:`_excluded_sets`, with ``resolve_budget``) does not stop
    the search."""
    dimension = len(space.names)
    design = initial_design(dimension, 1 if prior is not None else 2 * dimension + 1, start)
    ran = sum(row["stage"] == stage and row["fidelity"] == fidelity for row in log.rows)
    while ran < budget:
        observations, tried, failed = _observations(log, space, goal, fidelity)
        untried = [point for point in design if log.find(fidelity, space.values(point)) is None]
        if untried and (observations is None or observations.count < len(design)):
            point = untried[0]
        elif observations is None:
            return  # every design point failed: nothing to model
        else:
            model = ResidualModel(observations, prior)
            mean, deviation = model.predict(observations.points)
            excluded = [
                space.unit(dict(zip(space.names, key, strict=True)))
                for key in _excluded_sets(log, space, goal, fidelity, resolve_budget)
            ]
            open_sets = np.array(
                [
                    not any(np.allclose(point, other, atol=1e-9) for other in excluded)
                    for point in observations.points
                ]
            )
            probability = within_tolerance_probability(mean, deviation)
            if open_sets.any() and probability[open_sets].max() >= GP_STOP_PROBABILITY:
                return
            point, _ = propose(model, tried, failed, dimension)
        values = space.values(point)
        if log.find(fidelity, values) is not None:
            return  # the model asks for a trial it has: it has nothing more to learn here
        progress(log.record(stage, fidelity, values, evaluate(fidelity, values), goal))
        ran += 1


def forward_differences(residuals, unit: np.ndarray, step: float) -> np.ndarray:
    """Jacobian by forward differences with an absolute ``step`` in the unit cube, taken
    backward where a forward step would leave it.  (scipy's own steps are relative to the
    point, so near a zero bound they shrink below the packing scatter.)"""
    unit = np.asarray(unit, dtype=float)
    base = residuals(unit)
    columns = []
    for index in range(unit.size):
        shift = step if unit[index] + step <= 1.0 else -step
        moved = unit.copy()
        moved[index] += shift
        columns.append((residuals(moved) - base) / shift)
    return np.column_stack(columns)


def _clean_trials(log: TrialLog, stage: str) -> list[dict]:
    return [row for row in log.rows if row["stage"] == stage and row["status"] == "ok"]


def affine_jacobian(log: TrialLog, space: SearchSpace, goal: Goal, stage: str) -> np.ndarray | None:
    """d(residuals)/d(unit parameters) of an affine model fitted to the clean trials of
    ``stage`` (the explore stage's finite differences, and its steps); ``None`` with too few."""
    rows = _clean_trials(log, stage)
    if len(rows) < len(space.names) + 1:
        return None
    units = np.array([space.unit(row) for row in rows])
    residuals = np.array([goal.residuals(trial_result(row)) for row in rows])
    design = np.hstack([np.ones((len(rows), 1)), units])
    coefficients, *_ = np.linalg.lstsq(design, residuals, rcond=None)
    return coefficients[1:].T


def best_trials(log: TrialLog, stage: str, count: int) -> list[dict]:
    return sorted(_clean_trials(log, stage), key=lambda row: row["objective"])[:count]


def run_calibration(
    config: Mapping[str, Any], evaluate: Evaluate, log: TrialLog, progress=lambda row: None
) -> dict:
    """Explore, confirm and refine (see the module docstring); return the best confirmed trial's
    row (``None`` if no confirm trial ran cleanly)."""
    space, goal, plan = (
        SearchSpace.from_config(config),
        Goal.from_config(config),
        CalibrationPlan.from_config(config),
    )
    start = space.unit({name: config["dem_soil"][name] for name in space.names})
    stages = _gaussian_process_calibration if plan.search == "gaussian_process" else _trust_region_calibration
    best = stages(space, goal, plan, log, evaluate, start, progress)
    if plan.resolve_runs <= 0 or best is None:
        return best
    stresses_kpa = calibration_normal_stresses_kpa(config)

    def resolve(confirmed: dict, one_step: bool) -> dict:
        return _resolve(
            space, goal, log, evaluate, confirmed, plan.resolve_runs, stresses_kpa, progress, one_step
        )

    if plan.search != "gaussian_process":
        # the trust-region search resolves its best set, whatever the verdict
        return resolve(best, one_step=False) if goal.may_meet(trial_result(best)) else best
    # With the Gaussian process, the resolve stage goes one step at a time, each on the set best
    # for the ensemble given every step so far: the offset a step measures between the shared
    # packings and new ones (packing_shift) re-ranks every trial, so the set resolved on is the
    # one the evidence favours, and a resumed calibration replays its path from the table. Only
    # a set that may be within the goal is worth its resolution (hundreds of runs at the study's
    # fidelity); a set that its steps put outside the goal, or whose verdict would not stand
    # within the budget, is left (_excluded_sets) and the search goes on from the offset, within
    # the confirm stage's budget.
    step, halted = None, {}  # the set -> its latest step, of sets no step more can be added to
    while best is not None:
        if _set_of(space, best) in halted:
            return halted[_set_of(space, best)]
        values = {name: float(best[name]) for name in space.names}
        begun = bool(log.rows_of(best["fidelity"], values, stage="resolve"))
        if not begun and not goal.may_meet(
            trial_result(best), packing_shift(log, space, goal, best["fidelity"])
        ):
            return best  # two standard errors put the best set outside the goal: no set is worth it
        recorded = len(log.rows)
        step = resolve(best, one_step=True)
        result = trial_result(step)
        if goal.resolves(result) and goal.may_meet(result):
            return step  # resolved within the goal
        if len(log.rows) == recorded:
            halted[_set_of(space, best)] = step  # no step more: budget spent, a failed step, ...
        best = stages(space, goal, plan, log, evaluate, start, progress)
    return step


def explore(
    space: SearchSpace,
    goal: Goal,
    plan: CalibrationPlan,
    log: TrialLog,
    evaluate: Evaluate,
    start: np.ndarray,
    progress=lambda row: None,
) -> None:
    """The explore stage of ``plan.search`` at the explore fidelity, from ``start``, for at most
    ``plan.explore_trials`` trials."""
    if plan.search == "gaussian_process":
        _gaussian_process_search(
            space, goal, log, evaluate, "explore", plan.explore_fidelity, start, plan.explore_trials, progress
        )
    else:
        _search(
            space,
            goal,
            log,
            evaluate,
            "explore",
            plan.explore_fidelity,
            start,
            plan.explore_trials,
            plan.finite_difference_step,
            progress,
        )


def _excluded_sets(
    log: TrialLog, space: SearchSpace, goal: Goal, fidelity: str, resolve_budget: int
) -> set[tuple[float, ...]]:
    """The sets at ``fidelity`` that have had their resolution: their resolve steps put them
    outside the goal, or (recorded with their runs' layout) their open verdict would not stand
    within ``resolve_budget`` runs were the estimates to stay (:func:`projected_resolve_runs`)."""
    excluded = set()
    for own, step in _resolved_sets(log, space, fidelity):
        result = trial_result(step)
        if not goal.may_meet(result):
            excluded.add(_set_of(space, own))
        elif (
            not goal.resolves(result)
            and run_layout(result) is not None
            and _beyond_the_budget(goal, trial_result(own), result, resolve_budget)
        ):
            excluded.add(_set_of(space, own))
    return excluded


def _best_for_the_ensemble(
    log: TrialLog,
    space: SearchSpace,
    goal: Goal,
    fidelity: str,
    stages: Sequence[str],
    resolve_budget: int = 0,
) -> dict | None:
    """The clean trial of ``stages`` at ``fidelity`` whose residuals, shifted from the shared
    packings to the ensemble (:func:`packing_shift`), are least, leaving out every set that has
    had its resolution (:func:`_excluded_sets`); ``None`` if none is left."""
    shift = packing_shift(log, space, goal, fidelity)
    ruled_out = _excluded_sets(log, space, goal, fidelity, resolve_budget)
    rows = [
        row
        for row in log.rows
        if row["stage"] in stages
        and row["fidelity"] == fidelity
        and row["status"] == "ok"
        and _set_of(space, row) not in ruled_out
    ]
    return min(
        rows, key=lambda row: float(np.sum((goal.residuals(trial_result(row)) + shift) ** 2)), default=None
    )


def _trust_region_calibration(
    space: SearchSpace,
    goal: Goal,
    plan: CalibrationPlan,
    log: TrialLog,
    evaluate: Evaluate,
    start: np.ndarray,
    progress,
) -> dict | None:
    """Explore, confirm and refine with the trust-region search (the module docstring); returns
    the best clean confirm or refine trial, ``None`` if none ran."""
    explore(space, goal, plan, log, evaluate, start, progress)
    candidates = best_trials(log, "explore", plan.confirm_candidates)
    if not candidates:
        candidates = [space.values(start)]
    for candidate in candidates:
        values = {name: float(candidate[name]) for name in space.names}
        if log.find(plan.confirm_fidelity, values) is None:
            progress(
                log.record(
                    "confirm", plan.confirm_fidelity, values, evaluate(plan.confirm_fidelity, values), goal
                )
            )
    confirmed = best_trials(log, "confirm", 1)
    if confirmed and plan.confirm_trials > len(candidates):
        # the fidelities differ mostly by an offset: refine at the confirm fidelity with the
        # sensitivities learnt while exploring, one trial per step
        _search(
            space,
            goal,
            log,
            evaluate,
            "refine",
            plan.confirm_fidelity,
            space.unit(confirmed[0]),
            plan.confirm_trials - len(candidates),
            plan.finite_difference_step,
            progress,
            jacobian=affine_jacobian(log, space, goal, "explore"),
        )
    return _best_for_the_ensemble(
        log, space, goal, plan.confirm_fidelity, ("confirm", "refine"), plan.resolve_runs
    )


def _gaussian_process_calibration(
    space: SearchSpace,
    goal: Goal,
    plan: CalibrationPlan,
    log: TrialLog,
    evaluate: Evaluate,
    start: np.ndarray,
    progress,
) -> dict | None:
    """Explore and confirm with the Gaussian-process search: the explore budget at the cheap
    fidelity, then the confirm budget at the study's from the most promising trial at the cheap
    fidelity (the explore stage's, or a probe's: a set recorded by hand),
    its model departing from the explore's (multi-fidelity; one search if the two fidelities
    are the same: the explore trials count then).  Returns the confirm fidelity's best clean
    trial, ``None`` if none ran."""
    explore(space, goal, plan, log, evaluate, start, progress)
    # the model of every clean trial at the explore fidelity, the explore stage's and any
    # probe's (benchmarks/calibration_sensitivity.py --record); the confirm stage starts from
    # the most promising of them
    observations, _, _ = _observations(log, space, goal, plan.explore_fidelity)
    prior = None
    confirm_start = start
    if observations is not None:
        explore_model = ResidualModel(observations)
        confirm_start = observations.points[most_promising(explore_model, observations.points)]
        if plan.confirm_fidelity != plan.explore_fidelity:
            prior = lambda units: explore_model.predict(units)[0]  # noqa: E731
    _gaussian_process_search(
        space,
        goal,
        log,
        evaluate,
        "confirm",
        plan.confirm_fidelity,
        confirm_start,
        plan.confirm_trials,
        progress,
        prior=prior,
        resolve_budget=plan.resolve_runs,
    )
    return _best_for_the_ensemble(
        log, space, goal, plan.confirm_fidelity, ("explore", "confirm"), plan.resolve_runs
    )


def _resolve(
    space: SearchSpace,
    goal: Goal,
    log: TrialLog,
    evaluate: Evaluate,
    confirmed: dict,
    budget_runs: int,
    normal_stresses_kpa: Sequence[float],
    progress,
    one_step: bool = False,
) -> dict:
    """The resolve stage: the ``confirmed`` set on more packings (``evaluate(fidelity, values,
    extra_packings=k)`` pools the peaks of its runs on k packings beyond its own), each step
    adding what its latest standard errors say it still needs, but at most doubling the runs it
    rests on, until its verdict stands at two standard errors (:meth:`Goal.resolves`: within
    the goal or outside it) or ``budget_runs`` more runs would be exceeded.  A step runs only
    its new packings, so the doubling costs no run; it lets a set that only looked within the goal on its own
    packings show that it is not after some tens of runs, not the hundreds a verdict within the
    goal needs.  Returns its latest clean row (the confirmed one if none ran cleanly; a failed
    step ends the stage).  Recorded steps are read back, so it resumes.

    A set whose trial records its runs' stresses and seeds (:func:`run_layout`) adds at each
    stress the runs :func:`resolve_step_runs` chooses, and with ``one_step`` it returns after
    one new step (the Gaussian-process search chooses the set anew after each); one recorded
    without them, a packing at every stress at a time, to its verdict."""
    values = {name: float(confirmed[name]) for name in space.names}
    latest = clean = confirmed
    for row in log.rows_of(confirmed["fidelity"], values, stage="resolve"):
        latest = row
        clean = row if row["status"] == "ok" else clean
    if run_layout(trial_result(confirmed)) is not None:
        return _resolve_by_design(
            goal,
            log,
            evaluate,
            confirmed,
            values,
            latest,
            clean,
            budget_runs,
            normal_stresses_kpa,
            progress,
            one_step,
        )
    runs_per_packing = len(normal_stresses_kpa)
    own_runs = fitted_runs(trial_result(confirmed))
    asked = 0  # the packings of the latest step: a step asking no more cannot change the verdict
    while latest["status"] == "ok":
        clean = latest
        result = trial_result(latest)
        if goal.resolves(result) or not goal.may_meet(result):
            break  # the verdict stands: resolved, or outside the goal at two standard errors
        # not resolved, so at least one packing more: without standard errors, on the goal's
        # edge (inf), or on the verdict's very edge, where the runs needed come out as those it has
        needed, least = goal.runs_to_resolve(result), fitted_runs(result) + runs_per_packing
        needed = max(needed, least) if math.isfinite(needed) else least
        missing = min(math.ceil(needed), 2 * fitted_runs(result)) - own_runs
        packings = min(math.ceil(missing / runs_per_packing), budget_runs // runs_per_packing)
        if own_runs + packings * runs_per_packing <= fitted_runs(result) or packings <= asked:
            break  # the budget is spent, or the packings it allows are those it has
        asked = packings
        latest = log.record(
            "resolve",
            confirmed["fidelity"],
            values,
            evaluate(confirmed["fidelity"], values, extra_packings=packings),
            goal,
        )
        progress(latest)
    return clean


def _resolve_by_design(
    goal: Goal,
    log: TrialLog,
    evaluate: Evaluate,
    confirmed: dict,
    values: dict,
    latest: dict,
    clean: dict,
    budget_runs: int,
    normal_stresses_kpa: Sequence[float],
    progress,
    one_step: bool = False,
) -> dict:
    """:func:`_resolve` for a set whose runs' stresses and seeds are recorded: each step asks,
    per stress, the packings beyond the set's own that the steps before it added and those
    :func:`resolve_step_runs` adds, at most as many runs as the set rests on and within
    ``budget_runs`` added in all (``latest``: its latest step, ``clean``: its latest clean one)."""
    own = Counter(
        _stress_index(sigma, normal_stresses_kpa) for sigma, _ in run_layout(trial_result(confirmed))
    )
    while latest["status"] == "ok":
        clean = latest
        result = trial_result(latest)
        if goal.resolves(result) or not goal.may_meet(result):
            break  # the verdict stands: resolved, or outside the goal at two standard errors
        layout = run_layout(result)
        if layout is None:
            break  # a step that does not say where its runs were cannot be extended
        now = Counter(_stress_index(sigma, normal_stresses_kpa) for sigma, _ in layout)
        extra = [now[index] - own[index] for index in range(len(normal_stresses_kpa))]
        most = min(fitted_runs(result), budget_runs - sum(extra))
        if most <= 0:
            break  # the budget is spent
        if latest is not confirmed and _beyond_the_budget(goal, trial_result(confirmed), result, budget_runs):
            # its verdict would not stand within the budget, were its estimates to stay (a set
            # near the goal's edge): after one step, which measured the packings' offset, the
            # search looks for a set nearer the goal's centre instead (_excluded_sets)
            break
        for sigma, count in resolve_step_runs(goal, result, most).items():
            extra[_stress_index(sigma, normal_stresses_kpa)] += count
        step = evaluate(confirmed["fidelity"], values, extra_packings=tuple(extra))
        latest = log.record("resolve", confirmed["fidelity"], values, step, goal)
        progress(latest)
        if one_step:
            break
    return latest if latest["status"] == "ok" else clean


def _stress_index(sigma_pa: float, normal_stresses_kpa: Sequence[float]) -> int:
    """The place of a recorded run's normal stress among the calibration's (the table keeps six
    digits)."""
    for index, sigma_kpa in enumerate(normal_stresses_kpa):
        if math.isclose(sigma_pa, 1e3 * float(sigma_kpa), rel_tol=1e-5):
            return index
    raise ValueError(
        f"a recorded run at {sigma_pa / 1e3:g} kPa is at none of calibrate.normal_stresses_kpa "
        f"({', '.join(f'{sigma:g}' for sigma in normal_stresses_kpa)} kPa)"
    )


def _line_variances(stresses_kpa: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The diagonal of (X^T X)^-1 for a line fitted through ``counts`` peaks at each of these
    stresses: the squared standard errors of its intercept and slope per unit variance of a peak."""
    runs, first, second = counts.sum(), counts @ stresses_kpa, counts @ stresses_kpa**2
    return np.array([second, runs]) / (runs * second - first**2)


def _design_of(layout: Sequence[tuple[float, int]]) -> tuple[np.ndarray, np.ndarray]:
    """The distinct stresses (Pa, ascending) of a trial's runs and the runs at each."""
    stresses, counts = np.unique(np.array([sigma for sigma, _ in layout]), return_counts=True)
    return stresses, counts


def resolve_step_runs(goal: Goal, result: TrialResult, most_runs: int) -> dict[float, int]:
    """The runs a resolve step adds at each normal stress (Pa) of ``result`` (a trial whose
    :func:`run_layout` is recorded), at most ``most_runs`` of them: one at the lowest and one at
    the highest stress, then, one run at a time, the stress whose run brings the verdict
    nearest to standing at two standard errors, until the standard errors the fit would then
    have put it there (:meth:`Goal.resolves`).

    The standard errors are projected from the set's own: the fit's peaks scatter alike at
    every stress (the line's least squares assume so), so a design's errors scale with the
    square roots of the diagonal of its (X^T X)^-1.  Within the goal every residual's margin
    (1 - |r|, in tolerances) must hold two of its errors, so the step shrinks the largest
    error-to-margin ratio; outside it, one residual's excess (|r| - 1) must, so the smallest.
    c is the line's intercept and rests on the lowest stress, phi on the two ends: a set on
    target takes about a third of the runs of adding every stress alike
    (``benchmarks/calibration_table.py --report design``)."""
    layout = run_layout(result)
    if layout is None:
        raise ValueError("resolve_step_runs: the trial does not record its runs' stresses and seeds")
    stresses, counts = _design_of(layout)
    added = _added_runs(goal, result, stresses / 1e3, counts, most_runs)
    return {float(sigma): int(count) for sigma, count in zip(stresses, added, strict=True)}


def _added_runs(
    goal: Goal, result: TrialResult, levels_kpa: np.ndarray, counts: np.ndarray, most_runs: int
) -> np.ndarray:
    """:func:`resolve_step_runs` for a result whose standard errors are those of ``counts`` runs
    at each of ``levels_kpa``: the runs to add at each."""
    residuals, errors = np.abs(goal.residuals(result)), goal.residual_errors(result)
    own = _line_variances(levels_kpa, counts)
    outside = residuals > 1.0

    def ratio(added: np.ndarray) -> float:
        projected = errors * np.sqrt(_line_variances(levels_kpa, counts + added) / own)
        if outside.any():
            return float(np.min(projected[outside] / (residuals[outside] - 1.0)))
        return float(np.max(projected / np.maximum(1.0 - residuals, 1e-9)))

    added = np.zeros(len(levels_kpa), dtype=int)
    for end in (0, len(levels_kpa) - 1)[: max(0, min(2, most_runs))]:
        added[end] += 1
    # without standard errors (nan) the ratio is never below a half: the ends only
    one_more = np.eye(len(levels_kpa), dtype=int)
    while added.sum() < most_runs and np.isfinite(ratio(added)) and ratio(added) > 0.5:
        added[int(np.argmin([ratio(added + one) for one in one_more]))] += 1
    return added


def projected_resolve_design(goal: Goal, result: TrialResult, budget_runs: float) -> dict[float, int] | None:
    """The runs at each normal stress (Pa) that ``result`` (a trial whose :func:`run_layout` is
    recorded) would rest on once its verdict stands at two standard errors, were its estimates
    to stay: its resolve steps replayed with :func:`resolve_step_runs` on the standard errors
    projected from its own; ``None`` if the steps would add more than ``budget_runs``."""
    layout = run_layout(result)
    if layout is None:
        raise ValueError("projected_resolve_design: the trial does not record its runs' stresses and seeds")
    stresses, own_counts = _design_of(layout)
    levels = stresses / 1e3
    own = _line_variances(levels, own_counts)
    counts = own_counts.copy()
    while True:
        scale = np.sqrt(_line_variances(levels, counts) / own)
        projected = replace(
            result,
            cohesion_standard_error=result.cohesion_standard_error * scale[0],
            friction_angle_standard_error_deg=result.friction_angle_standard_error_deg * scale[1],
        )
        if goal.resolves(projected):
            return {float(sigma): int(count) for sigma, count in zip(stresses, counts, strict=True)}
        added = int(counts.sum() - own_counts.sum())
        if added >= budget_runs or not np.all(np.isfinite(goal.residual_errors(projected))):
            return None
        counts = counts + _added_runs(
            goal, projected, levels, counts, int(min(counts.sum(), budget_runs - added))
        )


def projected_resolve_runs(goal: Goal, result: TrialResult, budget_runs: float) -> float:
    """The runs the resolve steps would add to ``result`` before its verdict stands at two
    standard errors, were its estimates to stay (:func:`projected_resolve_design`; 0 if it
    stands already; inf if the steps would pass ``budget_runs``)."""
    design = projected_resolve_design(goal, result, budget_runs)
    return math.inf if design is None else float(sum(design.values()) - fitted_runs(result))


def _beyond_the_budget(goal: Goal, own: TrialResult, step: TrialResult, budget_runs: int) -> bool:
    """Whether a set's open verdict, at its latest resolve ``step``, would not stand within the
    ``budget_runs`` its steps may add beyond its ``own`` trial's runs, were the estimates to
    stay (:func:`projected_resolve_runs`)."""
    spent = fitted_runs(step) - fitted_runs(own)
    return math.isinf(projected_resolve_runs(goal, step, budget_runs - spent))


def calibrated_config(config: Mapping[str, Any], values: Mapping[str, float]) -> dict:
    """A copy of ``config`` with ``dem_soil`` updated by ``values``; validated, so a set outside
    the schema's ranges is refused by name."""
    updated = copy.deepcopy(dict(config))
    updated["dem_soil"] = {**config["dem_soil"], **{name: float(value) for name, value in values.items()}}
    validate_config(updated)
    return updated


def trial_config(config: Mapping[str, Any], values: Mapping[str, float]) -> dict:
    """The config a trial of ``values`` runs: :func:`calibrated_config`, its packings
    consolidated with ``config``'s consolidation friction whatever contact friction the trial
    searches, so that every trial shears the same packings (and the calibrated set keeps that
    friction: :func:`write_calibrated_set`)."""
    updated = calibrated_config(config, values)
    updated["dem_soil"]["consolidation_contact_friction"] = consolidation_friction(config)
    return updated


def _children_cpu_time() -> float:
    """s of CPU used so far by this process's finished child processes (the DEM scenes)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


class DirectShearTrials:
    """Evaluate a parameter set with real DEM runs: the direct-shear scene at every normal stress
    on every packing seed, ``workers`` runs at a time, peaks fitted with a Mohr-Coulomb line.

    ``extra_packings`` adds that many seeds after the largest configured one, at every stress or
    (one count per stress) at each its own (the resolve stage, :func:`trial_runs`).  A run whose
    curve is already in the set's folder, from the same rendered scene, is read back rather than
    run again (an interrupted trial, or a resolve step pooling the runs
    before it); ``dem_runs`` counts the runs that ran.

    Every trial shears the same packings (common random numbers, issue 29 points 1 and 2): the
    packing of each normal stress, seed and fidelity is consolidated once, with the config's
    consolidation friction (:func:`trial_config`), into ``workdir/packings/`` and loaded by
    every run that shears it; a trial's CPU time includes the packings it prepared.

    ``progress`` (a callable taking one line of text) hears of a trial as it starts (its runs,
    how many the run table already holds) and of every run that finishes, with its peak: a
    quasi_static trial takes some 20 minutes and a resolve step hours."""

    def __init__(
        self,
        config: Mapping[str, Any],
        workdir: Path | str,
        workers: int = 1,
        timeout_s: float = 3600.0,
        run_table: RunTable | None = None,
        progress: Callable[[str], None] = lambda line: None,
    ):
        self.config = config
        self.workdir = Path(workdir)
        self.run_table = run_table
        self.progress = progress
        self.workers = max(1, int(workers))
        self.timeout_s = timeout_s
        self._packing_locks: dict[str, threading.Lock] = {}
        self._locks_lock = threading.Lock()

    @staticmethod
    def packing_digest(parameters: Mapping[str, Any]) -> str:
        """12 hex digits of what a packing of these template parameters is made of."""
        return json_digest({key: value for key, value in parameters.items() if key not in PACKING_LABELS})

    def run_digest(self, config: Mapping[str, Any], normal_stress_kpa: float, preset, seed: int) -> str:
        """12 hex digits of a trial's run (``config`` the trial's): its scene's parameters (the
        packing's path and the labels left out), its packing's digest and the peak window."""
        parameters = direct_shear_parameters(config, normal_stress_kpa, preset, seed, packing_state="packing")
        scene = {
            key: value
            for key, value in parameters.items()
            if key not in ("packing_state", "description", *LABEL_PARAMETERS)
        }
        return json_digest(
            {
                "scene": scene,
                "packing": self.packing_digest(
                    direct_shear_packing_parameters(config, normal_stress_kpa, preset, seed)
                ),
                "peak_window_mm": float(self.config["calibration"]["peak_window_mm"]),
            }
        )

    def packing(self, config: Mapping[str, Any], normal_stress_kpa: float, preset, seed: int) -> Path:
        """The consolidated packing at this normal stress, fidelity and seed (absolute path),
        prepared on first use; named by the digest of what it is made of, so a packing of other
        discs, box or micro-parameters is never loaded in its place."""
        from dpnc.runner import run_scene
        from dpnc.scenes import render_scene

        parameters = direct_shear_packing_parameters(config, normal_stress_kpa, preset, seed)
        digest = self.packing_digest(parameters)
        folder = (self.workdir / "packings").resolve()
        state = folder / f"{digest}.yade.gz"
        with self._locks_lock:
            lock = self._packing_locks.setdefault(digest, threading.Lock())
        with lock:
            if not state.is_file():
                folder.mkdir(parents=True, exist_ok=True)
                script = folder / f"{digest}.py"
                script.write_text(render_scene("direct_shear_packing.py.j2", parameters))
                run_scene(
                    script,
                    {"packing.yade.gz": state, "summary.json": folder / f"{digest}.json"},
                    folder / f"{digest}.log",
                    timeout_s=self.timeout_s,
                )
        return state

    def __call__(
        self, fidelity: str, values: Mapping[str, float], extra_packings: int | Sequence[int] = 0
    ) -> TrialResult:
        from dpnc.curves import peak_shear_stress, read_curve
        from dpnc.runner import NOT_A_RESULT, SceneFailed, run_scene
        from dpnc.scenes import render_scene

        config = trial_config(self.config, values)
        preset = SceneFidelity.from_preset(config, fidelity)
        runs = trial_runs(self.config, extra_packings)
        folder = self.workdir / f"trial_{fidelity}_{'_'.join(f'{v:.6g}' for v in values.values())}"
        folder.mkdir(parents=True, exist_ok=True)
        window = 1e-3 * float(self.config["calibration"]["peak_window_mm"])
        cpu_at_start = _children_cpu_time()
        started = []
        digests = {
            (sigma, seed): None if self.run_table is None else self.run_digest(config, sigma, preset, seed)
            for sigma, seed in runs
        }
        recorded = {
            case for case, digest in digests.items() if digest and self.run_table.peak(digest) is not None
        }
        described = ", ".join(f"{name} {value:.6g}" for name, value in values.items())
        self.progress(
            f"{fidelity} trial of {described}: {len(runs)} runs, {len(recorded)} of them in the run "
            f"table; {len(runs) - len(recorded)} to run or read, {self.workers} at a time (each "
            f"run's progress: {folder}/*.log)"
        )
        finished_lock = threading.Lock()
        finished = []

        def run(case):
            peak = run_or_read(case)
            if case not in recorded:
                with finished_lock:
                    finished.append(case)
                    count = len(finished)
                self.progress(
                    f"  run {count} of {len(runs) - len(recorded)} ({case[0]:g} kPa, seed {case[1]}): "
                    f"peak {peak / 1e3:.3f} kPa"
                )
            return peak

        def run_or_read(case):
            sigma, seed = case
            digest = digests[case]
            if case in recorded:  # run on this machine or another, and recorded
                return self.run_table.peak(digest)
            name = f"direct_shear_{sigma:g}kpa_seed{seed}"
            scene = folder / f"{name}.py"
            packing = self.packing(config, sigma, preset, seed)
            text = render_scene(
                "direct_shear.py.j2",
                direct_shear_parameters(config, sigma, preset, seed, packing_state=str(packing)),
            )
            curve, summary = folder / f"{name}.csv", folder / f"{name}.json"
            ran = not (
                curve.is_file() and summary.is_file() and scene.is_file() and scene.read_text() == text
            )
            if ran:
                started.append(name)
                scene.write_text(text)
                run_scene(
                    scene,
                    {"curve.csv": curve, "summary.json": summary},
                    folder / f"{name}.log",
                    timeout_s=self.timeout_s,
                )
            data = read_curve(curve)
            peak = peak_shear_stress(data.shear_displacement, data.shear_stress, window)[0]
            if self.run_table is not None:
                scene_summary = json.loads(summary.read_text())
                self.run_table.record(
                    digest,
                    {
                        "fidelity": fidelity,
                        **values,
                        "normal_stress_kpa": sigma,
                        "packing_seed": seed,
                        "peak_stress_kpa": peak / 1e3,
                        "wall_time_s": scene_summary.get("wall_time_s"),
                    },
                )
            return peak

        try:
            with ThreadPoolExecutor(max_workers=self.workers) as pool:
                peaks = list(pool.map(run, runs))
        except SceneFailed as failure:
            if failure.reason in NOT_A_RESULT:
                # a run stopped from outside (a cancelled job, a session's end) or a machine
                # without YADE says nothing of the set: recorded as a failed trial, it would be
                # a large residual the search steers away from. The calibration stops instead,
                # and resumes from the runs the run table holds.
                raise
            return TrialResult(
                dem_runs=len(started), failure=failure.reason, cpu_time_s=_children_cpu_time() - cpu_at_start
            )
        return TrialResult.of_runs(
            [(1e3 * sigma, seed) for sigma, seed in runs],
            peaks,
            dem_runs=len(started),
            cpu_time_s=_children_cpu_time() - cpu_at_start,
        )


def write_calibrated_set(
    path: Path | str, config: Mapping[str, Any], best: Mapping[str, Any] | None, space: SearchSpace
) -> dict:
    """The file the study reads (``dem_soil`` values of the best confirmed trial) with where they
    came from; ``dem_soil`` is empty when no confirmed trial ran cleanly."""
    document = {
        "dem_soil": {}
        if best is None
        else {
            **{name: float(best[name]) for name in space.names},
            # the friction the trials' packings consolidated with (trial_config)
            "consolidation_contact_friction": consolidation_friction(config),
        },
        "fidelity": None if best is None else best["fidelity"],
        "trial": None if best is None else int(best["trial"]),
        "cohesion_kpa": None if best is None else float(best["cohesion_kpa"]),
        "friction_angle_deg": None if best is None else float(best["friction_angle_deg"]),
        "within_goal": bool(best is not None and best["within_goal"]),
        "resolved": bool(
            best is not None and isinstance(best.get("resolved"), (bool, np.bool_)) and best["resolved"]
        ),
        "goal": {
            "cohesion_tolerance": config["calibrate"]["cohesion_tolerance"],
            "friction_angle_tolerance_deg": config["calibrate"]["friction_angle_tolerance_deg"],
        },
    }
    with atomic_output(path) as temporary:
        temporary.write_text(yaml.safe_dump(document, sort_keys=False))
    return document


def read_calibrated_set(path: Path | str) -> dict:
    with open(path) as stream:
        return yaml.safe_load(stream)


def apply_calibrated_set(config: dict, path: Path | str) -> dict | None:
    """Update ``config["dem_soil"]`` in place from a calibrated set at ``path`` when
    ``calibrate.use_calibrated`` is on and the file exists with values; return the set applied
    (``None`` if none).  The result is validated: a set outside the schema's ranges is refused."""
    path = Path(path)
    if not (config["calibrate"]["use_calibrated"] and path.is_file()):
        return None
    document = read_calibrated_set(path)
    if not document or not document.get("dem_soil"):
        return None
    config["dem_soil"] = calibrated_config(config, document["dem_soil"])["dem_soil"]
    return {**document, "path": str(path)}
