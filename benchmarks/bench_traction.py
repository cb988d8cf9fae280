"""Dynamic traction cases per second over a grouser-ratio x slip grid, on one core.

A script, not a test: it prints figures and asserts nothing. Run from the repository root:

    .venv/bin/python benchmarks/bench_traction.py [--ratios 100] [--slips 100] [--phases 256]

A case is one (grouser ratio, slip) pair: ``Fd`` at ``--phases`` phases of one grouser period
plus its statistics and ``Fs`` (:func:`dpnc.traction.dynamic_traction`). The vehicle is
Kunlong 500 with spacing ``b = h / lambda`` for ``lambda`` in 0.4 ... 1.4 (8 to 30 grousers
on the ground); slips run over 0.01 ... 1. Each grouser ratio is one call, vectorised over
slips and phases. The figure is the best of ``--repeats`` runs, in wall-clock and in CPU time
(the latter is less disturbed by other jobs sharing the machine). Target: 10,000 cases/s.
"""

from __future__ import annotations

import os

# One core: keep BLAS (used by the static quadrature) single-threaded.
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402
from functools import partial  # noqa: E402

import numpy as np  # noqa: E402

from dpnc.laws import LAWS  # noqa: E402
from dpnc.traction import dynamic_traction  # noqa: E402
from dpnc.vehicle import Vehicle  # noqa: E402

KUNLONG_500 = Vehicle("Kunlong 500", 9500.0, 8000.0, 2.75, 0.75, 2, 0.13, 0.21)
TARGET_CASES_PER_S = 10_000
# Shapes of DEM track-shear curves (peak within about 1 cm), at the Coulomb strength 4.554 kPa.
LAW_PARAMS = {
    "magic_formula": {"tau_max": 4554.0, "C": 1.6, "D": 200.0, "E": -0.5},
    "janosi_hanamoto": {"tau_max": 4554.0, "K": 0.01},
    "wong_peak": {"tau_max": 4554.0, "Kw": 0.01},
    "wong_hump": {"tau_max": 4554.0, "Kw": 0.01, "Kr": 0.6},
}


def time_grid(law_name: str, ratios: np.ndarray, slips: np.ndarray, phases: int) -> tuple:
    """Wall-clock and CPU seconds for every (ratio, slip) case, and a checksum."""
    law = partial(LAWS[law_name].function, **LAW_PARAMS[law_name])
    vehicles = [KUNLONG_500.with_grouser_ratio(ratio) for ratio in ratios]
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    checksum = 0.0
    for vehicle in vehicles:
        result = dynamic_traction(
            law,
            slips,
            vehicle.track_length,
            vehicle.total_width,
            vehicle.grouser_spacing,
            phases,
        )
        checksum += float(result.mean.sum())
    return time.perf_counter() - wall_start, time.process_time() - cpu_start, checksum


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ratios", type=int, default=100, help="grouser ratios (default 100)")
    parser.add_argument("--slips", type=int, default=100, help="slips (default 100)")
    parser.add_argument("--phases", type=int, default=256, help="phases per period (256)")
    parser.add_argument("--repeats", type=int, default=3, help="runs, best kept (default 3)")
    parser.add_argument("--law", choices=sorted(LAW_PARAMS), action="append", help="law(s); default all")
    args = parser.parse_args()

    ratios = np.linspace(0.4, 1.4, args.ratios)
    slips = np.linspace(0.01, 1.0, args.slips)
    cases = ratios.size * slips.size
    grousers = KUNLONG_500.track_length * ratios / KUNLONG_500.grouser_height
    print(
        f"{args.ratios} grouser ratios x {args.slips} slips = {cases} cases, "
        f"{args.phases} phases each, {grousers.min():.1f}-{grousers.max():.1f} grousers "
        f"in contact; best of {args.repeats}"
    )
    print(f"{'law':<17}{'wall s':>8}{'cases/s':>10}{'CPU s':>8}{'cases/CPU s':>13}  target")
    for law_name in args.law or list(LAW_PARAMS):
        runs = [time_grid(law_name, ratios, slips, args.phases) for _ in range(args.repeats)]
        wall = min(run[0] for run in runs)
        cpu = min(run[1] for run in runs)
        verdict = "met" if cases / cpu >= TARGET_CASES_PER_S else "NOT met"
        print(
            f"{law_name:<17}{wall:>8.3f}{cases / wall:>10.0f}{cpu:>8.3f}{cases / cpu:>13.0f}"
            f"  {verdict} ({TARGET_CASES_PER_S:,}/s)"
        )


if __name__ == "__main__":
    main()
