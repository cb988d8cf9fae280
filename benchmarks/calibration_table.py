"""What the calibration's trial table says about the search: shared packing offsets and the model.

Two reports on the trial table (``validation/calibration/trials.csv``), for issue 29:

- packing offsets (point 2, common random numbers): every trial shears the same packings, so a
  packing whose peak sits above the Mohr-Coulomb line in one trial may sit above it in every
  trial. Each clean trial's line is fitted through its peaks (the table's moving-average peaks,
  in the order the trial ran them: every normal stress on every seed), and the peaks' scatter
  about the lines is split into the part every trial shares (the mean residual of each stress
  and seed over the trials: the packing's own offset) and the part that changes from trial to
  trial. Only the second is noise in a difference between two trials on the same packings; a
  difference between trials on their own packings carries both.
- the model (point 3): for every clean trial at the confirm fidelity, the model the search would
  fit to the other trials (the explore fidelity's model as its prior where the fidelities
  differ, the packing shift the resolve steps measured: :func:`dpnc.autocalibration.
  residual_model`) predicts the one left out, in tolerance units (1 = the goal's edge).
- the resolve design (point 5): the runs and CPU a set needs for its verdict to stand at two
  standard errors when the resolve steps add runs where :func:`dpnc.autocalibration.
  resolve_step_runs` puts them, against a packing at every stress at a time, for sets whose
  estimates stay put (on target, and off it). The peaks' scatter is the confirm trials'
  about their lines, pooled (what the fit assumes); the chosen design's errors are also given
  with each stress's own scatter, which the fit does not assume.

A script, not a test: it prints figures and asserts nothing. Run from the repository root:

    .venv/bin/python benchmarks/calibration_table.py [validation/calibration/trials.csv]
        [--report packing_offsets|model|design]
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dpnc.autocalibration import (
    CalibrationPlan,
    Goal,
    SearchSpace,
    TrialLog,
    TrialResult,
    open_trial_table,
    projected_resolve_design,
    residual_model,
    trial_runs,
)


def residuals_about_lines(peaks: np.ndarray, stresses: np.ndarray) -> np.ndarray:
    """Each trial's peaks (rows, kPa) less its own least-squares line through them."""
    design = np.column_stack([np.ones(len(stresses)), stresses])
    coefficients = np.linalg.lstsq(design, peaks.T, rcond=None)[0]
    return peaks - (design @ coefficients).T


def report_packing_offsets(path: Path, config: dict) -> None:
    stresses = np.array([stress for stress, _ in trial_runs(config)])
    trials = pd.read_csv(path)
    clean = trials[(trials["status"] == "ok") & trials["peak_stresses_kpa"].notna()]
    print(f"{path}: peaks about each trial's own line, kPa^2 per run ({len(stresses)} runs a trial)")
    print("fidelity       trials  total  shared (share)  trial to trial  a difference's error, shared/own")
    for fidelity, rows in clean.groupby("fidelity", sort=False):
        peaks = [np.array([float(p) for p in str(text).split(";")]) for text in rows["peak_stresses_kpa"]]
        peaks = np.array([p for p in peaks if len(p) == len(stresses)])
        if len(peaks) < 3:
            continue
        residuals = residuals_about_lines(peaks, stresses)
        shared_offsets = residuals.mean(axis=0)
        total = float(np.mean(residuals**2))
        shared = float(np.mean(shared_offsets**2))
        # the scatter about the packing's mean over the trials, with its lost degree of freedom
        trial_to_trial = float(np.sum((residuals - shared_offsets) ** 2) / ((len(peaks) - 1) * len(stresses)))
        print(
            f"{fidelity:<14} {len(peaks):>6}  {total:5.2f}  {shared:5.2f} ({shared / total:4.0%})"
            f"  {trial_to_trial:14.2f}  {np.sqrt(trial_to_trial / total):32.2f}"
        )
    print(
        "(the last column: the standard error of a difference between two nearby trials on the same "
        "packings over that of one between trials on their own packings, sqrt(2) times a trial's)"
    )


