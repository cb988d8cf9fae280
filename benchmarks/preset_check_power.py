#!/usr/bin/env python3
"""How often the preset check (dpnc.convergence.preset_check_table) passes a preset that is
converged: a Monte Carlo of its rule on figures with no rate dependence at all.

The check holds a rung's seed mean to its case's slowest rung's seed mean, allowed one seed
standard deviation of the slowest rung. With no rate dependence the two means still differ by
chance, and the allowance is itself estimated from a few seeds, so a converged rung passes a row
only with some probability; a preset passes when every row of its speed does. The rungs of a
seed shear one packing, so a seed's figures at the two speeds are correlated (``--correlations``;
between neighbouring rungs of the records, three seeds a pair, the correlation's median is 0.77,
above 0.5 in 32 of 54 pairs: docs/convergence.md, session 21). Rows are taken as independent. A
benchmark-like tool: it prints figures and asserts nothing.

    .venv/bin/python benchmarks/preset_check_power.py
    .venv/bin/python benchmarks/preset_check_power.py --seeds 3 5 10 --rows 9 --correlations 0 0.5
"""

from __future__ import annotations

import argparse

import numpy as np


def pass_probability(seeds: int, correlation: float, draws: int, rng: np.random.Generator) -> float:
    """The chance that one row passes: |mean(candidate) - mean(slowest)| <= std(slowest), both
    rungs on the same ``seeds`` seeds, a seed's two figures correlated by ``correlation``."""
    slowest = rng.standard_normal((draws, seeds))
    candidate = correlation * slowest + np.sqrt(1.0 - correlation**2) * rng.standard_normal((draws, seeds))
    difference = np.abs(candidate.mean(axis=1) - slowest.mean(axis=1))
    return float(np.mean(difference <= slowest.std(axis=1, ddof=1)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[3, 5, 8, 10])
    parser.add_argument("--correlations", type=float, nargs="+", default=[0.0, 0.5, 0.8])
    parser.add_argument(
        "--rows", type=int, default=9, help="rows of one speed (9: three cases x three figures)"
    )
    parser.add_argument("--draws", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0, help="the random generator's seed")
    arguments = parser.parse_args()
    rng = np.random.default_rng(arguments.seed)
    print(f"a converged preset, {arguments.rows} rows a speed, {arguments.draws} draws each")
    print(f"{'seeds':>6}{'correlation':>13}{'one row passes':>16}{'every row passes':>18}")
    for seeds in arguments.seeds:
        for correlation in arguments.correlations:
            row = pass_probability(seeds, correlation, arguments.draws, rng)
            print(f"{seeds:>6}{correlation:>13.2f}{row:>16.3f}{row**arguments.rows:>18.3f}")


if __name__ == "__main__":
    main()
