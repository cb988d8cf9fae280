#!/usr/bin/env python3
"""The calibration's two searches on the same budget of real DEM trials (issue 29, point 3).

Each search (``calibrate.search``: trust_region, gaussian_process) explores at one fidelity
(default draft) from the config's ``dem_soil`` for at most ``--trials`` trials, each trial every
normal stress on every packing seed of the config, and the figures printed are the DEM runs each
search had run when a trial first came within the goal, the best trial it found, and what its
trials cost.  The trials of each search go to their own table in
``validation/calibration/search_comparison/`` (with the scene digest, commit and config, as the
calibration's own table), so an interrupted comparison resumes where it stopped, on this machine
or the next, and only the trials it lacks are run; the runs live in ``--workdir`` (a set both
searches try is run once, on the packings both share).  A benchmark prints figures; it asserts
nothing.

    .venv/bin/python benchmarks/bench_calibration_search.py --trials 12 --workdir /tmp/search
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from dpnc.autocalibration import (  # noqa: E402
    SEARCHES,
    CalibrationPlan,
    DirectShearTrials,
    Goal,
    SearchSpace,
    explore,
    fitted_runs,
    open_trial_table,
    trial_result,
)
from dpnc.config import load_config  # noqa: E402
from dpnc.provenance import source_commit, store_config  # noqa: E402

COMPARISON_FOLDER = REPO / "validation" / "calibration" / "search_comparison"


def summary_line(search: str, rows: list[dict]) -> str:
    """The search's trials, the DEM runs they needed (a trial's runs, whether this bench ran them
    or found them run by the other search), the CPU of the runs it ran, the first trial within the
    goal and the best trial."""
    runs = 0
    first = None
    for row in rows:
        runs += fitted_runs(trial_result(row)) if row["status"] == "ok" else int(row["dem_runs"] or 0)
        if first is None and row["status"] == "ok" and row["within_goal"]:
            first = (int(row["trial"]), runs)
    clean = [row for row in rows if row["status"] == "ok"]
    best = min(clean, key=lambda row: row["objective"]) if clean else None
    cpu = sum(float(row["cpu_time_s"]) for row in rows)
    reached = f"trial {first[0]}, {first[1]} runs" if first else "not reached"
    best_text = (
        f"c {100 * best['cohesion_error_relative']:+.1f} %, phi {best['friction_angle_error_deg']:+.2f} deg"
        if best
        else "-"
    )
    return f"{search:18} {len(rows):6d} {runs:8d} {cpu:9.0f}  {reached:24} {best_text}"


def common_packing_scatter(rows: list[dict], space: SearchSpace) -> str:
    """Common random numbers (issue 29, point 2): how far the trials' c and phi stray from an
    affine fit over the parameters (trials on the same packings, so a difference between two
    nearby trials carries that scatter) against a trial's own standard errors (over its
    packings)."""
    clean = [row for row in rows if row["status"] == "ok"]
    if len(clean) < len(space.names) + 3:
        return f"common packings: {len(clean)} clean trials, too few for an affine fit"
    units = np.array([space.unit(row) for row in clean])
    design = np.hstack([np.ones((len(clean), 1)), units])
    parts = []
    for column, error, unit in (
        ("cohesion_kpa", "cohesion_standard_error_kpa", "kPa"),
        ("friction_angle_deg", "friction_angle_standard_error_deg", "deg"),
    ):
        values = np.array([float(row[column]) for row in clean])
        coefficients, *_ = np.linalg.lstsq(design, values, rcond=None)
        residuals = values - design @ coefficients
        spread = float(np.sqrt(np.sum(residuals**2) / (len(clean) - design.shape[1])))
        errors = [float(row[error]) for row in clean if np.isfinite(float(row[error]))]
        own = f"{np.mean(errors):.3g} {unit}" if errors else "none"
        parts.append(f"{column.split('_')[0]} {spread:.3g} {unit} about the fit, a trial's own {own}")
    return "common packings: " + "; ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(REPO / "config.yaml"))
    parser.add_argument("--fidelity", default="draft", help="the preset both searches explore at")
    parser.add_argument("--trials", type=int, default=12, help="the budget of trials of each search")
    parser.add_argument("--searches", nargs="+", default=list(SEARCHES), choices=SEARCHES)
    parser.add_argument("--workdir", default="results/calibrate/search_comparison", help="where the runs go")
    parser.add_argument("--tables", default=str(COMPARISON_FOLDER), help="where the trial tables go")
    parser.add_argument(
        "--parallel-runs", type=int, help="DEM runs at once (default: the config's calibrate.parallel_runs)"
    )
    arguments = parser.parse_args()
    base = load_config(arguments.config)
    if arguments.fidelity not in base["fidelity_presets"]:
        parser.error(
            f"--fidelity: {arguments.fidelity!r} is not a preset ({', '.join(base['fidelity_presets'])})"
        )
    if arguments.trials < 1:
        parser.error(f"--trials: {arguments.trials} (accepted: 1 or more)")
    tables = Path(arguments.tables)
    workers = arguments.parallel_runs or int(base["calibrate"]["parallel_runs"])
    evaluate = DirectShearTrials(base, arguments.workdir, workers=workers)
    print(
        f"runs in {arguments.workdir}, tables in {tables}; {arguments.trials} trials at {arguments.fidelity}"
    )
    lines = []
    for search in arguments.searches:
        config = copy.deepcopy(base)
        config["calibrate"].update(
            search=search, explore_fidelity=arguments.fidelity, explore_trials=arguments.trials
        )
        provenance = {
            "commit": source_commit(excluded=[str(tables.parent)]),
            "config": store_config(config, tables.parent / "configs"),
        }
        log = open_trial_table(config, tables / f"{search}_trials.csv", provenance)

        def progress(row, search=search):
            print(
                f"  {search} trial {row['trial']}: {row['status']} c {row['cohesion_kpa']:.3f} kPa, phi "
                f"{row['friction_angle_deg']:.2f} deg, {row['dem_runs']} runs, {row['cpu_time_s']:.0f} CPU s",
                flush=True,
            )

        space = SearchSpace.from_config(config)
        start = space.unit({name: config["dem_soil"][name] for name in space.names})
        explore(
            space,
            Goal.from_config(config),
            CalibrationPlan.from_config(config),
            log,
            evaluate,
            start,
            progress,
        )
        rows = [row for row in log.rows if row["fidelity"] == arguments.fidelity]
        lines.append(summary_line(search, rows))
        lines.append(f"{'':18} {common_packing_scatter(rows, log.space)}")
    print(
        f"{'search':18} {'trials':>6} {'DEM runs':>8} {'CPU s':>9}  {'first within the goal':24} best trial"
    )
    for line in lines:
        print(line)


if __name__ == "__main__":
    main()