def report_model(path: Path, config: dict) -> None:
    space, goal, plan = (
        SearchSpace.from_config(config),
        Goal.from_config(config),
        CalibrationPlan.from_config(config),
    )
    whole = open_trial_table(config, path)  # this config's trials
    warnings.simplefilter("ignore")  # the kernel's fit at its bounds, as in the search
    explore_model = residual_model(whole, space, goal, plan.explore_fidelity)
    prior = None
    if explore_model is not None and plan.confirm_fidelity != plan.explore_fidelity:
        prior = lambda units: explore_model.predict(units)[0]  # noqa: E731
    trials = [
        row
        for row in whole.rows
        if row["fidelity"] == plan.confirm_fidelity and row["stage"] != "resolve" and row["status"] == "ok"
    ]
    print(f"{path}: {len(trials)} clean {plan.confirm_fidelity} trials, each predicted from the others")
    print("trial  measured (c, phi)   predicted (c, phi)   error (c, phi)")
    errors = []
    for left_out in trials:
        others = TrialLog(path=path, space=space, rows=[row for row in whole.rows if row is not left_out])
        model = residual_model(others, space, goal, plan.confirm_fidelity, prior)
        if model is None:
            continue
        measured = np.array(
            [
                left_out["cohesion_error_relative"] / goal.cohesion_tolerance,
                left_out["friction_angle_error_deg"] / goal.friction_angle_tolerance_deg,
            ]
        )
        predicted = model.predict(space.unit(left_out)[None, :])[0][0]
        errors.append(predicted - measured)
        print(
            f"{left_out['trial']:>5}  {measured[0]:+7.2f} {measured[1]:+7.2f}     "
            f"{predicted[0]:+7.2f} {predicted[1]:+7.2f}     {errors[-1][0]:+7.2f} {errors[-1][1]:+7.2f}"
        )
    if errors:
        rms = np.sqrt(np.mean(np.square(errors), axis=0))
        print(f"root mean square error: c {rms[0]:.2f}, phi {rms[1]:.2f} (tolerance units)")


MOST_RUNS = 20000  # the runs a design may add before the report gives up on it


def _confirm_residuals(path: Path, config: dict) -> tuple[np.ndarray, np.ndarray]:
    """The stresses (kPa) of a trial's runs and every clean confirm trial's peaks about its line."""
    plan = CalibrationPlan.from_config(config)
    stresses = np.array([stress for stress, _ in trial_runs(config)])
    trials = pd.read_csv(path)
    clean = trials[
        (trials["status"] == "ok")
        & (trials["fidelity"] == plan.confirm_fidelity)
        & (trials["stage"] != "resolve")
        & trials["peak_stresses_kpa"].notna()
    ]
    peaks = [np.array([float(p) for p in str(text).split(";")]) for text in clean["peak_stresses_kpa"]]
    peaks = np.array([p for p in peaks if len(p) == len(stresses)])
    return stresses, residuals_about_lines(peaks, stresses)


def _errors(goal: Goal, stresses_kpa: np.ndarray, scatter_kpa: np.ndarray) -> tuple[float, float]:
    """c's (Pa) and phi's (deg) standard errors of the line through runs at these stresses whose
    peaks scatter by ``scatter_kpa`` (one per run), by the least squares' own formula."""
    design = np.column_stack([np.ones(len(stresses_kpa)), stresses_kpa])
    inverse = np.linalg.inv(design.T @ design)
    covariance = inverse @ design.T @ np.diag(np.square(scatter_kpa)) @ design @ inverse
    slope = np.tan(np.radians(goal.friction_angle_deg))
    cohesion_error, slope_error = np.sqrt(np.diag(covariance))
    return 1e3 * cohesion_error, float(np.degrees(slope_error / (1.0 + slope**2)))


def _set(goal: Goal, offsets: tuple[float, float], stresses_kpa: np.ndarray, scatter: float) -> TrialResult:
    """A set at the goal plus ``offsets`` (tolerance units) measured by runs at these stresses."""
    cohesion_error, angle_error = _errors(goal, stresses_kpa, np.full(len(stresses_kpa), scatter))
    return TrialResult(
        cohesion=goal.cohesion * (1.0 + offsets[0] * goal.cohesion_tolerance),
        friction_angle_deg=goal.friction_angle_deg + offsets[1] * goal.friction_angle_tolerance_deg,
        cohesion_standard_error=cohesion_error,
        friction_angle_standard_error_deg=angle_error,
        peak_stresses=(1.0,) * len(stresses_kpa),
        normal_stresses=tuple(1e3 * stresses_kpa),
        packing_seeds=(1,) * len(stresses_kpa),
    )


