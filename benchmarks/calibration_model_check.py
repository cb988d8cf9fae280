"""How well the calibration's Gaussian-process model predicts a trial it has not seen.

Issue 29, point 3: the search places each trial where its model of the residuals over the
searched parameters says the goal is. This script reads the trial table and, for every clean
trial at the confirm fidelity, fits the model the search would fit to the other trials (the
explore fidelity's model as its prior where the two fidelities differ, the packing shift the
resolve steps measured, as :func:`dpnc.autocalibration.residual_model` does) and sets its
prediction beside the trial's measured residuals. Residuals are in tolerance units (1 = the
edge of the goal: 5 % of c, 0.5 deg of phi). A script, not a test: it prints figures and asserts
nothing. Run from the repository root:

    .venv/bin/python benchmarks/calibration_model_check.py [validation/calibration/trials.csv]
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np
import yaml

from dpnc.autocalibration import (
    CalibrationPlan,
    Goal,
    SearchSpace,
    TrialLog,
    open_trial_table,
    residual_model,
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", nargs="?", default="validation/calibration/trials.csv")
    parser.add_argument("--config", default="config.yaml", help="gives the goal and the fidelities")
    arguments = parser.parse_args(argv)
    path = Path(arguments.trials)
    if not path.is_file():
        print(f"{path}: no trial table", file=sys.stderr)
        return 2
    config = yaml.safe_load(Path(arguments.config).read_text())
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
