"""What the automatic calibration cost: DEM runs and CPU time per stage, and where it ended.

A script, not a test: it prints figures and asserts nothing. It reads the trial table that
``snakemake -j2 calibrate`` writes (every trial, with its DEM runs and CPU time), so it reports
the search that really ran. Run from the repository root:

    .venv/bin/python benchmarks/bench_calibration.py [results/calibrate/trials.csv]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd
import yaml

from dpnc.autocalibration import Goal, fitted_runs, projected_resolve_runs, run_layout, trial_result

DESIGN_RUNS_SHOWN = 5000  # a verdict that would take more runs than this shows as inf


def _by_design(goal: Goal, result) -> float:
    """The runs a trial's verdict would rest on by the resolve stage's design (its own and the
    steps'), nan where the trial does not record its runs' layout."""
    if run_layout(result) is None:
        return float("nan")
    return fitted_runs(result) + projected_resolve_runs(goal, result, DESIGN_RUNS_SHOWN)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "trials",
        nargs="?",
        default="results/calibrate/trials.csv",
        help="the calibration's trial table (default: %(default)s)",
    )
    parser.add_argument(
        "--config",
        default="config.yaml",
        help="the config whose goal the trials are judged by (default: %(default)s)",
    )
    arguments = parser.parse_args(argv)
    path = Path(arguments.trials)
    if not path.is_file():
        print(f"{path}: no trial table; run `snakemake -j2 calibrate` first", file=sys.stderr)
        return 2
    trials = pd.read_csv(path)
    print(
        f"{'stage':8} {'fidelity':10} {'trials':>6} {'failed':>6} {'DEM runs':>9} {'CPU (s)':>9} "
        f"{'CPU/trial':>9}"
    )
    for (stage, fidelity), rows in trials.groupby(["stage", "fidelity"], sort=False):
        print(
            f"{stage:8} {fidelity:10} {len(rows):6d} {int((rows['status'] != 'ok').sum()):6d} "
            f"{int(rows['dem_runs'].sum()):9d} {rows['cpu_time_s'].sum():9.0f} "
            f"{rows['cpu_time_s'].mean():9.0f}"
        )
    print(
        f"{'total':19} {len(trials):6d} {int((trials['status'] != 'ok').sum()):6d} "
        f"{int(trials['dem_runs'].sum()):9d} {trials['cpu_time_s'].sum():9.0f}"
    )
    goal = Goal.from_config(yaml.safe_load(Path(arguments.config).read_text()))
    print()
    print("resolution: c and phi +- the standard errors of a trial's fit (its packing scatter), and the")
    print(
        "DEM runs a trial would need for its verdict to stand at two standard errors against the goal "
        f"({100 * goal.cohesion_tolerance:g} %, {goal.friction_angle_tolerance_deg:g} deg), were its"
    )
    print(
        "estimates to stay: adding every stress alike, and adding runs where the resolve stage puts them "
        f"(by design; inf beyond {DESIGN_RUNS_SHOWN} more)"
    )
    print(
        f"{'trial':>5} {'fidelity':10} {'runs':>4} {'c (kPa)':>15} {'phi (deg)':>13} {'alike':>8} "
        f"{'by design':>9}"
    )
    for _, row in trials[trials["status"] == "ok"].iterrows():
        result = trial_result(row.to_dict())
        print(
            f"{row['trial']:5d} {row['fidelity']:10} {fitted_runs(result):4d} "
            f"{result.cohesion / 1e3:6.2f} +- {result.cohesion_standard_error / 1e3:5.2f} "
            f"{result.friction_angle_deg:5.2f} +- {result.friction_angle_standard_error_deg:4.2f} "
            f"{goal.runs_to_resolve(result):8.0f} {_by_design(goal, result):9.0f}"
        )
    final = trials[trials["stage"].isin(["confirm", "refine"]) & (trials["status"] == "ok")]
    if final.empty:
        print("no confirmed trial ran cleanly")
        return 0
    best = final.loc[final["objective"].idxmin()]
    print(
        f"best confirmed: trial {best['trial']} ({best['fidelity']}): c {best['cohesion_kpa']:.3f} kPa "
        f"({100 * best['cohesion_error_relative']:+.1f} %), phi {best['friction_angle_deg']:.2f} deg "
        f"({best['friction_angle_error_deg']:+.2f}); "
        f"{'within' if best['within_goal'] else 'OUTSIDE'} the goal"
    )
    resolve = trials[(trials["stage"] == "resolve") & (trials["status"] == "ok")]
    if not resolve.empty:
        last = resolve.iloc[-1]
        result = trial_result(last.to_dict())
        print(
            f"resolved over {len(result.peak_stresses)} runs: trial {last['trial']}: c "
            f"{result.cohesion / 1e3:.3f} +- {result.cohesion_standard_error / 1e3:.3f} kPa "
            f"({100 * last['cohesion_error_relative']:+.1f} %), phi {result.friction_angle_deg:.2f} +- "
            f"{result.friction_angle_standard_error_deg:.2f} deg ({last['friction_angle_error_deg']:+.2f}); "
            f"{'within' if last['within_goal'] else 'OUTSIDE'} the goal, "
            f"{'resolved' if last['resolved'] else 'not resolved (the resolve stage ran out of runs)'}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