def report_design(path: Path, config: dict) -> None:
    goal, plan = Goal.from_config(config), CalibrationPlan.from_config(config)
    stresses, residuals = _confirm_residuals(path, config)
    if len(residuals) < 3:
        print(f"{path}: fewer than 3 clean {plan.confirm_fidelity} trials; no design report")
        return
    dof = len(stresses) / (len(stresses) - 2)  # the line's two lost degrees of freedom
    pooled = float(np.sqrt(dof * np.mean(residuals**2)))
    levels = sorted(set(stresses))
    own_scatter = {
        level: float(np.sqrt(dof * np.mean(residuals[:, stresses == level] ** 2))) for level in levels
    }
    runs_table = path.parent / "runs.csv"
    cpu = {}
    if runs_table.is_file():
        runs = pd.read_csv(runs_table)
        runs = runs[runs["fidelity"] == plan.confirm_fidelity]
        for level in levels:
            near = runs[np.isclose(runs["normal_stress_kpa"], level, rtol=1e-4)]
            cpu[level] = float(near["wall_time_s"].mean()) if len(near) else float("nan")
    print(
        f"{path}: {len(residuals)} clean {plan.confirm_fidelity} trials; a peak's scatter about its line "
        f"{pooled:.2f} kPa pooled; by stress: "
        + ", ".join(f"{level:g} kPa {own_scatter[level]:.2f}" for level in levels)
    )
    print(
        "a run's CPU-s by stress (runs.csv): "
        + ", ".join(f"{level:g} {cpu.get(level, float('nan')):.0f}" for level in levels)
    )
    print(
        "set (c, phi off, tolerances)  design     runs  CPU-h  2 se / margin, each stress's scatter (c, phi)"
    )
    for offsets in [(0.0, 0.0), (-0.4, 0.0), (0.0, -0.6), (-0.36, -0.86)]:
        for design in ("by_design", "alike"):
            at = stresses.copy()
            if design == "by_design":
                resolved = projected_resolve_design(goal, _set(goal, offsets, at, pooled), MOST_RUNS)
                if resolved is None:
                    print(
                        f"({offsets[0]:+.2f}, {offsets[1]:+.2f})                {design} beyond {MOST_RUNS}"
                    )
                    continue
                at = np.concatenate([np.full(count, sigma / 1e3) for sigma, count in resolved.items()])
            else:
                while not goal.resolves(_set(goal, offsets, at, pooled)) and len(at) <= MOST_RUNS:
                    at = np.concatenate([at, np.array(levels)])
            own = _errors(
                goal, at, np.array([own_scatter[min(levels, key=lambda x: abs(x - s))] for s in at])
            )
            margins = 1.0 - np.abs(offsets)
            ratio = (
                2.0
                * np.array(
                    [
                        own[0] / (goal.cohesion_tolerance * goal.cohesion),
                        own[1] / goal.friction_angle_tolerance_deg,
                    ]
                )
                / margins
            )
            hours = sum(cpu.get(min(levels, key=lambda x: abs(x - s)), float("nan")) for s in at) / 3600.0
            print(
                f"({offsets[0]:+.2f}, {offsets[1]:+.2f})                {design:<9} {len(at):>5}  "
                f"{hours:5.1f}  {ratio[0]:.2f}, {ratio[1]:.2f}"
            )
    print("(runs: the set's own and the steps', until its verdict stands; a ratio of 1 or less: it stands)")


REPORTS = {"packing_offsets": report_packing_offsets, "model": report_model, "design": report_design}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", nargs="?", default="validation/calibration/trials.csv")
    parser.add_argument("--config", default="config.yaml", help="the goal, stresses, seeds and fidelities")
    parser.add_argument("--report", choices=sorted(REPORTS), action="append", help="default: every report")
    arguments = parser.parse_args(argv)
    path = Path(arguments.trials)
    if not path.is_file():
        print(f"{path}: no trial table", file=sys.stderr)
        return 2
    config = yaml.safe_load(Path(arguments.config).read_text())
    for name in arguments.report or list(REPORTS):
        REPORTS[name](path, config)
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
