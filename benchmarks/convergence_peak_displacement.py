#!/usr/bin/env python3
"""Where the convergence runs' curves peak, against the K_omega of Wong's hump law (issue 27).

The convergence records give K_omega as the hump law's Kw fitted to the whole curve; the paper
reads K_omega as the displacement at the curve's peak (Fig. 7). This reads each run's curve
(``results/convergence/runs/<run>/curve.csv``: the raw curves stay on the machine that ran them)
and prints, per case and speed, the displacement at the curve's peak
(:func:`dpnc.curves.displacement_at_curve_peak`) and at the moving-average peak (the window of
``calibration.peak_window_mm``, cut short at the curve's start: for an early peak, the first
record), the hump fit's Kw and the moving-average peak, seed by seed. It asserts nothing.

    .venv/bin/python benchmarks/convergence_peak_displacement.py --case grouser_shear_lambda0.62
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from dpnc.convergence import ConvergenceStudy  # noqa: E402
from dpnc.curves import curve_features, displacement_at_curve_peak, read_curve  # noqa: E402
from dpnc.fitting import fit_law  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(REPO / "config.yaml"))
    parser.add_argument("--runs", default="results/convergence/runs", help="the runs' folders")
    parser.add_argument("--case", default="grouser_shear_lambda0.62", help="e.g. direct_shear_25kpa")
    parser.add_argument("--damping", type=float, default=0.0, help="local damping while shearing")
    arguments = parser.parse_args()
    config = yaml.safe_load(Path(arguments.config).read_text())
    window = 1e-3 * float(config["calibration"]["peak_window_mm"])
    runs = ConvergenceStudy.from_config(config).runs(config).values()
    by_speed = defaultdict(list)
    for run in runs:
        folder = Path(arguments.runs) / run.name
        if run.case_name != arguments.case or run.shear_local_damping != arguments.damping:
            continue
        if not (folder / "curve.csv").exists():
            continue
        curve = read_curve(folder / "curve.csv")
        features = curve_features(curve.shear_displacement, curve.shear_stress, window)
        fit = fit_law("wong_hump", curve.shear_displacement, curve.shear_stress)
        by_speed[run.shear_speed_m_s].append(
            (
                run.packing_seed,
                displacement_at_curve_peak(curve.shear_displacement, curve.shear_stress),
                features.displacement_at_peak,
                float(fit.params["Kw"]),
                features.peak_shear_stress,
            ),
        )
    print(f"{arguments.case}, damping {arguments.damping:g}, peak window {1e3 * window:g} mm")
    print(
        "speed m/s | seeds | displacement at the curve's peak, mm (mean) | at the moving-average peak, mm"
        " | hump Kw, mm (mean) | moving-average peak kPa (mean)"
    )
    for speed in sorted(by_speed, reverse=True):
        seeds = sorted(by_speed[speed])
        at_curve_peak, at_peak, kw, peak = (np.array([row[index] for row in seeds]) for index in (1, 2, 3, 4))
        print(
            f"{speed:g} | {' '.join(str(row[0]) for row in seeds)} | "
            f"{' '.join(f'{1e3 * value:.3f}' for value in at_curve_peak)} "
            f"({1e3 * at_curve_peak.mean():.3f}) | "
            f"{' '.join(f'{1e3 * value:.2f}' for value in at_peak)} | "
            f"{' '.join(f'{1e3 * value:.3f}' for value in kw)} ({1e3 * kw.mean():.3f}) | "
            f"{1e-3 * peak.mean():.2f}"
        )


if __name__ == "__main__":
    main()
