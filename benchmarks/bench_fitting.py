"""Fitting time per curve and law, on synthetic curves of DEM-like size.

A script, not a test: it prints figures and asserts nothing. Run from the repository root:

    .venv/bin/python benchmarks/bench_fitting.py [--points 200] [--curves 5]

Each curve is one law's shape (the test-suite parameters, DEM-like magnitudes) plus 2 % Gaussian
noise, sampled at ``--points`` displacements over 10 mm; every law is fitted to every curve.
The joint Mohr-Coulomb fit is timed on four such curves (25-100 kPa).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from dpnc.fitting import fit_law, fit_law_joint
from dpnc.laws import LAWS

SHEAR_DISTANCE_M = 0.010
NOISE_FRACTION = 0.02
GENERATING_PARAMS = {
    "janosi_hanamoto": {"tau_max": 4500.0, "K": 1.5e-3},
    "wong_peak": {"tau_max": 5000.0, "Kw": 3.0e-3},
    "wong_hump": {"tau_max": 6000.0, "Kw": 2.0e-3, "Kr": 0.6},
    "magic_formula": {"tau_max": 5000.0, "C": 1.6, "D": 800.0, "E": 0.3},
}


def synthetic_curves(n_points: int, n_curves: int) -> list[tuple[str, np.ndarray, np.ndarray]]:
    j = np.linspace(0.0, SHEAR_DISTANCE_M, n_points)
    curves = []
    for law, params in GENERATING_PARAMS.items():
        for index in range(n_curves):
            rng = np.random.default_rng(index)
            noise = rng.normal(0.0, NOISE_FRACTION * params["tau_max"], n_points)
            curves.append((law, j, LAWS[law].evaluate(j, params) + noise))
    return curves


def time_single_fits(curves) -> None:
    header = f"{'law fitted':<17}{'median s':>10}{'max s':>9}{'mean s':>9}"
    print(f"{header}  (over {len(curves)} curves)")
    for law in LAWS:
        seconds = []
        for _, j, tau in curves:
            start = time.perf_counter()
            fit_law(law, j, tau, seed=0)
            seconds.append(time.perf_counter() - start)
        print(
            f"{law:<17}{statistics.median(seconds):>10.3f}{max(seconds):>9.3f}"
            f"{statistics.fmean(seconds):>9.3f}"
        )


def time_joint_fits(n_points: int) -> None:
    j = np.linspace(0.0, SHEAR_DISTANCE_M, n_points)
    rng = np.random.default_rng(0)
    print(f"\n{'joint fit (4 x ' + str(n_points) + ' points)':<30}{'s':>8}")
    for law, params in GENERATING_PARAMS.items():
        shape = {name: value for name, value in params.items() if name != "tau_max"}
        curves = {}
        for sigma_pa in (25e3, 50e3, 75e3, 100e3):
            tau_max = 4320.0 + sigma_pa * math.tan(math.radians(3.76))
            clean = LAWS[law].evaluate(j, {"tau_max": tau_max, **shape})
            curves[sigma_pa] = (j, clean + rng.normal(0.0, NOISE_FRACTION * tau_max, n_points))
        start = time.perf_counter()
        fit_law_joint(law, curves, seed=0)
        print(f"{law:<30}{time.perf_counter() - start:>8.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="points per curve")
    parser.add_argument("--curves", type=int, default=5, help="noise realisations per law")
    arguments = parser.parse_args()
    curves = synthetic_curves(arguments.points, arguments.curves)
    time_single_fits(curves)
    time_joint_fits(arguments.points)


if __name__ == "__main__":
    main()
