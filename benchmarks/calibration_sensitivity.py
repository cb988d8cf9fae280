"""What a micro-parameter does to the soil's Mohr-Coulomb fit: c and phi of chosen sets.

A script, not a test: it prints figures and asserts nothing. Each set runs as one calibration
trial does (`dpnc.autocalibration.DirectShearTrials`: the direct shear at every calibration
stress on every packing seed, on packings shared by the sets), so its figures are comparable
with the trial table's. Use it to see whether the goal lies within reach of the searched
parameters before spending a search on it, e.g. whether phi can reach the target at all:

    .venv/bin/python benchmarks/calibration_sensitivity.py --fidelity draft \\
        --set contact_friction=0 --set contact_friction=0,young_modulus_mpa=20

Every set starts from config.yaml's dem_soil; a key=value pair overrides one of its keys (SI
units as the key names them). Runs already in --workdir are read back, not run again.

With --record validation/calibration/trials.csv each set (of the searched parameters only) is
added to the calibration's trial table as a "probe" trial, with its commit and config, as the
calibration records its own: the search's model of that fidelity learns from it, and the
confirm stage may start from it (dpnc.autocalibration). Record into a fresh --workdir, so that
the row's DEM runs and CPU time are the set's own.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from dpnc.autocalibration import (
    DirectShearTrials,
    Goal,
    SearchSpace,
    open_trial_table,
    trial_runs,
)
from dpnc.config import ConfigError, load_config, soil_strength
from dpnc.provenance import source_commit, store_config


def parse_set(text: str) -> dict[str, float]:
    values = {}
    for pair in text.split(","):
        key, separator, value = pair.partition("=")
        if not separator:
            raise argparse.ArgumentTypeError(f"{pair!r}: expected key=value (a dem_soil key)")
        try:
            values[key.strip()] = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{pair!r}: {value!r} is not a number") from None
    return values


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config.yaml", help="the study's config (default: %(default)s)")
    parser.add_argument(
        "--fidelity", default="draft", help="a key of fidelity_presets (default: %(default)s)"
    )
    parser.add_argument(
        "--set",
        dest="sets",
        action="append",
        type=parse_set,
        required=True,
        help="dem_soil overrides of one set, key=value[,key=value...]; repeat for more sets",
    )
    parser.add_argument("--workdir", default="/tmp/calibration_sensitivity", help="(default: %(default)s)")
    parser.add_argument("--workers", type=int, default=1, help="DEM runs at once (default: %(default)s)")
    parser.add_argument(
        "--record",
        metavar="TRIALS_CSV",
        help="add each set to this calibration trial table as a probe trial",
    )
    arguments = parser.parse_args(argv)

    config = load_config(arguments.config)
    if arguments.fidelity not in config["fidelity_presets"]:
        print(
            f"--fidelity {arguments.fidelity!r}: not a key of fidelity_presets "
            f"({', '.join(config['fidelity_presets'])})",
            file=sys.stderr,
        )
        return 2
    for values in arguments.sets:
        unknown = sorted(set(values) - set(config["dem_soil"]))
        if unknown:
            print(f"--set {', '.join(unknown)}: not a dem_soil key", file=sys.stderr)
            return 2
    log = None
    if arguments.record:
        searched = set(SearchSpace.from_config(config).names)
        for values in arguments.sets:
            if set(values) != searched:
                print(
                    f"--record: a recorded set gives every searched parameter and nothing else "
                    f"({', '.join(sorted(searched))}; calibrate.parameters), not "
                    f"{', '.join(sorted(values))}",
                    file=sys.stderr,
                )
                return 2
        table = Path(arguments.record)
        provenance = {
            "commit": source_commit(excluded=[str(table.parent)]),
            "config": store_config(config, table.parent / "configs"),
        }
        log = open_trial_table(config, table, provenance)
    cohesion_target, friction_target = soil_strength(config["soil"])
    runs = trial_runs(config)
    stresses = sorted({sigma for sigma, _ in runs})
    evaluate = DirectShearTrials(config, Path(arguments.workdir), workers=arguments.workers)
    print(
        f"target: c {cohesion_target / 1e3:.2f} kPa, phi {math.degrees(friction_target):.2f} deg; "
        f"{len(runs)} runs a set at {arguments.fidelity} ({', '.join(f'{s:g}' for s in stresses)} kPa)"
    )
    for values in arguments.sets:
        label = ", ".join(f"{key} {value:g}" for key, value in values.items())
        try:
            result = evaluate(arguments.fidelity, values)
        except ConfigError as refused:  # the study could not run with this set (its time steps)
            print(f"{label}: refused before it ran: {refused}")
            continue
        if log is not None:
            row = log.record("probe", arguments.fidelity, values, result, Goal.from_config(config))
            print(f"{label}: recorded as trial {row['trial']} in {arguments.record}")
        if result.failure:
            print(f"{label}: failed ({result.failure}) after {result.dem_runs} runs")
            continue
        peaks = {sigma: [] for sigma in stresses}
        for (sigma, _), peak in zip(runs, result.peak_stresses):
            peaks[sigma].append(peak / 1e3)
        print(
            f"{label}: c {result.cohesion / 1e3:.2f} +- {result.cohesion_standard_error / 1e3:.2f} kPa, "
            f"phi {result.friction_angle_deg:.2f} +- {result.friction_angle_standard_error_deg:.2f} deg, "
            f"{result.cpu_time_s:.0f} CPU-s; peaks (kPa) "
            + "; ".join(
                f"{sigma:g}: {', '.join(f'{p:.2f}' for p in values_)}" for sigma, values_ in peaks.items()
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
