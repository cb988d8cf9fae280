"""How much of a calibration trial's scatter its packings carry from one trial to the next.

Issue 29, point 2 (common random numbers): every trial shears the same packings, so a packing
whose peak sits above the Mohr-Coulomb line in one trial may sit above it in every trial. This
script reads the trial table, fits each clean trial's line through its peaks (the table's
moving-average peaks, in the order the trial ran them: every normal stress on every seed) and
splits the peaks' scatter about the lines into the part every trial shares (the mean residual of
each stress and seed over the trials: the packing's own offset) and the part that changes from
trial to trial. Only the second part is noise in a difference between two trials on the same
packings; a difference between trials on their own packings carries both. A script, not a test:
it prints figures and asserts nothing. Run from the repository root:

    .venv/bin/python benchmarks/calibration_packing_effects.py [validation/calibration/trials.csv]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dpnc.autocalibration import trial_runs


def residuals_about_lines(peaks: np.ndarray, stresses: np.ndarray) -> np.ndarray:
    """Each trial's peaks (rows, kPa) less its own least-squares line through them."""
    design = np.column_stack([np.ones(len(stresses)), stresses])
    coefficients = np.linalg.lstsq(design, peaks.T, rcond=None)[0]
    return peaks - (design @ coefficients).T


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", nargs="?", default="validation/calibration/trials.csv")
    parser.add_argument("--config", default="config.yaml", help="gives the stresses and seeds")
    arguments = parser.parse_args(argv)
    path = Path(arguments.trials)
    if not path.is_file():
        print(f"{path}: no trial table", file=sys.stderr)
        return 2
    config = yaml.safe_load(Path(arguments.config).read_text())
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
